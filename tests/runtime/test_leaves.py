"""Built-in leaves: AlwaysSuccess/Failure, Script, ScriptCondition, SetBlackboard, UnsetBlackboard, Sleep,
WasEntryUpdated.

Per root tick call: (root status, ordered leaf ticks, halted nodes), in both tick modes (no leaf here
yields). Outputs are checked on the blackboard.
"""

from __future__ import annotations

import pytest

from costbt_dsl.compile.lower import LoweringError
from costbt_dsl.runtime.blackboard import Blackboard
from costbt_dsl.runtime.clock import VirtualClock
from costbt_dsl.runtime.engine import Tree
from costbt_dsl.runtime.node import NodeRuntimeError
from costbt_dsl.runtime.status import IDLE, RUNNING, STATUS_BY_NAME
from costbt_dsl.testing.build import build, node, subtree
from costbt_dsl.testing.recorder import Recorder

MODES = ("once", "exactly-once")
Row = tuple[str, list[str], list[str]]


def run_table(tree: Tree, rec: Recorder, mode: str, table: list[Row]) -> None:
    """Tick once per row and compare (status, leaf ticks, halts)."""
    for i, row in enumerate(table, 1):
        assert rec.tick(tree, mode) == row, f"tick {i}"


def _bb(**values: object) -> Blackboard:
    bb = Blackboard()
    for k, v in values.items():
        bb.set(k, v)
    return bb


# --------------------------------------------------------------------------------------------
# AlwaysSuccess / AlwaysFailure
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize(("node_id", "status"), [("AlwaysSuccess", "SUCCESS"), ("AlwaysFailure", "FAILURE")])
def test_always(mode: str, node_id: str, status: str) -> None:
    tree, rec = build(node(node_id))
    row: Row = (status, [f"{node_id}:{status}"], [])
    run_table(tree, rec, mode, [row, row])
    assert tree.root.status == IDLE  # a completed root is reset by the tree


@pytest.mark.parametrize("mode", MODES)
def test_always_in_a_sequence(mode: str) -> None:
    tree, rec = build(node("Sequence", node("AlwaysSuccess"), node("AlwaysFailure"), node("A")))
    assert rec.tick(tree, mode) == ("FAILURE", ["AlwaysSuccess:SUCCESS", "AlwaysFailure:FAILURE"], [])


# --------------------------------------------------------------------------------------------
# Script / ScriptCondition
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", MODES)
def test_script_runs_and_succeeds(mode: str) -> None:
    bb = Blackboard()
    tree, rec = build(node("Script", code="x := 1; msg := 'hi'"), blackboard=bb)
    assert rec.tick(tree, mode) == ("SUCCESS", ["Script:SUCCESS"], [])
    assert bb.get("x") == 1 and bb.get("msg") == "hi"


@pytest.mark.parametrize("mode", MODES)
def test_script_accumulates_across_ticks(mode: str) -> None:
    bb = _bb(n=0)
    tree, rec = build(node("Sequence", node("Script", code="n += 1"), node("A")), blackboard=bb)
    for _ in range(3):
        assert rec.tick(tree, mode) == ("SUCCESS", ["Script:SUCCESS", "A:SUCCESS"], [])
    assert bb.get("n") == 3


def test_script_syntax_error_is_a_build_error() -> None:
    with pytest.raises(LoweringError, match="Script"):
        build(node("Script", code="x := "))


def test_script_runtime_error_raises_with_the_node() -> None:
    tree, _ = build(node("Script", code="undeclared = 1"))
    with pytest.raises(NodeRuntimeError) as err:
        tree.tick_exactly_once()
    assert err.value.node is tree.root


def test_script_code_from_blackboard() -> None:
    bb = _bb(src="y := 5")
    tree, rec = build(node("Script", code="{src}"), blackboard=bb)
    assert rec.tick(tree) == ("SUCCESS", ["Script:SUCCESS"], [])
    assert bb.get("y") == 5
    bb.set("src", "y := y + 1")
    tree.tick_exactly_once()
    assert bb.get("y") == 6
    with pytest.raises(LoweringError):  # as in BT.CPP, the code must be readable when the tree is built
        build(node("Script", code="{nothing}"))


def test_script_missing_code_is_a_build_error() -> None:
    with pytest.raises(LoweringError, match="code"):
        build(node("Script"))


@pytest.mark.parametrize("mode", MODES)
def test_script_condition(mode: str) -> None:
    bb = _bb(x=1)
    tree, rec = build(node("ScriptCondition", code="x == 1"), blackboard=bb)
    assert rec.tick(tree, mode) == ("SUCCESS", ["ScriptCondition:SUCCESS"], [])
    bb.set("x", 2)
    assert rec.tick(tree, mode) == ("FAILURE", ["ScriptCondition:FAILURE"], [])
    assert tree.root.kind == "condition"


def test_script_condition_uses_the_checked_bool_cast() -> None:
    tree, _ = build(node("ScriptCondition", code="x"), blackboard=_bb(x=2))
    with pytest.raises(NodeRuntimeError, match="bool") as err:
        tree.tick_exactly_once()
    assert err.value.node is tree.root
    tree, rec = build(node("ScriptCondition", code="x"), blackboard=_bb(x=1))
    assert rec.tick(tree) == ("SUCCESS", ["ScriptCondition:SUCCESS"], [])


def test_script_condition_can_assign() -> None:
    bb = _bb(n=0)
    tree, rec = build(node("ScriptCondition", code="n += 1; n >= 2"), blackboard=bb)
    assert rec.tick(tree) == ("FAILURE", ["ScriptCondition:FAILURE"], [])
    assert rec.tick(tree) == ("SUCCESS", ["ScriptCondition:SUCCESS"], [])


# --------------------------------------------------------------------------------------------
# SetBlackboard
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("output_key", ["k", "{k}"])
def test_set_blackboard_literal_is_stored_as_string(mode: str, output_key: str) -> None:
    bb = Blackboard()
    tree, rec = build(node("SetBlackboard", output_key=output_key, value="42"), blackboard=bb)
    assert rec.tick(tree, mode) == ("SUCCESS", ["SetBlackboard:SUCCESS"], [])
    assert bb.get("k") == "42"
    assert bb.entry("k").seq == 1  # type: ignore[union-attr]


@pytest.mark.parametrize(
    ("existing", "declared", "text", "expected"),
    [
        (None, "int", "42", 42),
        (None, "double", "2.5", 2.5),
        (None, "bool", "true", True),
        (None, "NodeStatus", "RUNNING", STATUS_BY_NAME["RUNNING"]),
        (7, None, "8", 8),
        (1.5, None, "3", 3.0),
        (False, None, "1", True),
        ("old", None, "12", "12"),
        (None, "string", "12", "12"),
    ],
)
def test_set_blackboard_literal_is_parsed_into_the_existing_type(
    existing: object, declared: str | None, text: str, expected: object
) -> None:
    bb = Blackboard()
    if declared is not None:
        bb.declare("k", declared)
    if existing is not None:
        bb.set("k", existing)
    tree, rec = build(node("SetBlackboard", output_key="k", value=text), blackboard=bb)
    assert rec.tick(tree) == ("SUCCESS", ["SetBlackboard:SUCCESS"], [])
    assert bb.get("k") == expected and type(bb.get("k")) is type(expected)


def test_set_blackboard_unparsable_literal_raises() -> None:
    bb = _bb(k=7)
    tree, _ = build(node("SetBlackboard", output_key="k", value="seven"), blackboard=bb)
    with pytest.raises(NodeRuntimeError, match="seven") as err:
        tree.tick_exactly_once()
    assert err.value.node is tree.root


@pytest.mark.parametrize("mode", MODES)
def test_set_blackboard_copies_value_and_type(mode: str) -> None:
    bb = _bb(src=3.25)
    bb.declare("typed", "int")
    bb.set("typed", 4)
    tree, rec = build(
        node(
            "Sequence",
            node("SetBlackboard", output_key="dst", value="{src}"),
            node("SetBlackboard", output_key="dst2", value="{typed}"),
        ),
        blackboard=bb,
    )
    assert rec.tick(tree, mode) == ("SUCCESS", ["SetBlackboard:SUCCESS", "SetBlackboard:SUCCESS"], [])
    assert bb.get("dst") == 3.25
    assert bb.get("dst2") == 4 and bb.entry("dst2").type == "int"  # type: ignore[union-attr]


def test_set_blackboard_copy_of_string_into_typed_destination_is_parsed() -> None:
    bb = _bb(src="5")
    bb.declare("dst", "int")
    tree, _ = build(node("SetBlackboard", output_key="dst", value="{src}"), blackboard=bb)
    tree.tick_exactly_once()
    assert bb.get("dst") == 5


def test_set_blackboard_copy_of_a_list_is_a_copy() -> None:
    src = [1, 2]
    bb = _bb(src=src)
    tree, _ = build(node("SetBlackboard", output_key="dst", value="{src}"), blackboard=bb)
    tree.tick_exactly_once()
    assert bb.get("dst") == [1, 2] and bb.get("dst") is not src


@pytest.mark.parametrize("mode", MODES)
def test_set_blackboard_source_never_written_fails(mode: str) -> None:
    # {src} declared the entry (empty) when the tree was built → FAILURE, nothing written.
    bb = Blackboard()
    tree, rec = build(node("SetBlackboard", output_key="dst", value="{src}"), blackboard=bb)
    assert rec.tick(tree, mode) == ("FAILURE", ["SetBlackboard:FAILURE"], [])
    assert bb.get("dst") is None


def test_set_blackboard_missing_source_entry_raises() -> None:
    bb = Blackboard()
    root = node("Sequence", node("UnsetBlackboard", key="src"), node("SetBlackboard", output_key="dst", value="{src}"))
    tree, _ = build(root, blackboard=bb)
    with pytest.raises(NodeRuntimeError, match="src"):
        tree.tick_exactly_once()


def test_set_blackboard_missing_ports_raise() -> None:
    tree, _ = build(node("SetBlackboard", value="1"))
    with pytest.raises(NodeRuntimeError, match="output_key"):
        tree.tick_exactly_once()
    tree, _ = build(node("SetBlackboard", output_key="k"))
    with pytest.raises(NodeRuntimeError, match="value"):
        tree.tick_exactly_once()


def test_set_blackboard_bumps_the_sequence_for_was_entry_updated() -> None:
    bb = Blackboard()
    root = node(
        "Sequence",
        node("SetBlackboard", output_key="k", value="1"),
        node("WasEntryUpdated", entry="k"),
        node("WasEntryUpdated", entry="k", name="again"),
    )
    tree, rec = build(root, blackboard=bb)
    assert rec.tick(tree) == (
        "SUCCESS",
        ["SetBlackboard:SUCCESS", "WasEntryUpdated:SUCCESS", "again:SUCCESS"],
        [],
    )


# --------------------------------------------------------------------------------------------
# UnsetBlackboard
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", MODES)
def test_unset_blackboard(mode: str) -> None:
    bb = _bb(k=1)
    tree, rec = build(node("UnsetBlackboard", key="k"), blackboard=bb)
    assert rec.tick(tree, mode) == ("SUCCESS", ["UnsetBlackboard:SUCCESS"], [])
    assert bb.entry("k") is None
    assert rec.tick(tree, mode) == ("SUCCESS", ["UnsetBlackboard:SUCCESS"], [])  # missing is fine


def test_unset_blackboard_key_from_blackboard_names_the_entry() -> None:
    bb = _bb(which="target", target=1)
    tree, _ = build(node("UnsetBlackboard", key="{which}"), blackboard=bb)
    tree.tick_exactly_once()
    assert bb.entry("target") is None and bb.get("which") == "target"


def test_unset_blackboard_only_local() -> None:
    # In a subtree, the caller's entry is not removed.
    bb = _bb(k=1)
    tree, rec = build(subtree("Sub", _autoremap="true"), trees={"Sub": node("UnsetBlackboard", key="k")}, blackboard=bb)
    assert rec.tick(tree) == ("SUCCESS", ["UnsetBlackboard:SUCCESS"], [])
    assert bb.get("k") == 1


# --------------------------------------------------------------------------------------------
# Sleep
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", MODES)
def test_sleep(mode: str) -> None:
    # t (s) | event                  | root
    # 0     | tick: timer 0.1 s      | RUNNING
    # 0.05  | tick                   | RUNNING
    # 0.1   | timer fires, wake-up   |
    # 0.1   | tick                   | SUCCESS
    clk = VirtualClock()
    tree, rec = build(node("Sleep", msec=100), clock=clk)
    assert rec.tick(tree, mode) == ("RUNNING", ["Sleep:RUNNING"], [])
    clk.advance(0.05)
    assert clk.fire_due() == 0
    assert rec.tick(tree, mode) == ("RUNNING", ["Sleep:RUNNING"], [])
    clk.advance(0.05)
    tree.ctx.woken = False
    assert clk.fire_due() == 1
    assert tree.ctx.woken is True
    assert rec.tick(tree, mode) == ("SUCCESS", ["Sleep:SUCCESS"], [])
    assert rec.tick(tree, mode) == ("RUNNING", ["Sleep:RUNNING"], [])  # a new sleep


@pytest.mark.parametrize("mode", MODES)
def test_sleep_zero_succeeds_at_once(mode: str) -> None:
    clk = VirtualClock()
    tree, rec = build(node("Sleep", msec=0), clock=clk)
    assert rec.tick(tree, mode) == ("SUCCESS", ["Sleep:SUCCESS"], [])
    assert clk.next_deadline() is None


@pytest.mark.parametrize("mode", MODES)
def test_sleep_halt_cancels_the_timer(mode: str) -> None:
    clk = VirtualClock()
    tree, rec = build(node("Sleep", msec=100), clock=clk)
    assert rec.tick(tree, mode) == ("RUNNING", ["Sleep:RUNNING"], [])
    rec.clear()
    tree.halt_tree()
    assert rec.halts == ["Sleep"] and tree.root.status == IDLE
    assert clk.next_deadline() is None
    assert rec.tick(tree, mode) == ("RUNNING", ["Sleep:RUNNING"], [])
    assert clk.next_deadline() == pytest.approx(0.1)


def test_sleep_msec_from_blackboard_and_missing() -> None:
    clk = VirtualClock()
    tree, rec = build(node("Sleep", msec="{ms}"), clock=clk, blackboard=_bb(ms=20))
    assert rec.tick(tree) == ("RUNNING", ["Sleep:RUNNING"], [])
    assert clk.next_deadline() == pytest.approx(0.02)
    tree, _ = build(node("Sleep"))
    with pytest.raises(NodeRuntimeError, match="msec"):
        tree.tick_exactly_once()


def test_sleep_is_stateful_running_status_is_stored() -> None:
    tree, _ = build(node("Sleep", msec=5))
    tree.tick_exactly_once()
    assert tree.root.status == RUNNING


# --------------------------------------------------------------------------------------------
# WasEntryUpdated
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("entry", ["k", "{k}"])
def test_was_entry_updated(mode: str, entry: str) -> None:
    # tick | k                       | root
    # 1    | missing / never written | FAILURE
    # 2    | written                 | SUCCESS
    # 3    | unchanged               | FAILURE
    # 4    | written twice           | SUCCESS
    bb = Blackboard()
    tree, rec = build(node("WasEntryUpdated", entry=entry), blackboard=bb)
    assert rec.tick(tree, mode) == ("FAILURE", ["WasEntryUpdated:FAILURE"], [])
    bb.set("k", 1)
    assert rec.tick(tree, mode) == ("SUCCESS", ["WasEntryUpdated:SUCCESS"], [])
    assert rec.tick(tree, mode) == ("FAILURE", ["WasEntryUpdated:FAILURE"], [])
    bb.set("k", 1)
    bb.set("k", 1)
    assert rec.tick(tree, mode) == ("SUCCESS", ["WasEntryUpdated:SUCCESS"], [])


def test_was_entry_updated_first_tick_sees_earlier_writes() -> None:
    tree, rec = build(node("WasEntryUpdated", entry="k"), blackboard=_bb(k=0))
    assert rec.tick(tree) == ("SUCCESS", ["WasEntryUpdated:SUCCESS"], [])


def test_was_entry_updated_removed_entry_fails() -> None:
    bb = _bb(k=0)
    tree, rec = build(node("WasEntryUpdated", entry="k"), blackboard=bb)
    tree.tick_exactly_once()
    bb.unset("k")
    assert rec.tick(tree) == ("FAILURE", ["WasEntryUpdated:FAILURE"], [])


def test_was_entry_updated_missing_port_is_a_build_error() -> None:
    with pytest.raises(LoweringError, match="entry"):
        build(node("WasEntryUpdated"))
