"""What every peer needs: rmw_cyclonedds' names, its QoS translation, a participant, waiting on matches.

Written from rmw_cyclonedds' documented behaviour, not from costbt: topic ``/a`` is DDS topic
``rt/a``; service ``/s`` is ``rq/sRequest`` and ``rr/sReply``; an action ``/a`` has the services
``/a/_action/{send_goal,get_result,cancel_goal}`` and the topics ``/a/_action/{feedback,status}``.
Every endpoint uses XCDR1 data; profiles are ROS's (default: reliable, volatile, keep last 10;
sensor data: best effort, keep last 5; action status: reliable, transient local, keep last 1).
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from cyclonedds.core import Listener
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.qos import Policy, Qos
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

#: Seconds a peer waits for discovery (an upper bound, never a measured time).
WAIT = 5.0
_INFINITY = 0x7FFF_FFFF_FFFF_FFFF


def topic(name: str) -> str:
    """The DDS topic of ROS topic ``name``."""
    return "rt" + name


def request_topic(service: str) -> str:
    """The DDS topic a service's requests travel on."""
    return f"rq{service}Request"


def reply_topic(service: str) -> str:
    """The DDS topic a service's replies travel on."""
    return f"rr{service}Reply"


@dataclass(frozen=True)
class ActionTopics:
    """The ROS names of action ``name``'s services and topics."""

    name: str

    def service(self, which: str) -> str:
        """``send_goal``, ``get_result`` or ``cancel_goal``."""
        return f"{self.name}/_action/{which}"

    @property
    def feedback(self) -> str:
        """The feedback topic."""
        return f"{self.name}/_action/feedback"

    @property
    def status(self) -> str:
        """The status topic."""
        return f"{self.name}/_action/status"


def qos(depth: int = 10, reliable: bool = True, transient_local: bool = False, user_data: bytes | None = None) -> Qos:
    """A ROS profile as rmw_cyclonedds translates it (history, reliability, durability, XCDR1)."""
    policies: list[Any] = [
        Policy.History.KeepLast(depth),
        Policy.DataRepresentation(use_cdrv0_representation=True),
        Policy.Reliability.Reliable(max_blocking_time=_INFINITY) if reliable else Policy.Reliability.BestEffort,
        Policy.Durability.TransientLocal if transient_local else Policy.Durability.Volatile,
    ]
    if user_data is not None:
        policies.append(Policy.Userdata(user_data))
    return Qos(*policies)


#: rmw_qos_profile_default, rmw_qos_profile_sensor_data, the action status profile.
DEFAULT = qos()
SENSOR_DATA = qos(depth=5, reliable=False)
STATUS = qos(depth=1, transient_local=True)


def domain_from_env() -> int:
    """``$ROS_DOMAIN_ID`` (0 when unset)."""
    return int(os.environ.get("ROS_DOMAIN_ID", "") or 0)


class Peer:
    """One DDS participant; makes readers and writers; deletes them all on :meth:`close`."""

    def __init__(self, domain: int | None = None) -> None:
        """Join ``domain`` (default ``$ROS_DOMAIN_ID``)."""
        self.participant = DomainParticipant(domain if domain is not None else domain_from_env())
        self._entities: list[Any] = []
        self._topics: dict[str, Topic[Any]] = {}
        self._lock = threading.Lock()
        self._closed = False

    def _topic(self, name: str, data_type: type) -> Topic[Any]:
        with self._lock:
            found = self._topics.get(name)
            if found is None:
                found = self._topics[name] = Topic(self.participant, name, data_type)
            return found

    def writer(self, dds_topic: str, data_type: type, profile: Qos = DEFAULT) -> DataWriter[Any]:
        """A writer of ``data_type`` on DDS topic ``dds_topic``."""
        made: DataWriter[Any] = DataWriter(self.participant, self._topic(dds_topic, data_type), qos=profile)
        self._entities.append(made)
        return made

    def reader(
        self,
        dds_topic: str,
        data_type: type,
        profile: Qos = DEFAULT,
        on_data: Callable[[DataReader[Any]], None] | None = None,
    ) -> DataReader[Any]:
        """A reader of ``data_type`` on DDS topic ``dds_topic``, calling ``on_data(reader)`` when data arrives."""
        listener = Listener(on_data_available=on_data) if on_data is not None else None
        made: DataReader[Any] = DataReader(
            self.participant, self._topic(dds_topic, data_type), qos=profile, listener=listener
        )
        self._entities.append(made)
        return made

    def close(self) -> None:
        """Delete every entity, then the participant (idempotent)."""
        if self._closed:
            return
        self._closed = True
        entities, self._entities = self._entities, []
        topics, self._topics = list(self._topics.values()), {}
        for entity in [*reversed(entities), *topics]:
            entity.__del__()
        self.participant.__del__()


def wait_for(predicate: Callable[[], object], timeout: float = WAIT, step: float = 0.005) -> bool:
    """Poll ``predicate`` until it holds or ``timeout`` seconds have passed; its truth then."""
    end = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() >= end:
            return bool(predicate())
        time.sleep(step)
    return True


def serve_until_stdin_closes(ready: str = "ready") -> None:
    """Print ``ready`` and block until standard input closes (how a test stops a peer subprocess)."""
    import sys

    print(ready, flush=True)
    sys.stdin.read()
