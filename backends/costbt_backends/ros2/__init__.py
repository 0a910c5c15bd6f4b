"""The ros2 backend: ROS 2 wire conventions over Cyclone DDS, without a ROS installation.

Modules, bottom up (see docs/ros2.md for the user's side):

- :mod:`~costbt_backends.ros2.interfaces`: the costbt_interfaces files and ROS 2's standard messages
  in one rosbags type store; the types rosidl derives from an action; DDS type names.
- :mod:`~costbt_backends.ros2.cdr`: XCDR1 payloads and rmw_cyclonedds' service request header.
- :mod:`~costbt_backends.ros2.qos`: ROS 2 QoS profiles as Cyclone QoS.
- :mod:`~costbt_backends.ros2.wire`: DDS topic types built from the ROS definitions.
- :mod:`~costbt_backends.ros2.node`: a participant with topics and services named as rmw_cyclonedds names them.
- :mod:`~costbt_backends.ros2.action_common`, :mod:`~costbt_backends.ros2.action_server`,
  :mod:`~costbt_backends.ros2.action_client`: ROS 2 actions on top.
- :mod:`~costbt_backends.ros2.goal_tracker`: one action leaf's goal as RUNNING / SUCCESS / FAILURE.
- :mod:`~costbt_backends.ros2.world`: the world state from the human and robot topics.
- :mod:`~costbt_backends.ros2.ros_nodes`: leaves for any ROS interface (``RosActionNode``,
  ``RosServiceNode``, ``RosTopicPubNode``, ``RosTopicSubNode``); :mod:`~costbt_backends.ros2.declared`
  builds them from a document's declarations; :mod:`~costbt_backends.ros2.fields` maps ports to fields.

Nothing here is imported by ``costbt_backends`` or the core at import time; cyclonedds and rosbags
come with the ``[ros2]`` extra.
"""

from typing import Any

from costbt_backends.ros2.backend import Ros2Backend

__all__ = ["GoalStatus", "Ros2Backend", "RosActionNode", "RosServiceNode", "RosTopicPubNode", "RosTopicSubNode"]

_ROS_NODES = ("RosActionNode", "RosServiceNode", "RosTopicPubNode", "RosTopicSubNode")


def __getattr__(name: str) -> Any:
    """The leaf base classes of :mod:`~costbt_backends.ros2.ros_nodes` and ``GoalStatus``, imported on first use."""
    if name in _ROS_NODES:
        from costbt_backends.ros2 import ros_nodes

        return getattr(ros_nodes, name)
    if name == "GoalStatus":  # what RosActionNode.on_result gets
        from costbt_backends.ros2.action_common import GoalStatus

        return GoalStatus
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
