"""What every built-in control shares: the registry, halt_tree, IDLE children, exceptions, the fast reset path."""

from __future__ import annotations

import pytest

from costbt_dsl.ir.catalogue import BUILTIN_SPECS
from costbt_dsl.ir.document import Node
from costbt_dsl.runtime.blackboard import Blackboard
from costbt_dsl.runtime.controls import NODES
from costbt_dsl.runtime.controls_base import has_plain_reset
from costbt_dsl.runtime.node import NodeRuntimeError
from costbt_dsl.runtime.registry import builtin_node_classes
from costbt_dsl.runtime.status import IDLE, RUNNING, SUCCESS
from costbt_dsl.testing.build import build, node

MODES = ("once", "exactly-once")

CONTROL_IDS = {
    "Sequence",
    "AsyncSequence",
    "SequenceWithMemory",
    "Fallback",
    "AsyncFallback",
    "ReactiveSequence",
    "ReactiveFallback",
    "Parallel",
    "ParallelAll",
    "IfThenElse",
    "WhileDoElse",
    "TryCatch",
    "Switch2",
    "Switch3",
    "Switch4",
    "Switch5",
    "Switch6",
}


def test_registry_has_every_builtin_control() -> None:
    assert set(NODES) == CONTROL_IDS
    assert {s.id for s in BUILTIN_SPECS if s.kind == "control"} == CONTROL_IDS
    classes = builtin_node_classes()
    for cid in CONTROL_IDS:
        assert classes[cid] is NODES[cid]
        assert NODES[cid].__doc__


@pytest.mark.parametrize("mode", MODES)
def test_halt_tree_halts_every_running_node(mode: str) -> None:
    # Sequence(Parallel(A:R, B:R), C) → halt_tree halts Sequence, Parallel, A, B (parents first)
    tree, rec = build(
        node("Sequence", node("Parallel", node("A"), node("B")), node("C")),
        leaves={"A": ["RUNNING"], "B": ["RUNNING"]},
    )
    assert rec.tick(tree, mode) == ("RUNNING", ["A:RUNNING", "B:RUNNING"], [])
    assert len(tree.running_nodes()) == 4
    rec.clear()
    tree.halt_tree()
    assert rec.halts == ["Sequence", "Parallel", "A", "B"]
    assert tree.running_nodes() == []
    assert [n.status for n in tree.nodes] == [IDLE] * 5


def _idle_child_trees() -> list[tuple[str, Node]]:
    idle = node("I")
    return [
        ("Sequence", node("Sequence", idle)),
        ("AsyncSequence", node("AsyncSequence", idle)),
        ("SequenceWithMemory", node("SequenceWithMemory", idle)),
        ("Fallback", node("Fallback", idle)),
        ("AsyncFallback", node("AsyncFallback", idle)),
        ("ReactiveSequence", node("ReactiveSequence", idle)),
        ("ReactiveFallback", node("ReactiveFallback", idle)),
        ("Parallel", node("Parallel", idle)),
        ("ParallelAll", node("ParallelAll", idle)),
        ("IfThenElse condition", node("IfThenElse", idle, node("T"))),
        ("IfThenElse branch", node("IfThenElse", node("C"), idle)),
        ("WhileDoElse condition", node("WhileDoElse", idle, node("D"))),
        ("WhileDoElse branch", node("WhileDoElse", node("C"), idle)),
        ("Switch2", node("Switch2", node("A"), node("B"), idle, variable="x", case_1="1", case_2="2")),
        ("TryCatch", node("TryCatch", idle, node("Catch"))),
    ]


@pytest.mark.parametrize(("label", "root"), _idle_child_trees(), ids=[t[0] for t in _idle_child_trees()])
def test_a_child_returning_idle_raises(label: str, root: Node) -> None:
    tree, _ = build(root, leaves={"I": ["IDLE"]}, leaf_impl="scripted")  # a user node refuses IDLE itself
    with pytest.raises(NodeRuntimeError, match="IDLE"):
        tree.tick_exactly_once()


def test_an_exception_leaves_the_index_where_bt_cpp_leaves_it() -> None:
    # The Parallel (2nd child) raises; the Sequence stays at it, so A is not re-ticked.
    tree, rec = build(node("Sequence", node("A"), node("Parallel", node("B"), success_count=5)))
    with pytest.raises(NodeRuntimeError, match="never succeed"):
        tree.tick_exactly_once()
    assert rec.leaves == ["A:SUCCESS"]
    rec.clear()
    with pytest.raises(NodeRuntimeError):
        tree.tick_exactly_once()
    assert rec.leaves == []
    tree.halt_tree()
    assert tree.root.status == IDLE


# --------------------------------------------------------------------------------------------
# The uninstrumented fast reset path behaves exactly like reset()
# --------------------------------------------------------------------------------------------

_MIXED = node(
    "ReactiveSequence",
    node("C1"),
    node(
        "Fallback",
        node("Sequence", node("A"), node("Parallel", node("B"), node("P"), success_count=1), node("C")),
        node("SequenceWithMemory", node("D"), node("E")),
        node("IfThenElse", node("C2"), node("F"), node("G")),
    ),
    node("WhileDoElse", node("C3"), node("H"), node("K")),
)
_MIXED_LEAVES: dict[str, object] = {
    "C1": {"returns": ["SUCCESS", "SUCCESS", "FAILURE"], "cycle": True},
    "A": {"returns": ["SUCCESS", "FAILURE", "RUNNING"], "cycle": True},
    "B": {"returns": ["RUNNING", "FAILURE"], "cycle": True},
    "P": {"returns": ["RUNNING", "RUNNING", "SUCCESS"], "cycle": True},
    "C": {"returns": ["FAILURE", "SUCCESS"], "cycle": True},
    "D": {"returns": ["RUNNING", "SUCCESS", "FAILURE"], "cycle": True},
    "E": {"returns": ["FAILURE", "RUNNING"], "cycle": True},
    "C2": {"returns": ["SUCCESS", "FAILURE"], "cycle": True},
    "F": {"returns": ["RUNNING", "FAILURE"], "cycle": True},
    "G": {"returns": ["RUNNING", "SUCCESS"], "cycle": True},
    "C3": {"returns": ["SUCCESS", "FAILURE", "FAILURE"], "cycle": True},
    "H": {"returns": ["RUNNING", "SUCCESS"], "cycle": True},
    "K": {"returns": ["RUNNING", "RUNNING", "FAILURE"], "cycle": True},
}


@pytest.mark.parametrize("mode", MODES)
def test_fast_reset_path_matches_the_instrumented_path(mode: str) -> None:
    observed, _ = build(_MIXED, leaves=_MIXED_LEAVES)  # type: ignore[arg-type]
    plain, _ = build(_MIXED, leaves=_MIXED_LEAVES, record=False)  # type: ignore[arg-type]
    assert not any(has_plain_reset(n) for n in observed.nodes)
    assert all(has_plain_reset(n) for n in plain.nodes)
    for i in range(60):
        assert observed.tick(mode) == plain.tick(mode), f"tick {i}"
        assert [n.status for n in observed.nodes] == [n.status for n in plain.nodes], f"tick {i}"
        if i % 17 == 16:
            observed.halt_tree()
            plain.halt_tree()


def test_fast_reset_path_still_halts_running_children() -> None:
    bb = Blackboard()
    tree, _ = build(
        node("ReactiveSequence", node("Cond"), node("A", _onHalted="halted := 1")),
        leaves={"Cond": ["SUCCESS", "FAILURE"], "A": ["RUNNING"]},
        blackboard=bb,
        record=False,
    )
    assert tree.tick_exactly_once() == RUNNING
    assert tree.root.children[1].status == RUNNING
    tree.tick_exactly_once()
    assert bb.get("halted") == 1  # _onHalted ran: the RUNNING child went through reset()
    assert [n.status for n in tree.nodes] == [IDLE] * 3


def test_flat_sequence_uninstrumented() -> None:
    tree, _ = build(node("Sequence", *[node(f"L{i}") for i in range(100)]), record=False)
    for _ in range(3):
        assert tree.tick_exactly_once() == SUCCESS
    assert all(n.status == IDLE for n in tree.nodes)
