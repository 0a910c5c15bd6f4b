"""A pre-condition that short-circuits a scripted leaf under ``costbt run --backend dry-run`` (BT.CPP parity).

In BT.CPP a node whose ``_failureIf``, ``_successIf``, ``_skipIf`` or ``_while`` decides its tick is not
ticked: its ``tick()`` is not called. So the trace's ``leaf`` event for it carries ``precondition`` (the
attribute that decided), and the script's queue for the leaf does not advance: the leaf's next real tick
returns the script's first entry. Every run goes through the command line, as a user runs it, in both
tick modes; the traces are read back by ``costbt diagram --trace`` and ``costbt plot``.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from costbt_dsl.cli.app import app

runner = CliRunner()
MODES = ("once", "exactly-once")

#: tick k runs the Script first (x becomes k), then the guarded leaf A, then B (which counts A's result).
TREE = """\
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <Script code="x := x + 1"/>
      <ForceSuccess><Grasp name="A" {attr}="{expr}"/></ForceSuccess>
    </Sequence>
  </BehaviorTree>
  <TreeNodesModel><Action ID="Grasp"/></TreeNodesModel>
</root>
"""

SCRIPT = """\
ticks: 3
blackboard: {x: 0}
leaves:
  A: [FAILURE, RUNNING, SUCCESS]
"""

#: attribute, its script (fires at tick 1 only, when x == 1), the status it gives.
KINDS = [
    ("_failureIf", "x == 1", "FAILURE"),
    ("_successIf", "x == 1", "SUCCESS"),
    ("_skipIf", "x == 1", "SKIPPED"),
    ("_while", "x != 1", "SKIPPED"),
]


def invoke(*args: str) -> tuple[int, str, str]:
    r = runner.invoke(app, list(args))
    assert "Traceback" not in r.stdout + r.stderr, r.stdout + r.stderr
    return r.exit_code, r.stdout, r.stderr


def run_traced(tmp_path: Path, tree: str, script: str, mode: str) -> tuple[str, list[dict[str, object]]]:
    """Run ``tree`` under ``script``; return the trace's path and its events."""
    (tmp_path / "t.xml").write_text(tree)
    (tmp_path / "s.yaml").write_text(script)
    trace = tmp_path / "t.jsonl"
    args = ("run", str(tmp_path / "t.xml"), "--backend", "dry-run", "--script", str(tmp_path / "s.yaml"))
    code, out, err = invoke(*args, "--tick-mode", mode, "--trace", str(trace))
    assert code == 0, out + err
    return str(trace), [json.loads(line) for line in trace.read_text().splitlines()]


def leaf_events(events: list[dict[str, object]], node: str) -> list[dict[str, object]]:
    return [e for e in events if e["event"] == "leaf" and e["node"] == node]


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize(("attr", "expr", "fired"), KINDS)
def test_short_circuited_leaf_is_marked_and_its_queue_kept(
    tmp_path: Path, mode: str, attr: str, expr: str, fired: str
) -> None:
    _, events = run_traced(tmp_path, TREE.format(attr=attr, expr=expr), SCRIPT, mode)
    a = leaf_events(events, "A")
    # tick 1: decided by the pre-condition; ticks 2 and 3: the script's first and second entries
    assert [(e["tick"], e["status"], e.get("precondition")) for e in a] == [
        (1, fired, attr),
        (2, "FAILURE", None),
        (3, "RUNNING", None),
    ]
    assert "precondition" not in a[1] and "precondition" not in a[2]  # a real tick's event is as it always was


@pytest.mark.parametrize("mode", MODES)
def test_while_false_while_running_halts_and_marks(tmp_path: Path, mode: str) -> None:
    # A runs at ticks 1 and 2; at tick 3 its _while is false: halted (not ticked), SKIPPED; at tick 4
    # it starts again and gets the script's third entry (the halt consumed nothing).
    tree = TREE.format(attr="_while", expr="x != 3").replace("<Sequence>", "<ReactiveSequence>")
    tree = tree.replace("</Sequence>", "</ReactiveSequence>")
    script = "ticks: 4\nblackboard: {x: 0}\nleaves:\n  A: [RUNNING, RUNNING, SUCCESS]\n"
    _, events = run_traced(tmp_path, tree, script, mode)
    a = leaf_events(events, "A")
    assert [(e["tick"], e["status"], e.get("precondition")) for e in a] == [
        (1, "RUNNING", None),
        (2, "RUNNING", None),
        (3, "SKIPPED", "_while"),
        (4, "SUCCESS", None),
    ]
    tick3 = [e for e in events if e.get("tick") == 3 and e.get("path") == "A"]
    assert [(e["event"], e.get("from"), e.get("to"), e.get("precondition")) for e in tick3] == [
        ("halt", None, None, "_while"),
        ("status", "RUNNING", "IDLE", "_while"),
        ("leaf", None, None, "_while"),
    ]  # one status event for the halt (it was written twice)


@pytest.mark.parametrize(("attr", "fired"), [("_failureIf", "FAILURE"), ("_successIf", "SUCCESS")])
def test_status_event_of_a_decided_node_says_so(tmp_path: Path, attr: str, fired: str) -> None:
    # a control decided by its own pre-condition: its children are not ticked, its status event says why
    tree = f"""\
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <ForceSuccess>
      <Sequence name="Seq" {attr}="go == 0"><Grasp name="A"/></Sequence>
    </ForceSuccess>
  </BehaviorTree>
  <TreeNodesModel><Action ID="Grasp"/></TreeNodesModel>
</root>
"""
    script = "ticks: 2\nblackboard: {go: 0}\nleaves:\n  A: [FAILURE]\nevents:\n  - {before_tick: 2, set: {go: 1}}\n"
    _, events = run_traced(tmp_path, tree, script, "exactly-once")
    seq = [e for e in events if e["event"] == "status" and e["path"] == "Seq"]
    assert [(e["tick"], e["from"], e["to"], e.get("precondition")) for e in seq] == [
        (1, "IDLE", fired, attr),
        (1, fired, "IDLE", None),  # the parent's reset is not the pre-condition's doing
        (2, "IDLE", "FAILURE", None),  # a real tick (A failed): the same change, without the field
        (2, "FAILURE", "IDLE", None),
    ]
    assert [e["tick"] for e in leaf_events(events, "A")] == [2]


def test_tree_without_preconditions_has_no_precondition_field(tmp_path: Path) -> None:
    tree = TREE.replace(' {attr}="{expr}"', "")
    _, events = run_traced(tmp_path, tree, SCRIPT, "once")
    assert all("precondition" not in e for e in events)


GOLDEN = Path(__file__).resolve().parents[2] / "tests" / "golden" / "experiment.trace.jsonl"
REPO = Path(__file__).resolve().parents[2]


def test_golden_trace_is_byte_identical(tmp_path: Path) -> None:
    trace = tmp_path / "experiment.jsonl"
    tree = str(REPO / "trees" / "paper" / "experiment.xml")
    script = str(REPO / "trees" / "paper" / "experiment.script.yaml")
    code, out, err = invoke("run", tree, "--backend", "dry-run", "--script", script, "--trace", str(trace))
    assert code == 0, out + err
    assert trace.read_bytes() == GOLDEN.read_bytes()


def test_diagram_and_plot_read_a_trace_with_preconditions(tmp_path: Path) -> None:
    path, events = run_traced(tmp_path, TREE.format(attr="_skipIf", expr="x == 1"), SCRIPT, "once")
    assert any("precondition" in e for e in events)
    out = tmp_path / "d.mmd"
    code, stdout, err = invoke("diagram", str(tmp_path / "t.xml"), "--trace", path, "--at", "1", "-o", str(out))
    assert code == 0, stdout + err
    assert out.read_text().strip()
    code, stdout, err = invoke("plot", path, "-o", str(tmp_path / "plots"))
    assert code == 0, stdout + err


def test_once_mode_internal_retick_and_subtree(tmp_path: Path) -> None:
    # SequenceWithMemory yields after A: in once mode the root is re-ticked inside the same call, and
    # there B is decided by _skipIf and the SubTree by _failureIf (its leaf C is not ticked: its queue kept)
    tree = """\
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Fallback>
      <SequenceWithMemory>
        <Grasp name="A"/>
        <Grasp name="B" _skipIf="go == 0"/>
        <SubTree ID="Inner" name="In" _failureIf="go == 0"/>
      </SequenceWithMemory>
      <SubTree ID="Inner" name="In2"/>
    </Fallback>
  </BehaviorTree>
  <BehaviorTree ID="Inner"><Grasp name="C"/></BehaviorTree>
  <TreeNodesModel><Action ID="Grasp"/></TreeNodesModel>
</root>
"""
    script = "ticks: 1\nblackboard: {go: 0}\nleaves:\n  C: [SUCCESS, FAILURE]\n"
    _, events = run_traced(tmp_path, tree, script, "once")
    leaves = [(e["node"], e["status"], e.get("precondition")) for e in events if e["event"] == "leaf"]
    assert leaves == [("A", "SUCCESS", None), ("B", "SKIPPED", "_skipIf"), ("C", "SUCCESS", None)]
    inner = [
        (e["from"], e["to"], e.get("precondition")) for e in events if e["event"] == "status" and e["path"] == "In"
    ]
    assert inner == [("IDLE", "FAILURE", "_failureIf"), ("FAILURE", "IDLE", None)]
    # the only real tick of C (under In2) returned its first entry
    c = [e["path"] for e in events if e["event"] == "leaf" and e["node"] == "C"]
    assert c == ["In2/C"]
