"""World state from the human and robot topics; bad samples and foreign types are warnings, never crashes."""

from __future__ import annotations

import struct
import threading
from typing import Any

from ros2_waits import WAIT, MakeNode, wait_until

from costbt_backends.ros2 import qos as ros_qos
from costbt_backends.ros2.interfaces import RosTypes
from costbt_backends.ros2.node import Publisher
from costbt_backends.ros2.world import (
    HUMAN_INTENTION,
    HUMAN_POSE,
    HUMAN_PRESENT,
    ROBOT_POSE,
    Intention,
    WorldState,
)


def _matched(pub: Publisher) -> None:
    assert wait_until(lambda: pub.matched() > 0)


def _pose(types: RosTypes, x: float, y: float, z: float) -> Any:
    return types.message(
        "geometry_msgs/msg/PoseStamped",
        header=types.message(
            "std_msgs/msg/Header", stamp=types.message("builtin_interfaces/msg/Time", sec=0, nanosec=0), frame_id="cell"
        ),
        pose=types.message(
            "geometry_msgs/msg/Pose",
            position=types.message("geometry_msgs/msg/Point", x=x, y=y, z=z),
            orientation=types.message("geometry_msgs/msg/Quaternion", x=0.0, y=0.0, z=0.0, w=1.0),
        ),
    )


def _intention(types: RosTypes, task: str, code: int, worker: str = "human") -> Any:
    stamp = types.message("builtin_interfaces/msg/Time", sec=1, nanosec=0)
    return types.message(
        "costbt_interfaces/msg/HumanIntention", stamp=stamp, worker_id=worker, task_id=task, intention=code
    )


def test_world_follows_the_topics(make_node: MakeNode, types: RosTypes) -> None:
    world = WorldState(make_node("tree"), tasks={"gear1", "rotor"})
    cell = make_node("cell")
    present = cell.publisher(HUMAN_PRESENT, "std_msgs/msg/Bool", ros_qos.SENSOR_DATA)
    human = cell.publisher(HUMAN_POSE, "geometry_msgs/msg/PoseStamped", ros_qos.SENSOR_DATA)
    robot = cell.publisher(ROBOT_POSE, "geometry_msgs/msg/PoseStamped", ros_qos.SENSOR_DATA)
    intention = cell.publisher(HUMAN_INTENTION, "costbt_interfaces/msg/HumanIntention", ros_qos.DEFAULT)
    for pub in (present, human, robot, intention):
        _matched(pub)
    present.publish(types.message("std_msgs/msg/Bool", data=True))
    human.publish(_pose(types, 1.0, 2.0, 0.0))
    robot.publish(_pose(types, 0.5, 0.0, 0.0))
    intention.publish(_intention(types, "gear1", Intention.CLAIM))
    intention.publish(_intention(types, "rotor", Intention.CLAIM))
    intention.publish(_intention(types, "rotor", Intention.DONE))
    expected = {"human_present": True, "human_position": (1.0, 2.0, 0.0), "robot_position": (0.5, 0.0, 0.0)}
    assert wait_until(lambda: world.snapshot().tasks_done == ("rotor",))
    snap = world.snapshot()
    assert {k: getattr(snap, k) for k in expected} == expected
    assert snap.task_claims == {"gear1": "human"}
    intention.publish(_intention(types, "gear1", Intention.RELEASE, worker="someone_else"))  # not theirs: kept
    intention.publish(_intention(types, "gear1", Intention.RELEASE))
    assert wait_until(lambda: world.snapshot().task_claims == {})


def test_a_reliable_presence_publisher_matches_the_best_effort_reader(make_node: MakeNode, types: RosTypes) -> None:
    world = WorldState(make_node("tree"))
    present = make_node("cell").publisher(HUMAN_PRESENT, "std_msgs/msg/Bool", ros_qos.DEFAULT)
    _matched(present)
    present.publish(types.message("std_msgs/msg/Bool", data=False))
    assert wait_until(lambda: world.snapshot().human_present is False)


def test_a_best_effort_intention_publisher_is_not_matched(make_node: MakeNode, types: RosTypes) -> None:
    """Intentions are read reliably: a best-effort publisher could lose a claim, so DDS does not pair them."""
    world = WorldState(make_node("tree"))
    lossy = make_node("cell").publisher(HUMAN_INTENTION, "costbt_interfaces/msg/HumanIntention", ros_qos.SENSOR_DATA)
    sub = world.subscriptions[3]
    pause = threading.Event()
    pause.wait(0.3)
    assert lossy.matched() == 0 and sub.matched() == 0


def test_bad_samples_and_foreign_types_are_warnings(make_node: MakeNode, types: RosTypes) -> None:
    warnings: list[str] = []
    world = WorldState(make_node("tree", warn=warnings.append), tasks={"gear1"})
    cell = make_node("cell")
    intention = cell.publisher(HUMAN_INTENTION, "costbt_interfaces/msg/HumanIntention", ros_qos.DEFAULT)
    foreign = cell.publisher(HUMAN_PRESENT, "std_msgs/msg/String", ros_qos.SENSOR_DATA)
    _matched(intention)
    stamp = struct.pack("<iI", 1, 0)
    not_utf8 = struct.pack("<I", 3) + b"\xff\xfe\x00"
    intention.publish_raw(b"\x00\x01\x00\x00" + stamp + not_utf8 + b"\x00" + struct.pack("<I", 1) + b"\x00\x01")
    intention.publish(_intention(types, "gearX", Intention.CLAIM))
    intention.publish(_intention(types, "gear1", 9))
    intention.publish(_intention(types, "gear1", Intention.CLAIM, worker=""))
    foreign.publish(types.message("std_msgs/msg/String", data="yes"))
    intention.publish(_intention(types, "gear1", Intention.CLAIM))
    assert wait_until(lambda: world.snapshot().task_claims == {"gear1": "human"})
    assert wait_until(lambda: len(warnings) >= 5)
    dropped = [w for w in warnings if w.startswith("/costbt/human/intention: dropped a sample: ")]
    assert len(dropped) == 1 and "not a valid costbt_interfaces/msg/HumanIntention" in dropped[0]
    assert sorted(set(warnings) - set(dropped)) == [
        "/costbt/human/intention: ignored an intention about unknown task 'gearX'",
        "/costbt/human/intention: ignored an intention without a worker_id",
        "/costbt/human/intention: ignored unknown intention code 9 for 'gear1'",
        "/costbt/human/present: ignored a publisher of another type than this topic's",
    ]
    assert world.snapshot().human_present is None  # the String never reached the Bool reader


def test_wait_for_update(make_node: MakeNode, types: RosTypes) -> None:
    world = WorldState(make_node("tree"))
    before = world.version()
    assert world.wait_for_update(before, 0.05) == before
    present = make_node("cell").publisher(HUMAN_PRESENT, "std_msgs/msg/Bool", ros_qos.SENSOR_DATA)
    _matched(present)
    present.publish(types.message("std_msgs/msg/Bool", data=True))
    assert world.wait_for_update(before, WAIT) > before


def test_a_pose_out_of_range_is_dropped_with_a_warning(make_node: MakeNode, types: RosTypes) -> None:
    """A pose of 1e200 m (or NaN) reached the cost model, whose costs became NaN: now it is ignored."""
    warnings: list[str] = []
    world = WorldState(make_node("tree", warn=warnings.append))
    cell = make_node("cell")
    human = cell.publisher(HUMAN_POSE, "geometry_msgs/msg/PoseStamped", ros_qos.SENSOR_DATA)
    robot = cell.publisher(ROBOT_POSE, "geometry_msgs/msg/PoseStamped", ros_qos.SENSOR_DATA)
    for pub in (human, robot):
        _matched(pub)
    robot.publish(_pose(types, 1.0, 2.0, 0.0))
    assert wait_until(lambda: world.snapshot().robot_position == (1.0, 2.0, 0.0))
    robot.publish(_pose(types, 1.0e200, 0.0, 0.0))
    human.publish(_pose(types, 0.0, float("nan"), 0.0))
    assert wait_until(lambda: len(warnings) >= 2)
    assert sorted(warnings) == [
        "/costbt/human/pose: ignored a pose with a coordinate not finite or beyond ±1e+06 m",
        "/costbt/robot/pose: ignored a pose with a coordinate not finite or beyond ±1e+06 m",
    ]
    snap = world.snapshot()
    assert snap.robot_position == (1.0, 2.0, 0.0) and snap.human_position is None
