"""What ROS 2 action clients and servers share: names, goal states, UUIDs and stamps.

An action ``/a`` (rcl_action) is three services and two topics under ``/a/_action/``:
``send_goal``, ``get_result``, ``cancel_goal`` (the ``action_msgs/srv/CancelGoal`` service),
``feedback`` (``<A>_FeedbackMessage``, default QoS) and ``status`` (``action_msgs/msg/GoalStatusArray``,
reliable and transient-local with depth 1, so a late joiner gets the current states).
"""

from __future__ import annotations

import time
import uuid
from dataclasses import dataclass
from enum import IntEnum
from typing import Any

import numpy as np

from costbt_backends.ros2.interfaces import RosTypes

__all__ = ["ActionNames", "GoalStatus", "new_goal_id", "stamp_now", "uuid_bytes", "uuid_message"]


class GoalStatus(IntEnum):
    """``action_msgs/msg/GoalStatus`` status codes."""

    UNKNOWN = 0
    ACCEPTED = 1
    EXECUTING = 2
    CANCELING = 3
    SUCCEEDED = 4
    CANCELED = 5
    ABORTED = 6

    @property
    def terminal(self) -> bool:
        """Whether the goal has ended (succeeded, canceled or aborted)."""
        return self in (GoalStatus.SUCCEEDED, GoalStatus.CANCELED, GoalStatus.ABORTED)


#: CancelGoal response codes (``action_msgs/srv/CancelGoal``).
CANCEL_ERROR_NONE = 0
CANCEL_ERROR_REJECTED = 1
CANCEL_ERROR_UNKNOWN_GOAL_ID = 2
CANCEL_ERROR_GOAL_TERMINATED = 3


@dataclass(frozen=True)
class ActionNames:
    """The ROS service and topic names of action ``name`` (absolute, e.g. ``/costbt/execute_task``)."""

    name: str

    @property
    def send_goal(self) -> str:
        """The send_goal service."""
        return f"{self.name}/_action/send_goal"

    @property
    def get_result(self) -> str:
        """The get_result service."""
        return f"{self.name}/_action/get_result"

    @property
    def cancel_goal(self) -> str:
        """The cancel_goal service."""
        return f"{self.name}/_action/cancel_goal"

    @property
    def feedback(self) -> str:
        """The feedback topic."""
        return f"{self.name}/_action/feedback"

    @property
    def status(self) -> str:
        """The status topic."""
        return f"{self.name}/_action/status"


def new_goal_id() -> bytes:
    """A fresh random goal id (UUID version 4, 16 bytes), as rclpy and rclcpp make them."""
    return uuid.uuid4().bytes


def uuid_message(types: RosTypes, goal_id: bytes) -> Any:
    """A ``unique_identifier_msgs/msg/UUID`` holding ``goal_id``."""
    return types.message("unique_identifier_msgs/msg/UUID", uuid=np.frombuffer(goal_id, dtype=np.uint8).copy())


def uuid_bytes(message: Any) -> bytes:
    """The 16 bytes of a ``unique_identifier_msgs/msg/UUID``."""
    return bytes(np.asarray(message.uuid, dtype=np.uint8).tobytes())


def stamp_now(types: RosTypes) -> Any:
    """``builtin_interfaces/msg/Time`` of the wall clock (ROS stamps are wall time)."""
    now = time.time_ns()
    return types.message("builtin_interfaces/msg/Time", sec=now // 1_000_000_000, nanosec=now % 1_000_000_000)


def stamp_ns(stamp: Any) -> int:
    """A ``builtin_interfaces/msg/Time`` in nanoseconds."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)
