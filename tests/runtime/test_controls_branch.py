"""IfThenElse and WhileDoElse against scripted leaves, in both tick modes (neither yields).

Per tick call: (root status, ordered leaf ticks, halted nodes). IfThenElse decides its branch once;
WhileDoElse re-ticks its condition every tick and halts the branch it leaves.
"""

from __future__ import annotations

import pytest

from costbt_dsl.runtime.engine import Tree
from costbt_dsl.runtime.node import NodeRuntimeError
from costbt_dsl.runtime.status import FAILURE, IDLE, RUNNING
from costbt_dsl.testing.build import build, node
from costbt_dsl.testing.recorder import Recorder

MODES = ("once", "exactly-once")
Row = tuple[str, list[str], list[str]]


def run_table(tree: Tree, rec: Recorder, mode: str, table: list[Row]) -> None:
    """Tick once per row and compare (status, leaf ticks, halts)."""
    for i, row in enumerate(table, 1):
        assert rec.tick(tree, mode) == row, f"tick {i}"


# --------------------------------------------------------------------------------------------
# IfThenElse
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", MODES)
def test_if_then_else_does_not_retick_the_condition_while_the_branch_runs(mode: str) -> None:
    # tick | C | T | E | root
    # 1    | S | R | - | RUNNING
    # 2    | - | R | - | RUNNING  (condition not re-ticked)
    # 3    | - | S | - | SUCCESS
    # 4    | F | - | F | FAILURE  (new run: the condition is ticked again)
    tree, rec = build(
        node("IfThenElse", node("C"), node("T"), node("E")),
        leaves={"C": ["SUCCESS", "FAILURE"], "T": ["RUNNING", "RUNNING", "SUCCESS"], "E": ["FAILURE"]},
    )
    run_table(
        tree,
        rec,
        mode,
        [
            ("RUNNING", ["C:SUCCESS", "T:RUNNING"], []),
            ("RUNNING", ["T:RUNNING"], []),
            ("SUCCESS", ["T:SUCCESS"], []),
            ("FAILURE", ["C:FAILURE", "E:FAILURE"], []),
        ],
    )
    assert [n.status for n in tree.nodes] == [IDLE] * 4


@pytest.mark.parametrize("mode", MODES)
def test_if_then_else_condition_running(mode: str) -> None:
    # 1 | C:R | RUNNING ; 2 | C:S T:S | SUCCESS
    tree, rec = build(node("IfThenElse", node("C"), node("T"), node("E")), leaves={"C": ["RUNNING", "SUCCESS"]})
    run_table(tree, rec, mode, [("RUNNING", ["C:RUNNING"], []), ("SUCCESS", ["C:SUCCESS", "T:SUCCESS"], [])])


@pytest.mark.parametrize("mode", MODES)
def test_if_then_else_with_two_children_fails_and_leaves_the_condition_failed(mode: str) -> None:
    # 1 | C:F | FAILURE   (the condition is not reset: it still holds FAILURE)
    tree, rec = build(node("IfThenElse", node("C"), node("T")), leaves={"C": ["FAILURE"]})
    assert rec.tick(tree, mode) == ("FAILURE", ["C:FAILURE"], [])
    assert tree.root.status == IDLE
    assert tree.root.children[0].status == FAILURE


@pytest.mark.parametrize("mode", MODES)
def test_if_then_else_halt_forgets_the_branch(mode: str) -> None:
    # 1 | C:S T:R | RUNNING ; halt_tree: IfThenElse, T ; 2 | C:F E:S | SUCCESS
    tree, rec = build(
        node("IfThenElse", node("C"), node("T"), node("E")),
        leaves={"C": ["SUCCESS", "FAILURE"], "T": ["RUNNING"]},
    )
    assert rec.tick(tree, mode) == ("RUNNING", ["C:SUCCESS", "T:RUNNING"], [])
    rec.clear()
    tree.halt_tree()
    assert rec.halts == ["IfThenElse", "T"]
    assert rec.tick(tree, mode) == ("SUCCESS", ["C:FAILURE", "E:SUCCESS"], [])


@pytest.mark.parametrize("mode", MODES)
def test_if_then_else_skipped_branch_is_returned(mode: str) -> None:
    tree, rec = build(node("IfThenElse", node("C"), node("T", _skipIf="true"), node("E")))
    assert rec.tick(tree, mode) == ("SKIPPED", ["C:SUCCESS", "T:SKIPPED"], [])
    assert tree.root.children[0].status == IDLE  # every child was reset


def test_if_then_else_skipped_condition_raises() -> None:
    tree, _ = build(node("IfThenElse", node("C", _skipIf="true"), node("T"), node("E")))
    with pytest.raises(NodeRuntimeError, match="SKIPPED"):
        tree.tick_once()


@pytest.mark.parametrize("count", [1, 4])
def test_if_then_else_wrong_child_count_raises_at_tick(count: int) -> None:
    tree, _ = build(node("IfThenElse", *[node(f"L{i}") for i in range(count)]))  # building is fine
    with pytest.raises(NodeRuntimeError, match="2 or 3 children"):
        tree.tick_exactly_once()


# --------------------------------------------------------------------------------------------
# WhileDoElse
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", MODES)
def test_while_do_else_is_reactive_and_halts_the_other_branch(mode: str) -> None:
    # tick | C | D | E | root
    # 1    | S | R | - | RUNNING
    # 2    | S | R | - | RUNNING
    # 3    | F | - | R | RUNNING, halts D
    # 4    | S | R | - | RUNNING, halts E
    # 5    | S | S | - | SUCCESS
    tree, rec = build(
        node("WhileDoElse", node("C"), node("D"), node("E")),
        leaves={
            "C": ["SUCCESS", "SUCCESS", "FAILURE", "SUCCESS"],
            "D": ["RUNNING", "RUNNING", "RUNNING", "SUCCESS"],
            "E": ["RUNNING"],
        },
    )
    run_table(
        tree,
        rec,
        mode,
        [
            ("RUNNING", ["C:SUCCESS", "D:RUNNING"], []),
            ("RUNNING", ["C:SUCCESS", "D:RUNNING"], []),
            ("RUNNING", ["C:FAILURE", "E:RUNNING"], ["D"]),
            ("RUNNING", ["C:SUCCESS", "D:RUNNING"], ["E"]),
            ("SUCCESS", ["C:SUCCESS", "D:SUCCESS"], []),
        ],
    )
    assert [n.status for n in tree.nodes] == [IDLE] * 4


@pytest.mark.parametrize("mode", MODES)
def test_while_do_else_with_two_children_fails_when_the_condition_fails(mode: str) -> None:
    # 1 | C:S D:R | RUNNING ; 2 | C:F | FAILURE, halts D
    tree, rec = build(node("WhileDoElse", node("C"), node("D")), leaves={"C": ["SUCCESS", "FAILURE"], "D": ["RUNNING"]})
    run_table(tree, rec, mode, [("RUNNING", ["C:SUCCESS", "D:RUNNING"], []), ("FAILURE", ["C:FAILURE"], ["D"])])
    assert [n.status for n in tree.nodes] == [IDLE] * 3


@pytest.mark.parametrize("mode", MODES)
def test_while_do_else_condition_running_leaves_the_branch_running(mode: str) -> None:
    # 1 | C:S D:R | RUNNING ; 2 | C:R | RUNNING (D not ticked, not halted)
    tree, rec = build(
        node("WhileDoElse", node("C"), node("D"), node("E")),
        leaves={"C": {"kind": "condition", "returns": ["SUCCESS", "RUNNING"]}, "D": ["RUNNING"]},
    )
    run_table(tree, rec, mode, [("RUNNING", ["C:SUCCESS", "D:RUNNING"], []), ("RUNNING", ["C:RUNNING"], [])])
    assert tree.root.children[1].status == RUNNING


@pytest.mark.parametrize("mode", MODES)
def test_while_do_else_completed_branch_resets_all(mode: str) -> None:
    tree, rec = build(node("WhileDoElse", node("C"), node("D"), node("E")), leaves={"C": ["FAILURE"]})
    assert rec.tick(tree, mode) == ("SUCCESS", ["C:FAILURE", "E:SUCCESS"], [])
    assert [n.status for n in tree.nodes] == [IDLE] * 4


def test_while_do_else_skipped_condition_raises() -> None:
    tree, _ = build(node("WhileDoElse", node("C", _skipIf="true"), node("D")))
    with pytest.raises(NodeRuntimeError, match="SKIPPED"):
        tree.tick_once()


@pytest.mark.parametrize("count", [1, 4])
def test_while_do_else_wrong_child_count_raises_at_tick(count: int) -> None:
    tree, _ = build(node("WhileDoElse", *[node(f"L{i}") for i in range(count)]))
    with pytest.raises(NodeRuntimeError, match="2 or 3 children"):
        tree.tick_exactly_once()
