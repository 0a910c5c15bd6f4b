"""Nav2's control nodes of the Nav2 example (examples/nav2/nav2_nodes.py): status per tick, halts, resets.

The trees' leaves are ``Play``: a leaf that returns the next status of its ``returns`` script on
every tick, whatever it returned before (as the dry-run backend's scripted leaves do; the last entry
repeats). Each test ticks the root once per step (``tick_exactly_once``) on a virtual clock and
compares the root's status, the leaves ticked (``name:STATUS``, in order) and the nodes halted. The
last test runs a Nav2-shaped tree with ``costbt run --nodes … --script …`` (dry-run scripted leaves).
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from costbt_dsl import ConditionNode, Factory, InputPort, NodeError, NodeStatus, Observer, VirtualClock

REPO = Path(__file__).resolve().parents[2]
NODES = REPO / "examples" / "nav2" / "nav2_nodes.py"


class Play(ConditionNode):
    """Returns the next status of ``returns`` (``RUNNING;SUCCESS``) on every tick; the last one repeats."""

    provided_ports = (InputPort("returns", str),)

    def setup(self) -> None:
        self.played = 0

    def tick(self) -> NodeStatus:
        script = self.get_input("returns").split(";")
        status = NodeStatus[script[min(self.played, len(script) - 1)]]
        self.played += 1
        return status


class Record(Observer):
    """The leaves ticked and the nodes halted."""

    def __init__(self) -> None:
        self.leaves: list[str] = []
        self.halted: list[str] = []

    def on_leaf(self, node: Any, status: int) -> None:
        self.leaves.append(f"{node.name}:{NodeStatus(status).name}")

    def on_halt(self, node: Any) -> None:
        self.halted.append(node.name)


class Run:
    """A tree of Nav2's nodes and Play leaves, ticked step by step."""

    def __init__(self, body: str, blackboard: dict[str, Any] | None = None) -> None:
        factory = Factory()
        factory.load_nodes(str(NODES))
        factory.register(Play)
        self.record = Record()
        self.clock = VirtualClock()
        xml = f'<root BTCPP_format="4"><BehaviorTree ID="Main">{body}</BehaviorTree></root>'
        self.tree = factory.create_tree_from_text(
            xml, blackboard=blackboard or {}, clock=self.clock, observers=[self.record]
        )

    def tick(self, at: float | None = None) -> tuple[str, list[str], list[str]]:
        """One root tick (at simulated time ``at`` if given): root status, leaves ticked, nodes halted."""
        if at is not None:
            self.clock.advance(at - self.clock.now())
        self.record.leaves.clear()
        self.record.halted.clear()
        status = self.tree.tick_exactly_once()
        return NodeStatus(status).name, list(self.record.leaves), list(self.record.halted)


def _play(name: str, returns: str, **attrs: str) -> str:
    extra = "".join(f' {k}="{v}"' for k, v in attrs.items())
    return f'<Play name="{name}" returns="{returns}"{extra}/>'


# --- RecoveryNode


def test_recovery_node_succeeds_with_its_first_child_without_the_recovery() -> None:
    run = Run(f'<RecoveryNode number_of_retries="2">{_play("A", "SUCCESS")}{_play("R", "SUCCESS")}</RecoveryNode>')
    assert run.tick() == ("SUCCESS", ["A:SUCCESS"], [])


def test_recovery_node_retries_in_the_same_tick_until_the_first_child_succeeds() -> None:
    run = Run(
        f'<RecoveryNode number_of_retries="2">{_play("A", "FAILURE;FAILURE;SUCCESS")}{_play("R", "SUCCESS")}'
        "</RecoveryNode>"
    )
    assert run.tick() == ("SUCCESS", ["A:FAILURE", "R:SUCCESS", "A:FAILURE", "R:SUCCESS", "A:SUCCESS"], [])


def test_recovery_node_fails_when_the_retries_are_used_up_and_starts_afresh_next_time() -> None:
    run = Run(f'<RecoveryNode number_of_retries="1">{_play("A", "FAILURE")}{_play("R", "SUCCESS")}</RecoveryNode>')
    assert run.tick() == ("FAILURE", ["A:FAILURE", "R:SUCCESS", "A:FAILURE"], [])
    assert run.tick() == ("FAILURE", ["A:FAILURE", "R:SUCCESS", "A:FAILURE"], [])


def test_recovery_node_default_is_one_retry() -> None:
    run = Run(f"<RecoveryNode>{_play('A', 'FAILURE')}{_play('R', 'SUCCESS')}</RecoveryNode>")
    assert run.tick() == ("FAILURE", ["A:FAILURE", "R:SUCCESS", "A:FAILURE"], [])


def test_recovery_node_fails_when_the_recovery_fails() -> None:
    run = Run(f'<RecoveryNode number_of_retries="5">{_play("A", "FAILURE")}{_play("R", "FAILURE")}</RecoveryNode>')
    assert run.tick() == ("FAILURE", ["A:FAILURE", "R:FAILURE"], [])


def test_recovery_node_resumes_the_running_child() -> None:
    run = Run(
        f'<RecoveryNode number_of_retries="1">{_play("A", "RUNNING;FAILURE;RUNNING;SUCCESS")}'
        f"{_play('R', 'RUNNING;SUCCESS')}</RecoveryNode>"
    )
    assert run.tick() == ("RUNNING", ["A:RUNNING"], [])
    assert run.tick() == ("RUNNING", ["A:FAILURE", "R:RUNNING"], [])
    assert run.tick() == ("RUNNING", ["R:SUCCESS", "A:RUNNING"], [])
    assert run.tick() == ("SUCCESS", ["A:SUCCESS"], [])


def test_recovery_node_halted_during_its_recovery_starts_again_with_the_first_child() -> None:
    run = Run(
        f"<ReactiveSequence>{_play('Ok', 'SUCCESS;FAILURE;SUCCESS')}"
        f'<RecoveryNode name="Rec" number_of_retries="1">{_play("A", "FAILURE;SUCCESS")}{_play("R", "RUNNING")}'
        "</RecoveryNode></ReactiveSequence>"
    )
    assert run.tick() == ("RUNNING", ["Ok:SUCCESS", "A:FAILURE", "R:RUNNING"], [])
    assert run.tick() == ("FAILURE", ["Ok:FAILURE"], ["Rec", "R"])
    assert run.tick() == ("SUCCESS", ["Ok:SUCCESS", "A:SUCCESS"], [])


def test_recovery_node_is_skipped_with_its_first_child_and_fails_on_a_skipped_recovery() -> None:
    skipped = Run(f"<RecoveryNode>{_play('A', 'SUCCESS', _skipIf='true')}{_play('R', 'SUCCESS')}</RecoveryNode>")
    assert skipped.tick() == ("SKIPPED", ["A:SKIPPED"], [])
    no_recovery = Run(f"<RecoveryNode>{_play('A', 'FAILURE')}{_play('R', 'SUCCESS', _skipIf='true')}</RecoveryNode>")
    assert no_recovery.tick() == ("FAILURE", ["A:FAILURE", "R:SKIPPED"], [])


def test_recovery_node_needs_two_children() -> None:
    with pytest.raises(Exception, match="exactly 2 children"):
        Run(f"<RecoveryNode>{_play('A', 'SUCCESS')}</RecoveryNode>").tick()


# --- PipelineSequence


def test_pipeline_sequence_keeps_ticking_earlier_running_children() -> None:
    run = Run(
        f"<PipelineSequence>{_play('A', 'RUNNING;SUCCESS;RUNNING;SUCCESS')}{_play('B', 'RUNNING;RUNNING;SUCCESS')}"
        "</PipelineSequence>"
    )
    assert run.tick() == ("RUNNING", ["A:RUNNING"], [])
    assert run.tick() == ("RUNNING", ["A:SUCCESS", "B:RUNNING"], [])
    assert run.tick() == ("RUNNING", ["A:RUNNING", "B:RUNNING"], [])
    assert run.tick() == ("SUCCESS", ["A:SUCCESS", "B:SUCCESS"], [])


def test_pipeline_sequence_failure_halts_the_running_children_and_starts_over() -> None:
    run = Run(
        f"<PipelineSequence>{_play('A', 'RUNNING;SUCCESS;RUNNING')}{_play('B', 'RUNNING;FAILURE;RUNNING')}"
        "</PipelineSequence>"
    )
    assert run.tick() == ("RUNNING", ["A:RUNNING"], [])
    assert run.tick() == ("RUNNING", ["A:SUCCESS", "B:RUNNING"], [])
    assert run.tick() == ("FAILURE", ["A:RUNNING", "B:FAILURE"], ["A"])
    assert run.tick() == ("RUNNING", ["A:RUNNING"], [])  # from the first child again: B not reached


def test_pipeline_sequence_halted_starts_over_from_the_first_child() -> None:
    run = Run(
        f"<ReactiveSequence>{_play('Ok', 'SUCCESS;FAILURE;SUCCESS')}"
        f'<PipelineSequence name="Pipe">{_play("A", "SUCCESS;RUNNING")}{_play("B", "RUNNING")}</PipelineSequence>'
        "</ReactiveSequence>"
    )
    assert run.tick() == ("RUNNING", ["Ok:SUCCESS", "A:SUCCESS", "B:RUNNING"], [])
    assert run.tick() == ("FAILURE", ["Ok:FAILURE"], ["Pipe", "B"])
    assert run.tick() == ("RUNNING", ["Ok:SUCCESS", "A:RUNNING"], [])


def test_pipeline_sequence_of_skipped_children_is_skipped() -> None:
    run = Run(
        f"<PipelineSequence>{_play('A', 'SUCCESS', _skipIf='true')}{_play('B', 'SUCCESS', _skipIf='true')}"
        "</PipelineSequence>"
    )
    assert run.tick() == ("SKIPPED", ["A:SKIPPED", "B:SKIPPED"], [])
    some = Run(f"<PipelineSequence>{_play('A', 'SUCCESS', _skipIf='true')}{_play('B', 'SUCCESS')}</PipelineSequence>")
    assert some.tick() == ("SUCCESS", ["A:SKIPPED", "B:SUCCESS"], [])


# --- RateController


def test_rate_controller_ticks_its_child_at_most_hz_times_per_second_of_tree_time() -> None:
    run = Run(
        '<PipelineSequence><RateController hz="1.0">'
        f"{_play('Plan', 'SUCCESS;RUNNING;SUCCESS')}</RateController>{_play('Follow', 'RUNNING')}"
        "</PipelineSequence>"
    )
    assert run.tick(0.0) == ("RUNNING", ["Plan:SUCCESS", "Follow:RUNNING"], [])
    assert run.tick(0.5) == ("RUNNING", ["Follow:RUNNING"], [])
    assert run.tick(0.999) == ("RUNNING", ["Follow:RUNNING"], [])
    assert run.tick(1.0) == ("RUNNING", ["Plan:RUNNING", "Follow:RUNNING"], [])
    assert run.tick(1.2) == ("RUNNING", ["Plan:SUCCESS", "Follow:RUNNING"], [])  # ticked while RUNNING
    assert run.tick(2.1) == ("RUNNING", ["Follow:RUNNING"], [])  # the period counts from that success
    assert run.tick(2.2) == ("RUNNING", ["Plan:SUCCESS", "Follow:RUNNING"], [])


def test_rate_controller_default_is_10_hz_and_restarts_after_a_reset() -> None:
    run = Run(
        f"<PipelineSequence><RateController>{_play('Plan', 'SUCCESS')}</RateController>"
        f"{_play('Follow', 'RUNNING;RUNNING;RUNNING;SUCCESS;RUNNING')}</PipelineSequence>"
    )
    assert run.tick(0.0) == ("RUNNING", ["Plan:SUCCESS", "Follow:RUNNING"], [])
    assert run.tick(0.05) == ("RUNNING", ["Follow:RUNNING"], [])
    assert run.tick(0.1) == ("RUNNING", ["Plan:SUCCESS", "Follow:RUNNING"], [])
    assert run.tick(0.15) == ("SUCCESS", ["Follow:SUCCESS"], ["RateController"])  # waiting: RUNNING, halted
    assert run.tick(0.16) == ("RUNNING", ["Plan:SUCCESS", "Follow:RUNNING"], [])  # a new activation: at once


def test_rate_controller_passes_on_its_childs_failure() -> None:
    run = Run(f'<RateController hz="2">{_play("Plan", "FAILURE")}</RateController>')
    assert run.tick(0.0) == ("FAILURE", ["Plan:FAILURE"], [])


def test_rate_controller_refuses_a_rate_that_is_not_positive() -> None:
    run = Run(f'<RateController hz="0">{_play("Plan", "SUCCESS")}</RateController>')
    with pytest.raises(NodeError, match="hz must be a positive rate"):
        run.tick()


# --- RoundRobin


def test_round_robin_takes_the_next_child_at_each_activation() -> None:
    run = Run(f"<RoundRobin>{_play('A', 'SUCCESS')}{_play('B', 'SUCCESS')}{_play('C', 'FAILURE')}</RoundRobin>")
    assert run.tick() == ("SUCCESS", ["A:SUCCESS"], [])
    assert run.tick() == ("SUCCESS", ["B:SUCCESS"], [])
    assert run.tick() == ("SUCCESS", ["C:FAILURE", "A:SUCCESS"], [])  # a failure tries the next one at once
    assert run.tick() == ("SUCCESS", ["B:SUCCESS"], [])


def test_round_robin_resumes_a_running_child() -> None:
    run = Run(f"<RoundRobin>{_play('A', 'RUNNING;SUCCESS')}{_play('B', 'SUCCESS')}</RoundRobin>")
    assert run.tick() == ("RUNNING", ["A:RUNNING"], [])
    assert run.tick() == ("SUCCESS", ["A:SUCCESS"], [])
    assert run.tick() == ("SUCCESS", ["B:SUCCESS"], [])


def test_round_robin_fails_when_every_child_failed_and_starts_again_at_the_first() -> None:
    run = Run(
        f"<RoundRobin>{_play('A', 'SUCCESS;FAILURE;SUCCESS')}{_play('B', 'FAILURE')}"
        f"{_play('C', 'FAILURE;FAILURE;SUCCESS')}</RoundRobin>"
    )
    assert run.tick() == ("SUCCESS", ["A:SUCCESS"], [])
    assert run.tick() == ("FAILURE", ["B:FAILURE", "C:FAILURE", "A:FAILURE"], [])
    assert run.tick() == ("SUCCESS", ["A:SUCCESS"], [])


def test_round_robin_failures_count_across_ticks() -> None:
    run = Run(f"<RoundRobin>{_play('A', 'FAILURE')}{_play('B', 'RUNNING;FAILURE')}</RoundRobin>")
    assert run.tick() == ("RUNNING", ["A:FAILURE", "B:RUNNING"], [])
    assert run.tick() == ("FAILURE", ["B:FAILURE"], [])


def test_round_robin_halted_starts_again_at_the_first_child() -> None:
    run = Run(
        f"<ReactiveSequence>{_play('Ok', 'SUCCESS;SUCCESS;SUCCESS;FAILURE;SUCCESS')}"
        f'<RoundRobin name="RR">{_play("A", "SUCCESS")}{_play("B", "RUNNING")}</RoundRobin></ReactiveSequence>'
    )
    assert run.tick() == ("SUCCESS", ["Ok:SUCCESS", "A:SUCCESS"], [])
    assert run.tick() == ("RUNNING", ["Ok:SUCCESS", "B:RUNNING"], [])
    assert run.tick() == ("RUNNING", ["Ok:SUCCESS", "B:RUNNING"], [])
    assert run.tick() == ("FAILURE", ["Ok:FAILURE"], ["RR", "B"])
    assert run.tick() == ("SUCCESS", ["Ok:SUCCESS", "A:SUCCESS"], [])


def test_round_robin_of_skipped_children_is_skipped() -> None:
    run = Run(
        f"<RoundRobin>{_play('A', 'SUCCESS', _skipIf='true')}{_play('B', 'SUCCESS', _skipIf='true')}</RoundRobin>"
    )
    assert run.tick() == ("SKIPPED", ["A:SKIPPED", "B:SKIPPED"], [])
    some = Run(f"<RoundRobin>{_play('A', 'SUCCESS', _skipIf='true')}{_play('B', 'FAILURE')}</RoundRobin>")
    assert some.tick() == ("FAILURE", ["A:SKIPPED", "B:FAILURE"], [])


# --- GoalUpdated


def test_goal_updated_is_success_once_per_change_of_the_goal() -> None:
    """Under a WhileDoElse, which ticks its condition on every tick without resetting it in between."""
    goal = {"header": {"frame_id": "map"}, "pose": {"position": {"x": 2.0, "y": 1.0}}}
    run = Run(
        f"<WhileDoElse><GoalUpdated/>{_play('Replan', 'RUNNING')}{_play('Recover', 'RUNNING')}</WhileDoElse>",
        blackboard={"goal": goal},
    )
    assert run.tick() == ("RUNNING", ["GoalUpdated:FAILURE", "Recover:RUNNING"], [])
    assert run.tick() == ("RUNNING", ["GoalUpdated:FAILURE", "Recover:RUNNING"], [])
    goal["pose"]["position"]["x"] = 3.0  # changed in place: still a change
    assert run.tick() == ("RUNNING", ["GoalUpdated:SUCCESS", "Replan:RUNNING"], ["Recover"])
    assert run.tick() == ("RUNNING", ["GoalUpdated:FAILURE", "Recover:RUNNING"], ["Replan"])  # remembered
    run.tree.blackboard.set("goals", [goal])  # goals appearing is a change too
    assert run.tick() == ("RUNNING", ["GoalUpdated:SUCCESS", "Replan:RUNNING"], ["Recover"])


def test_goal_updated_under_a_reactive_fallback_is_reset_whenever_its_sibling_runs() -> None:
    """BT.CPP 4's ReactiveFallback resets every other child when one is RUNNING: a reset GoalUpdated
    remembers the goal and fails, so it sees no change (Nav2 Jazzy's trees behave the same)."""
    goal = {"pose": {"position": {"x": 2.0}}}
    run = Run(
        f"<ReactiveFallback><GoalUpdated/>{_play('Recover', 'RUNNING')}</ReactiveFallback>",
        blackboard={"goal": goal},
    )
    assert run.tick() == ("RUNNING", ["GoalUpdated:FAILURE", "Recover:RUNNING"], [])
    goal["pose"]["position"]["x"] = 3.0
    assert run.tick() == ("RUNNING", ["GoalUpdated:FAILURE", "Recover:RUNNING"], [])


def test_goal_updated_reads_remapped_ports_and_compares_messages_field_by_field() -> None:
    @dataclasses.dataclass
    class Pose:  # stands for a rosbags message: a dataclass, numpy arrays inside
        frame_id: str
        covariance: Any

    run = Run(
        f'<WhileDoElse><GoalUpdated goal="{{target}}"/>{_play("Replan", "RUNNING")}{_play("Recover", "RUNNING")}'
        "</WhileDoElse>",
        blackboard={"target": Pose("map", np.zeros(3)), "goal": "ignored"},
    )
    assert run.tick()[0] == "RUNNING"
    run.tree.blackboard.set("target", Pose("map", np.zeros(3)))  # equal, another object
    assert run.tick() == ("RUNNING", ["GoalUpdated:FAILURE", "Recover:RUNNING"], [])
    run.tree.blackboard.set("goal", "not read: the port is remapped")
    assert run.tick() == ("RUNNING", ["GoalUpdated:FAILURE", "Recover:RUNNING"], [])
    run.tree.blackboard.set("target", Pose("map", np.array([0.0, 0.0, 1.0])))
    assert run.tick() == ("RUNNING", ["GoalUpdated:SUCCESS", "Replan:RUNNING"], ["Recover"])


# --- the package from the command line, with dry-run scripted leaves

NAV2_SHAPED = """<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <RecoveryNode number_of_retries="6" name="NavigateRecovery">
      <PipelineSequence name="NavigateWithReplanning">
        <RateController hz="1.0">
          <RecoveryNode number_of_retries="1" name="ComputePathToPose">
            <ComputePathToPose name="Plan"/>
            <ClearEntireCostmap name="ClearGlobalCostmap-Context"/>
          </RecoveryNode>
        </RateController>
        <RecoveryNode number_of_retries="1" name="FollowPath">
          <FollowPath name="Follow"/>
          <ClearEntireCostmap name="ClearLocalCostmap-Context"/>
        </RecoveryNode>
      </PipelineSequence>
      <ReactiveFallback name="RecoveryFallback">
        <GoalUpdated/>
        <RoundRobin name="RecoveryActions">
          <Sequence name="ClearingActions">
            <ClearEntireCostmap name="ClearLocalCostmap-Subtree"/>
            <ClearEntireCostmap name="ClearGlobalCostmap-Subtree"/>
          </Sequence>
          <Spin/>
          <Wait/>
          <BackUp/>
        </RoundRobin>
      </ReactiveFallback>
    </RecoveryNode>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="ComputePathToPose"/><Action ID="FollowPath"/><Action ID="ClearEntireCostmap"/>
    <Action ID="Spin"/><Action ID="Wait"/><Action ID="BackUp"/>
  </TreeNodesModel>
</root>
"""

SCRIPT = """tick_mode: once
leaves:
  Plan: [FAILURE, FAILURE, FAILURE, FAILURE, RUNNING, SUCCESS]
  ClearEntireCostmap: [SUCCESS]
  Spin: [RUNNING, SUCCESS]
  Follow: [RUNNING, RUNNING, SUCCESS]
"""


def test_a_nav2_shaped_tree_runs_its_recovery_branch_under_dry_run(tmp_path: Path) -> None:
    """Planning fails four times: the context recovery, then the RoundRobin's clearing, then its Spin."""
    tree, script, trace = tmp_path / "nav2.xml", tmp_path / "nav2.script.yaml", tmp_path / "trace.jsonl"
    tree.write_text(NAV2_SHAPED)
    script.write_text(SCRIPT)
    command = [sys.executable, "-m", "costbt_dsl", "run", str(tree), "--nodes", str(NODES)]
    command += ["--script", str(script), "--trace", str(trace), "--until-done"]
    done = subprocess.run(command, capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 0, done.stdout + done.stderr
    events = [json.loads(line) for line in trace.read_text().splitlines()]
    leaves = [f"{e['node']}:{e['status']}" for e in events if e["event"] == "leaf"]
    assert leaves == [
        "Plan:FAILURE",
        "ClearGlobalCostmap-Context:SUCCESS",
        "Plan:FAILURE",
        "GoalUpdated:FAILURE",
        "ClearLocalCostmap-Subtree:SUCCESS",
        "ClearGlobalCostmap-Subtree:SUCCESS",
        "Plan:FAILURE",
        "ClearGlobalCostmap-Context:SUCCESS",
        "Plan:FAILURE",
        "GoalUpdated:FAILURE",
        "Spin:RUNNING",
        "GoalUpdated:FAILURE",
        "Spin:SUCCESS",
        "Plan:RUNNING",
        "Plan:SUCCESS",
        "Follow:RUNNING",
        "Follow:RUNNING",
        "Follow:SUCCESS",
    ]
    assert events[-1] == {"event": "end", "ticks": events[-1]["ticks"], "status": "SUCCESS"}
