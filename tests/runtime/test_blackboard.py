"""Blackboards scoped per subtree: remapping, _autoremap, @root, private keys, write counts."""

from __future__ import annotations

from costbt_dsl.runtime.blackboard import EMPTY, Blackboard


def test_local_set_get_and_seq() -> None:
    bb = Blackboard()
    assert bb.get("x") is None
    e = bb.set("x", 1)
    bb.set("x", 2)
    assert bb.get("x") == 2 and e.seq == 2


def test_declared_entry_is_empty_until_written() -> None:
    bb = Blackboard()
    e = bb.declare("k", "int")
    assert e.value is EMPTY and e.type == "int" and e.seq == 0
    assert bb.get("k", "default") == "default"


def test_remapping_aliases_parent_entry_both_ways() -> None:
    parent = Blackboard()
    child = parent.child({"inner": "outer"})
    child.set("inner", 5)
    assert parent.get("outer") == 5
    parent.set("outer", 6)
    assert child.get("inner") == 6
    assert child.entry("inner") is parent.entry("outer")


def test_remapping_chains_through_levels() -> None:
    root = Blackboard()
    mid = root.child({"a": "top"})
    leaf = mid.child({"b": "a"})
    leaf.set("b", "v")
    assert root.get("top") == "v"


def test_isolated_by_default() -> None:
    parent = Blackboard()
    parent.set("x", 1)
    child = parent.child()
    assert child.get("x") is None
    child.set("x", 2)
    assert parent.get("x") == 1


def test_autoremap_skips_private_keys() -> None:
    parent = Blackboard()
    parent.set("x", 1)
    parent.set("_p", 1)
    child = parent.child(autoremap=True)
    assert child.get("x") == 1 and child.get("_p") is None
    child.set("y", 3)  # created in the parent through autoremap
    assert parent.get("y") == 3
    child.set("_q", 4)  # private: stays local
    assert parent.get("_q") is None and child.get("_q") == 4


def test_at_key_addresses_root_from_any_depth() -> None:
    root = Blackboard()
    deep = root.child().child()
    deep.set("@g", 7)
    assert root.get("g") == 7 and deep.get("@g") == 7
    assert deep.unset("@g") and root.get("g") is None


def test_snapshot_reports_empty_as_none() -> None:
    bb = Blackboard()
    bb.declare("e")
    bb.set("i", 1)
    bb.set("f", 1.0)
    assert bb.snapshot() == {"e": None, "i": 1, "f": 1.0}
