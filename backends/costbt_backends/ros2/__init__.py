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

Nothing here is imported by ``costbt_backends`` or the core at import time; cyclonedds and rosbags
come with the ``[ros2]`` extra.
"""

from costbt_backends.ros2.backend import Ros2Backend

__all__ = ["Ros2Backend"]
