"""A cost term whose world input is missing is never a silent zero (issue 13, item 10).

Over ros2 the robot's pose may come late (the robot comes up after the backend's wait for the
server): the first tick waits for ``robot_position`` (up to ``input_timeout``) and then plans with
the real distances; a pose that never comes fails the tick with an error naming the entry. The
rule is the cost model's, so the dry-run backend gets the same error, not a plan made on R = 0.
"""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

import pytest
from ros2_waits import WAIT, MakeNode

from costbt_backends.dryrun import DryRunBackend
from costbt_backends.ros2 import Ros2Backend
from costbt_backends.ros2 import qos as ros_qos
from costbt_backends.ros2.action_server import ActionServer, ServerGoalHandle
from costbt_backends.ros2.interfaces import RosTypes
from costbt_backends.ros2.world import ROBOT_POSE
from costbt_dsl.backend import RunRequest, backend_factory
from costbt_dsl.cost import CostEvaluator, select
from costbt_dsl.cost.world import CostInputError
from costbt_dsl.loader import load
from costbt_dsl.runtime.blackboard import Blackboard
from costbt_dsl.runtime.runner import RunObserver, RunOptions
from costbt_dsl.runtime.status import SUCCESS

#: Two tasks; the robot stands at ``near``: R orders near before far, a tie-break far before near.
TREE = """<root BTCPP_format="4" main_tree_to_execute="Two" xmlns:costbt="https://costbt.dev/xml/1">
  <BehaviorTree ID="Two">
    <SequenceCosts name="tasks" tasks="far;near">
      <PickAndPlace task="far"/>
      <PickAndPlace task="near"/>
    </SequenceCosts>
  </BehaviorTree>
  <costbt:Tasks>
    <costbt:Task id="far" position="5;0;0" weight="1" duration="1"/>
    <costbt:Task id="near" position="1;0;0" weight="1" duration="1"/>
  </costbt:Tasks>
  <costbt:CostModel terms="R"/>
</root>
"""
REPO = Path(__file__).resolve().parents[2]


class Plans(RunObserver):
    """Records the plans and the run's error events."""

    def __init__(self) -> None:
        self.plans: list[list[str]] = []

    def on_event(self, event: str, **fields: object) -> None:
        if event == "plan":
            self.plans.append(list(fields["order"]))  # type: ignore[call-overload]


def _loaded(tmp_path: Path) -> Any:
    path = tmp_path / "two.xml"
    path.write_text(TREE)
    loaded = load(str(path), known_leaves=Ros2Backend().leaf_names(RunRequest(RunOptions())))
    assert loaded.ok, loaded.diagnostics
    return loaded


def _server(make_node: MakeNode, types: RosTypes) -> ActionServer:
    def execute(handle: ServerGoalHandle) -> None:
        handle.succeed(types.message(types.execute_task.result, success=True, message="placed"))

    return ActionServer(make_node("robot"), "/costbt/execute_task", types.execute_task, execute)


def _request(**extra: object) -> RunRequest:
    quick = {"discovery_grace": 0.05, "world_timeout": 0.05}  # the backend's own waits end before the pose comes
    return RunRequest(RunOptions(ticks=int(WAIT / 0.005), until_done=True, period=0.005), extra={**quick, **extra})


def test_the_first_tick_waits_for_a_late_robot_pose(tmp_path: Path, make_node: MakeNode, types: RosTypes) -> None:
    _server(make_node, types)
    pose = make_node("late_pose").publisher(ROBOT_POSE, "geometry_msgs/msg/PoseStamped", ros_qos.SENSOR_DATA)
    message = types.message(
        "geometry_msgs/msg/PoseStamped",
        header=types.message(
            "std_msgs/msg/Header", stamp=types.message("builtin_interfaces/msg/Time", sec=0, nanosec=0), frame_id="c"
        ),
        pose=types.message(
            "geometry_msgs/msg/Pose",
            position=types.message("geometry_msgs/msg/Point", x=1.0, y=0.0, z=0.0),
            orientation=types.message("geometry_msgs/msg/Quaternion", x=0.0, y=0.0, z=0.0, w=1.0),
        ),
    )
    started = threading.Event()
    stop = threading.Event()

    class Late(Plans):
        def on_tick(self, tick: int, time: float) -> None:
            started.set()

    def publish_late() -> None:  # the robot comes up only after the first tick has begun
        started.wait(WAIT)
        while not stop.wait(0.01):
            pose.publish(message)

    thread = threading.Thread(target=publish_late, daemon=True)
    thread.start()
    observer = Late()
    try:
        outcome = Ros2Backend().run(_loaded(tmp_path), _request(input_timeout=WAIT), observer)
    finally:
        stop.set()
        thread.join(WAIT)
    assert outcome.error is None and outcome.status == SUCCESS
    assert observer.plans[0] == ["near", "far"]  # R from the real pose, not the tie-break of R = 0


def test_a_robot_pose_that_never_comes_fails_the_tick_naming_it(
    tmp_path: Path, make_node: MakeNode, types: RosTypes
) -> None:
    _server(make_node, types)
    observer = Plans()
    outcome = Ros2Backend().run(_loaded(tmp_path), _request(input_timeout=0.2), observer)
    assert outcome.error is not None and outcome.ticks == 1
    message = outcome.error.message
    assert "SequenceCosts 'tasks'" in message and "'robot_position'" in message and "term R (rho = 1)" in message
    assert observer.plans == []


def test_the_dry_run_gets_the_same_error_not_a_tie_break(tmp_path: Path) -> None:
    path = tmp_path / "two.xml"
    path.write_text(TREE.replace("PickAndPlace", "Work"))
    script = tmp_path / "two.script.yaml"
    script.write_text("leaves:\n  Work: [SUCCESS]\n")
    backend = DryRunBackend()
    request = RunRequest(RunOptions(ticks=3), script=str(script))
    loaded = backend_factory(backend).load(str(path), known_leaves=backend.leaf_names(request))
    assert loaded.ok, loaded.diagnostics
    outcome = backend.run(loaded, request)
    assert outcome.error is not None and "'robot_position'" in outcome.error.message


def test_select_raises_for_incomplete_costs(tmp_path: Path) -> None:
    path = tmp_path / "two.xml"
    path.write_text(TREE)
    doc = _loaded(tmp_path).document
    evaluator = CostEvaluator.from_document(doc)
    bb = Blackboard()
    result = evaluator.evaluate(bb)
    assert result.unavailable == ("robot_position",) and evaluator.missing_inputs(bb) == ("robot_position",)
    with pytest.raises(CostInputError, match="robot_position"):
        select(result, ["far", "near"])
    bb.set("robot_position", [1.0, 0.0, 0.0])
    assert evaluator.missing_inputs(bb) == ()
    assert select(evaluator.evaluate(bb), ["far", "near"]) == "near"
    bb.set("cost_weights_unused", 0)
    bb.set("tasks_done", ["far", "near"])
    bb.set("robot_position", None)
    assert evaluator.missing_inputs(bb) == ()  # nothing left to order: nothing needed
