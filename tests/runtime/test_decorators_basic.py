"""Status-mapping decorators: Inverter, ForceSuccess, ForceFailure, KeepRunningUntilFailure, KeepRunningUntilSuccess.

Every test ticks the tree in both tick modes (none of these nodes yields, so the expectations are
identical) and asserts, per tick, (root status, ordered leaf ticks, halted nodes). A SKIPPED child is
produced without scripts by ``SkipUnlessUpdated`` on an entry that was never written.
"""

from __future__ import annotations

import pytest

from costbt_dsl.compile.lower import LoweringError
from costbt_dsl.ir.document import Node
from costbt_dsl.runtime.blackboard import Blackboard
from costbt_dsl.runtime.engine import Tree
from costbt_dsl.runtime.node import NodeRuntimeError
from costbt_dsl.runtime.status import IDLE, RUNNING
from costbt_dsl.testing.build import build, node
from costbt_dsl.testing.recorder import Recorder

MODES = ("once", "exactly-once")
Row = tuple[str, list[str], list[str]]


def run_table(tree: Tree, rec: Recorder, mode: str, table: list[Row]) -> None:
    """Tick once per row and compare (status, leaf ticks, halts)."""
    for i, row in enumerate(table, 1):
        assert rec.tick(tree, mode) == row, f"tick {i}"


def skipped(child_name: str = "A") -> Node:
    """A subtree that returns SKIPPED (SkipUnlessUpdated on an entry never written) until 'go' is set."""
    return node("SkipUnlessUpdated", node(child_name), entry="go")


# --------------------------------------------------------------------------------------------
# Inverter
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", MODES)
def test_inverter_swaps_completed_and_passes_running(mode: str) -> None:
    # tick | A       | root
    # 1    | RUNNING | RUNNING
    # 2    | SUCCESS | FAILURE
    # 3    | FAILURE | SUCCESS
    tree, rec = build(node("Inverter", node("A")), leaves={"A": ["RUNNING", "SUCCESS", "FAILURE"]})
    run_table(
        tree,
        rec,
        mode,
        [
            ("RUNNING", ["A:RUNNING"], []),
            ("FAILURE", ["A:SUCCESS"], []),
            ("SUCCESS", ["A:FAILURE"], []),
        ],
    )
    assert tree.root.children[0].status == IDLE  # the child was reset when it completed


@pytest.mark.parametrize("mode", MODES)
def test_inverter_halt_halts_running_child(mode: str) -> None:
    tree, rec = build(node("Inverter", node("A")), leaves={"A": ["RUNNING"]})
    assert rec.tick(tree, mode) == ("RUNNING", ["A:RUNNING"], [])
    rec.clear()
    tree.halt_tree()
    assert rec.halts == ["Inverter", "A"]
    assert tree.root.status == IDLE and tree.root.children[0].status == IDLE


@pytest.mark.parametrize("mode", MODES)
def test_inverter_passes_skipped_and_keeps_running_stored(mode: str) -> None:
    # BT.CPP sets the Inverter RUNNING before ticking the child; a SKIPPED result is not stored,
    # so the Inverter stays RUNNING and is *halted* by whoever resets it.
    tree, rec = build(node("Inverter", skipped()))
    assert rec.tick(tree, mode) == ("SKIPPED", [], [])
    assert tree.root.status == RUNNING
    rec.clear()
    tree.halt_tree()
    assert rec.halts == ["Inverter"]
    assert tree.root.status == IDLE


@pytest.mark.parametrize("mode", MODES)
def test_inverter_inside_sequence_with_skipped_child_is_halted_at_the_end(mode: str) -> None:
    # Sequence[Inverter(skipped), B]: the Inverter is SKIPPED (stored RUNNING), B succeeds, the
    # Sequence resets its children at the end and thereby halts the Inverter.
    tree, rec = build(node("Sequence", node("Inverter", skipped()), node("B")), leaves={"B": ["SUCCESS"]})
    assert rec.tick(tree, mode) == ("SUCCESS", ["B:SUCCESS"], ["Inverter"])


# --------------------------------------------------------------------------------------------
# ForceSuccess / ForceFailure
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize(("node_id", "forced"), [("ForceSuccess", "SUCCESS"), ("ForceFailure", "FAILURE")])
def test_force_maps_completed_passes_running(mode: str, node_id: str, forced: str) -> None:
    # tick | A       | root
    # 1    | RUNNING | RUNNING
    # 2    | SUCCESS | forced
    # 3    | FAILURE | forced
    tree, rec = build(node(node_id, node("A")), leaves={"A": ["RUNNING", "SUCCESS", "FAILURE"]})
    run_table(
        tree,
        rec,
        mode,
        [("RUNNING", ["A:RUNNING"], []), (forced, ["A:SUCCESS"], []), (forced, ["A:FAILURE"], [])],
    )
    assert tree.root.children[0].status == IDLE


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("node_id", ["ForceSuccess", "ForceFailure"])
def test_force_passes_skipped(mode: str, node_id: str) -> None:
    bb = Blackboard()
    tree, rec = build(node(node_id, skipped()), blackboard=bb, leaves={"A": ["SUCCESS"]})
    # 1: go never written → SKIPPED (A not ticked); stored status RUNNING (BT.CPP quirk)
    assert rec.tick(tree, mode) == ("SKIPPED", [], [])
    assert tree.root.status == RUNNING
    # 2: go written → A ticked → forced result
    bb.set("go", 1)
    expected = "SUCCESS" if node_id == "ForceSuccess" else "FAILURE"
    assert rec.tick(tree, mode) == (expected, ["A:SUCCESS"], [])
    assert tree.root.status == IDLE


# --------------------------------------------------------------------------------------------
# KeepRunningUntilFailure
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", MODES)
def test_keep_running_until_failure(mode: str) -> None:
    # tick | A       | root
    # 1    | SUCCESS | RUNNING (A reset)
    # 2    | RUNNING | RUNNING
    # 3    | SUCCESS | RUNNING
    # 4    | FAILURE | FAILURE
    tree, rec = build(
        node("KeepRunningUntilFailure", node("A")), leaves={"A": ["SUCCESS", "RUNNING", "SUCCESS", "FAILURE"]}
    )
    run_table(
        tree,
        rec,
        mode,
        [
            ("RUNNING", ["A:SUCCESS"], []),
            ("RUNNING", ["A:RUNNING"], []),
            ("RUNNING", ["A:SUCCESS"], []),
            ("FAILURE", ["A:FAILURE"], []),
        ],
    )
    assert tree.root.children[0].status == IDLE


@pytest.mark.parametrize("mode", MODES)
def test_keep_running_until_failure_does_not_yield(mode: str) -> None:
    # A synchronous SUCCESS is not followed by a wake-up: one tick call ticks A once in both modes.
    tree, rec = build(node("KeepRunningUntilFailure", node("A")), leaves={"A": ["SUCCESS"]})
    run_table(tree, rec, mode, [("RUNNING", ["A:SUCCESS"], [])] * 3)
    assert tree.ctx.woken is False


@pytest.mark.parametrize("mode", MODES)
def test_keep_running_until_failure_turns_skipped_into_running(mode: str) -> None:
    tree, rec = build(node("KeepRunningUntilFailure", skipped()))
    run_table(tree, rec, mode, [("RUNNING", [], []), ("RUNNING", [], [])])
    assert tree.root.status == RUNNING


@pytest.mark.parametrize("mode", MODES)
def test_keep_running_until_failure_halt(mode: str) -> None:
    tree, rec = build(node("KeepRunningUntilFailure", node("A")), leaves={"A": ["RUNNING"]})
    assert rec.tick(tree, mode) == ("RUNNING", ["A:RUNNING"], [])
    rec.clear()
    tree.halt_tree()
    assert rec.halts == ["KeepRunningUntilFailure", "A"]


# --------------------------------------------------------------------------------------------
# KeepRunningUntilSuccess (costbt, SPEC §4)
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", MODES)
def test_keep_running_until_success(mode: str) -> None:
    # tick | A       | root
    # 1    | FAILURE | RUNNING (A reset, tried again next tick)
    # 2    | RUNNING | RUNNING
    # 3    | FAILURE | RUNNING
    # 4    | SUCCESS | SUCCESS
    tree, rec = build(
        node("KeepRunningUntilSuccess", node("A")), leaves={"A": ["FAILURE", "RUNNING", "FAILURE", "SUCCESS"]}
    )
    run_table(
        tree,
        rec,
        mode,
        [
            ("RUNNING", ["A:FAILURE"], []),
            ("RUNNING", ["A:RUNNING"], []),
            ("RUNNING", ["A:FAILURE"], []),
            ("SUCCESS", ["A:SUCCESS"], []),
        ],
    )
    assert tree.root.children[0].status == IDLE


@pytest.mark.parametrize("mode", MODES)
def test_keep_running_until_success_failed_child_is_reset_not_halted(mode: str) -> None:
    tree, rec = build(node("KeepRunningUntilSuccess", node("A")), leaves={"A": ["FAILURE"]})
    assert rec.tick(tree, mode) == ("RUNNING", ["A:FAILURE"], [])
    assert tree.root.children[0].status == IDLE
    assert tree.ctx.woken is False


@pytest.mark.parametrize("mode", MODES)
def test_keep_running_until_success_skipped_child_gives_running(mode: str) -> None:
    tree, rec = build(node("KeepRunningUntilSuccess", skipped()))
    assert rec.tick(tree, mode) == ("RUNNING", [], [])


@pytest.mark.parametrize("mode", MODES)
def test_keep_running_until_success_halt(mode: str) -> None:
    tree, rec = build(node("KeepRunningUntilSuccess", node("A")), leaves={"A": ["RUNNING"]})
    assert rec.tick(tree, mode) == ("RUNNING", ["A:RUNNING"], [])
    rec.clear()
    tree.halt_tree()
    assert rec.halts == ["KeepRunningUntilSuccess", "A"]


# --------------------------------------------------------------------------------------------
# Errors and construction
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "root",
    [
        node("Inverter", node("A")),
        node("ForceSuccess", node("A")),
        node("ForceFailure", node("A")),
        node("KeepRunningUntilSuccess", node("A")),
        node("Repeat", node("A"), num_cycles=2),
        node("RetryUntilSuccessful", node("A"), num_attempts=2),
        node("Timeout", node("A"), msec=10),
        node("RunOnce", node("A")),
    ],
    ids=lambda n: n.id,
)
def test_child_returning_idle_raises(root: Node) -> None:
    tree, _ = build(root, leaves={"A": ["IDLE"]}, leaf_impl="scripted")  # a user node refuses IDLE itself
    with pytest.raises(NodeRuntimeError) as err:
        tree.tick_exactly_once()
    assert err.value.node is tree.root


def test_decorator_needs_exactly_one_child() -> None:
    with pytest.raises(LoweringError, match="exactly one child"):
        build(node("Inverter", node("A"), node("B")))


def test_prepare_caches_the_instrumented_child_tick() -> None:
    # With an observer attached, the decorator must tick the child's *instrumented* tick.
    tree, rec = build(node("Inverter", node("A")), leaves={"A": ["SUCCESS"]})
    assert rec.tick(tree) == ("FAILURE", ["A:SUCCESS"], [])
    tree2, rec2 = build(node("Inverter", node("A")), leaves={"A": ["SUCCESS"]}, record=False)
    assert rec2.tick(tree2) == ("FAILURE", [], [])
