"""A publisher and a subscriber of one ROS topic over plain DDS (``rt/<name>``, the peer's own struct)."""

from __future__ import annotations

import threading
from typing import Any

from cyclonedds.qos import Qos

from .dds import DEFAULT, WAIT, Peer, topic, wait_for


class Publisher:
    """Writes samples of ``data_type`` on ROS topic ``name``."""

    def __init__(self, peer: Peer, name: str, data_type: type, profile: Qos = DEFAULT) -> None:
        """Create the writer."""
        self.name = name
        self._writer = peer.writer(topic(name), data_type, profile)

    def publish(self, sample: Any) -> None:
        """Write ``sample``."""
        self._writer.write(sample)

    def matched(self) -> int:
        """How many readers are matched now."""
        return len(self._writer.get_matched_subscriptions())

    def wait_for_reader(self, timeout: float = WAIT) -> bool:
        """Whether a reader matched within ``timeout`` seconds."""
        return wait_for(self.matched, timeout)


class Subscriber:
    """Reads samples of ``data_type`` from ROS topic ``name`` into :attr:`received`."""

    def __init__(self, peer: Peer, name: str, data_type: type, profile: Qos = DEFAULT) -> None:
        """Create the reader."""
        self.name = name
        self.data_type = data_type
        self.received: list[Any] = []
        self._cond = threading.Condition()
        self._reader = peer.reader(topic(name), data_type, profile, self._on_data)

    def _on_data(self, reader: Any) -> None:
        for sample in reader.take(N=64):
            if isinstance(sample, self.data_type):
                with self._cond:
                    self.received.append(sample)
                    self._cond.notify_all()

    def matched(self) -> int:
        """How many writers are matched now."""
        return len(self._reader.get_matched_publications())

    def wait_for(self, count: int, timeout: float = WAIT) -> list[Any]:
        """The samples received once there are ``count`` (or ``timeout`` seconds have passed)."""
        with self._cond:
            self._cond.wait_for(lambda: len(self.received) >= count, timeout)
            return list(self.received)
