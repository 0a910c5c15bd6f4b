"""What the tests of the leaves for any ROS interface share: the test interfaces, peers, a session runner.

The leaves run in a :class:`~costbt_backends.ros2.session.Ros2Session` (the backend's own join, build
and tick path, one root tick per :meth:`Runner.step`); the servers and topics they talk to are
costbt's own ``ActionServer``, ``ServiceServer``, publishers and subscriptions on other
participants of the test's private domain.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from ros2_waits import WAIT

from costbt_backends.ros2 import Ros2Backend
from costbt_backends.ros2.interfaces import RosTypes, load_types
from costbt_backends.ros2.node import Ros2Node
from costbt_backends.ros2.session import Ros2Session
from costbt_dsl import Factory
from costbt_dsl.backend import RunRequest, backend_factory
from costbt_dsl.runtime.runner import RunObserver, RunOptions
from costbt_dsl.runtime.status import RUNNING

#: costbt_interfaces in this checkout (as conftest's INTERFACES; importing conftest by name picks another
#: directory's conftest when several test folders run together).
INTERFACES = Path(__file__).resolve().parents[2] / "backends" / "costbt_interfaces"
#: The interface package written for these tests (Trigger, AddTwoInts, Fibonacci, NavigateToPose, Flags).
TEST_INTERFACES = Path(__file__).resolve().parent / "interfaces"


class Goals(RunObserver):
    """Records the ``goal`` events: (node path, outcome, reason)."""

    def __init__(self) -> None:
        self.goals: list[tuple[object, object, object]] = []

    def on_event(self, event: str, **fields: object) -> None:
        if event == "goal":
            self.goals.append((fields.get("node"), fields.get("outcome"), fields.get("reason")))

    def reasons(self) -> list[str]:
        return [str(reason) for _node, _outcome, reason in self.goals]


@pytest.fixture()
def leaf_types(domain: int, monkeypatch: pytest.MonkeyPatch) -> RosTypes:
    """costbt's interfaces, ROS 2 Humble's messages and the test package (also found by the backend's own load)."""
    monkeypatch.setenv("COSTBT_INTERFACE_PATH", str(TEST_INTERFACES))
    return load_types(INTERFACES, paths=[TEST_INTERFACES])


@pytest.fixture()
def peer(domain: int, leaf_types: RosTypes) -> Iterator[Callable[[str], Ros2Node]]:
    """Makes participants with the test types on the test's domain; closes them afterwards."""
    made: list[Ros2Node] = []

    def make(name: str = "peer") -> Ros2Node:
        node = Ros2Node(name, types=leaf_types, domain_id=domain)
        made.append(node)
        return node

    yield make
    for node in reversed(made):
        node.close()


class Runner:
    """A tree of ROS leaves in a session: step it, read its blackboard and its goal events."""

    def __init__(self, factory: Factory, xml: str, **extra: object) -> None:
        loaded = factory.load_text(xml)
        assert loaded.ok, [str(d) for d in loaded.diagnostics]
        quick: dict[str, object] = {"discovery_grace": 0.05, "world_timeout": 0.05, "answer_timeout": 0.1}
        request = RunRequest(
            RunOptions(period=0.005), extra={**quick, **extra}, factory=backend_factory(Ros2Backend(), factory)
        )
        self.observer = Goals()
        self.session = Ros2Session.open(loaded, request, self.observer)
        self._pause = threading.Event()

    def step(self) -> int:
        """One root tick."""
        status = self.session.step()
        if self.session.error is not None:
            raise AssertionError(self.session.error)
        return status

    def run(self, timeout: float = WAIT) -> int:
        """Tick every 5 ms until the root completes (or ``timeout`` s pass); its status."""
        for _ in range(int(timeout / 0.005)):
            status = self.step()
            if status != RUNNING:
                return status
            self._pause.wait(0.005)
        return self.step()

    def value(self, key: str) -> Any:
        """A root blackboard entry."""
        return self.session.root_bb.get(key)

    def close(self) -> None:
        self.session.halt()
        self.session.close()


@pytest.fixture()
def runner(leaf_types: RosTypes) -> Iterator[Callable[..., Runner]]:
    """Opens :class:`Runner` sessions on the test's domain; closes them afterwards."""
    made: list[Runner] = []

    def open_runner(factory: Factory, xml: str, **extra: object) -> Runner:
        r = Runner(factory, xml, **extra)
        made.append(r)
        return r

    yield open_runner
    for r in reversed(made):
        r.close()


def tree(body: str) -> str:
    """A one-tree document around ``body``."""
    return f'<root BTCPP_format="4" main_tree_to_execute="Main"><BehaviorTree ID="Main">{body}</BehaviorTree></root>'
