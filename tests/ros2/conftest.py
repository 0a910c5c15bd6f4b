"""Fixtures for the ros2 transport tests: the interface files, and a private loopback DDS domain per test.

Every DDS test gets its own ``ROS_DOMAIN_ID`` and a ``CYCLONEDDS_URI`` that binds Cyclone to the
loopback interface only and tags discovery with a tag of its own (this process's
:data:`DISCOVERY_TAG` and the test's number), so tests neither see each other, nor the tests of
another pytest process that drew the same domain id, nor leave the machine; every node a test makes
through :func:`make_node` is closed after it. The tag is per test because domain ids are reused
within a process (there are fewer than 233 and more DDS tests): a participant of an earlier test
that is still in discovery (a killed server whose lease a test made an hour long) would otherwise
answer a later test on the same id. cyclonedds and rosbags
come with the ``[ros2]`` extra: under CI (CI=true) their absence fails the tests, elsewhere it skips them.
"""

from __future__ import annotations

import importlib.util
import itertools
import os
import uuid
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
INTERFACES = REPO / "backends" / "costbt_interfaces"
#: Discovery tag of this test process: participants with another tag (another pytest process, another
#: engineer's run on the same machine and domain id) are ignored, so a test never sees a foreign action
#: server or publisher. Subprocesses a test starts inherit ``CYCLONEDDS_URI`` and so the tag.
DISCOVERY_TAG = f"costbt-tests-{os.getpid()}-{uuid.uuid4().hex[:12]}"


def loopback_uri(tag: str) -> str:
    """Cyclone configuration for the tests: loopback only (multicast kept for discovery on lo), discovery ``tag``."""
    return (
        "<CycloneDDS><Domain><General><Interfaces><NetworkInterface name='lo'/></Interfaces></General>"
        f"<Discovery><Tag>{tag}</Tag></Discovery></Domain></CycloneDDS>"
    )


#: Numbers the tests' discovery tags.
_TAGS = itertools.count(1)
#: Test domains are drawn from this range (ROS 2 allows 0..232; 0 is everyone's default).
_DOMAINS = itertools.cycle(range(100 + os.getpid() % 50, 233))

_MISSING = [name for name in ("cyclonedds", "rosbags") if importlib.util.find_spec(name) is None]
if _MISSING:  # `make test` installs the extra: without it the set-up is broken, which is a failure, not a skip
    raise RuntimeError(f"the ros2 tests need {', '.join(_MISSING)}: install costbt with the [ros2] extra (make test)")

from costbt_backends.ros2.interfaces import RosTypes, load_types  # noqa: E402
from costbt_backends.ros2.node import Ros2Node  # noqa: E402


@pytest.fixture(scope="session")
def interfaces_dir() -> Path:
    """The costbt_interfaces colcon package in this checkout."""
    return INTERFACES


@pytest.fixture(scope="session")
def types() -> RosTypes:
    """costbt's interfaces read from the colcon package in this checkout, with ROS 2 Humble's messages."""
    return load_types(INTERFACES)


@pytest.fixture()
def domain(monkeypatch: pytest.MonkeyPatch) -> int:
    """A fresh DDS domain id, set as ROS_DOMAIN_ID, with Cyclone restricted to loopback."""
    domain_id = next(_DOMAINS)
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain_id))
    monkeypatch.setenv("CYCLONEDDS_URI", loopback_uri(f"{DISCOVERY_TAG}-{next(_TAGS)}"))
    monkeypatch.setenv("COSTBT_INTERFACES_DIR", str(INTERFACES))
    return domain_id


@pytest.fixture()
def make_node(domain: int, types: RosTypes) -> Iterator[Callable[..., Ros2Node]]:
    """Makes nodes on the test's domain; closes them all afterwards."""
    made: list[Ros2Node] = []

    def make(name: str = "test", **kwargs: object) -> Ros2Node:
        node = Ros2Node(name, types=types, domain_id=domain, **kwargs)  # type: ignore[arg-type]
        made.append(node)
        return node

    yield make
    for node in reversed(made):
        node.close()
