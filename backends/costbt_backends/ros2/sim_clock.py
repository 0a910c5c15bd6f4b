"""The tree's clock on ROS simulation time (``use_sim_time``): it follows ``/clock``.

With ``-p use_sim_time:=true`` a ROS node's time is the latest ``rosgraph_msgs/msg/Clock`` on
``/clock`` (a simulator or ``ros2 bag play --clock`` publishes it; read best effort, keep last 1, as
rclcpp's time source reads it, which matches reliable publishers too). :class:`SimClock` is costbt's
clock protocol (:class:`~costbt_dsl.runtime.clock.Clock`) on that time:

- :meth:`SimClock.now` is the simulation time elapsed since the clock's zero: the first ``/clock``
  message, moved to the latest one by :meth:`SimClock.zero` when the tree is built (the tree's
  time starts at 0 as on every backend; :attr:`SimClock.epoch` is the zero's absolute time), so
  traces, ``Timeout``/``Delay``/``Sleep`` timers and the tick period are in simulation seconds;
- :meth:`SimClock.wait_until` blocks until simulation time reaches a point: ticks are paced on sim
  time (a simulation running at 10x ticks 10x faster than wall time, a paused one does not tick);
- :meth:`SimClock.wait_started` waits (boundedly) for the first message.

Time never goes back: a ``/clock`` message older than the latest (a bag looping, a simulator reset)
is ignored with one warning.
"""

from __future__ import annotations

import threading
from typing import TYPE_CHECKING, Any

from costbt_backends.ros2 import qos as ros_qos
from costbt_dsl.runtime.clock import Clock

if TYPE_CHECKING:
    from costbt_backends.ros2.node import Ros2Node, Subscription

__all__ = ["CLOCK_QOS", "CLOCK_TOPIC", "CLOCK_TYPE", "SimClock"]

#: The topic and type ROS publishes simulation time on.
CLOCK_TOPIC = "/clock"
CLOCK_TYPE = "rosgraph_msgs/msg/Clock"
#: rclcpp's ClockQoS: best effort, keep last 1.
CLOCK_QOS = ros_qos.Profile(depth=1, reliability=ros_qos.Reliability.BEST_EFFORT)
#: Longest single wait on the condition, so a signal is handled promptly on the waiting thread.
_SLICE = 0.05


class SimClock(Clock):
    """Simulation time from ``/clock`` on ``node`` (the module docstring).

    Args:
        node: the node to subscribe on (the topic name is resolved by it, so ``-r /clock:=…`` works).
        topic: the clock topic.
    """

    def __init__(self, node: Ros2Node, topic: str = CLOCK_TOPIC) -> None:
        """Subscribe to the clock topic (time stands at 0 until its first message)."""
        super().__init__()
        self._changed = threading.Condition()
        self._latest_ns: int | None = None
        self._epoch_ns: int | None = None
        self._warned = False
        self._warn = node.warn
        self.subscription: Subscription = node.subscription(topic, CLOCK_TYPE, self._on_clock, CLOCK_QOS)
        self.topic = self.subscription.name

    @property
    def started(self) -> bool:
        """Whether a ``/clock`` message has arrived."""
        with self._changed:
            return self._latest_ns is not None

    @property
    def epoch(self) -> float | None:
        """The absolute simulation time (s) of the first message: tree time 0; None before it."""
        with self._changed:
            return None if self._epoch_ns is None else self._epoch_ns / 1e9

    def _on_clock(self, message: Any) -> None:
        stamp = message.clock
        t = int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)
        with self._changed:
            if self._latest_ns is not None and t < self._latest_ns:
                if not self._warned:
                    self._warned = True
                    self._warn(
                        f"{self.topic}: ignored time going back ({t / 1e9:.9f} s after {self._latest_ns / 1e9:.9f} s)"
                    )
                return
            if self._epoch_ns is None:
                self._epoch_ns = t
            self._latest_ns = t
            self._changed.notify_all()

    def zero(self) -> None:
        """Make the latest simulation time the clock's zero (nothing pending may be on its timers)."""
        with self._changed:
            self._epoch_ns = self._latest_ns

    def now(self) -> float:
        """Simulation seconds since the first ``/clock`` message (0 before it), on a 1 ns grid."""
        with self._changed:
            if self._latest_ns is None or self._epoch_ns is None:
                return 0.0
            return (self._latest_ns - self._epoch_ns) / 1e9

    def wait_started(self, timeout: float) -> bool:
        """Wait up to ``timeout`` wall seconds for the first message; whether it came."""
        return self._wait(lambda: self._latest_ns is not None, timeout)

    def wait_until(self, t: float, stop: threading.Event | None = None) -> bool:
        """Block until :meth:`now` reaches ``t`` (sim seconds) or ``stop`` is set; whether ``t`` was reached."""
        target = round(t * 1e9)

        def reached() -> bool:
            return (
                self._latest_ns is not None
                and self._epoch_ns is not None
                and self._latest_ns - self._epoch_ns >= target
            )

        while True:
            if self._wait(reached, _SLICE):
                return True
            if stop is not None and stop.is_set():
                return False

    def _wait(self, predicate: Any, timeout: float) -> bool:
        """Wait (in slices, so signals are seen) up to ``timeout`` s for ``predicate`` under the lock."""
        import time

        end = time.monotonic() + timeout
        with self._changed:
            while not predicate():
                left = end - time.monotonic()
                if left <= 0:
                    return False
                self._changed.wait(min(left, _SLICE))
            return True
