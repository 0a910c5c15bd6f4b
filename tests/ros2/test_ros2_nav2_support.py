"""What the Nav2 example's tests share: the example's paths, its interface types, and fake_nav2.py as a subprocess.

The subprocess inherits the test's environment, so it joins the test's loopback domain (the
``domain`` fixture sets ``ROS_DOMAIN_ID`` and ``CYCLONEDDS_URI``). This module holds no tests.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from ros2_waits import WAIT, wait_until

from costbt_backends.ros2.interfaces import RosTypes, load_types

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "examples" / "nav2"
FAKE_NAV2 = EXAMPLE / "fake_nav2.py"
NAV2_INTERFACES = EXAMPLE / "interfaces"
COSTBT_INTERFACES = REPO / "backends" / "costbt_interfaces"


def nav2_types() -> RosTypes:
    """costbt_interfaces and the example's nav2_msgs, with ROS 2 Humble's messages."""
    return load_types(COSTBT_INTERFACES, paths=[NAV2_INTERFACES])


class FakeNav2Process:
    """``fake_nav2.py`` running: its stdout lines as they come (``<t> <server> <event> …``)."""

    def __init__(self, *args: str) -> None:
        """Start it with ``args`` and wait (boundedly) for its ``ready`` line.

        Raises:
            AssertionError: it did not say ``ready`` (its stderr is in the message).
        """
        self.proc = subprocess.Popen(
            [sys.executable, str(FAKE_NAV2), *args],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=dict(os.environ),
        )
        self._lines: list[str] = []
        self._lock = threading.Lock()
        self._ready = threading.Event()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        if not self._ready.wait(3 * WAIT):
            self.proc.kill()
            _out, err = self.proc.communicate(timeout=WAIT)
            raise AssertionError(f"fake_nav2.py did not get ready: {err}")

    def _read(self) -> None:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            text = line.rstrip("\n")
            if text == "ready":
                self._ready.set()
                continue
            with self._lock:
                self._lines.append(text)

    def lines(self) -> list[str]:
        """The log lines so far (without the start-up lines)."""
        with self._lock:
            return [line for line in self._lines if not line.startswith("fake Nav2 on domain")]

    def events(self) -> list[tuple[str, str]]:
        """``(server, event)`` of each log line so far, in order."""
        return [(parts[1], parts[2]) for parts in (line.split() for line in self.lines()) if len(parts) >= 3]

    def wait_for(self, server: str, event: str, count: int = 1) -> bool:
        """Wait (boundedly) until ``server`` has logged ``event`` ``count`` times."""
        return wait_until(lambda: self.events().count((server, event)) >= count, timeout=3 * WAIT)

    def stop(self) -> tuple[int, str]:
        """SIGTERM, then its exit code and stderr."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        try:
            _out, err = self.proc.communicate(timeout=3 * WAIT)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            _out, err = self.proc.communicate(timeout=WAIT)
        self._reader.join(WAIT)
        return self.proc.returncode, err


@contextmanager
def fake_nav2(*args: str) -> Iterator[FakeNav2Process]:
    """fake_nav2.py with ``args`` for the ``with`` block; it must exit with 0 on SIGTERM afterwards."""
    process = FakeNav2Process(*args)
    try:
        yield process
    finally:
        code, err = process.stop()
    assert code == 0, err
