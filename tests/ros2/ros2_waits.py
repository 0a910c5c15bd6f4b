"""What the ros2 tests share for waiting on loopback DDS: one upper bound, and a poll until a condition holds."""

from __future__ import annotations

import threading
from collections.abc import Callable

from costbt_backends.ros2.node import Ros2Node

#: Seconds: a generous upper bound for loopback discovery, delivery and round trips; never asserted as a timing.
WAIT = 5.0
#: The ``make_node`` fixture's type (tests/ros2/conftest.py).
MakeNode = Callable[..., Ros2Node]


def wait_until(predicate: Callable[[], object], timeout: float = WAIT, step: float = 0.005) -> bool:
    """Poll ``predicate`` every ``step`` seconds until it holds or ``timeout`` has passed; its truth then."""
    pause = threading.Event()
    for _ in range(int(timeout / step)):
        if predicate():
            return True
        pause.wait(step)
    return bool(predicate())
