"""A ros2 run driven one root tick at a time, whose worker intentions are published: for ``costbt serve``.

::

    session = Ros2Session.open(loaded, RunRequest(RunOptions(period=0.1)), observer=writer)
    session.publish_claim("worker", "rotor")   # any thread: a HumanIntention CLAIM on the topic
    while not session.finished:
        session.step()                         # one root tick on the wall clock
    session.halt()                             # halt the tree, cancel every goal left running
    session.close()                            # leave the DDS domain

:class:`Ros2Session` does for one root tick what :class:`~costbt_backends.ros2.backend.Ros2Backend`'s
run loop does (``on_tick``, due timers, the world snapshot on the root blackboard and for the
condition leaves, the tick, ``on_root``, ``on_blackboard``), with the same leaves, the same world
reader and the same waits for the server and the first samples before the first tick; the caller
paces the ticks (the web server's ticker does).

A claim is not applied to the tree directly: :meth:`Ros2Session.publish_claim` publishes it as a
``costbt_interfaces/msg/HumanIntention`` (``CLAIM``, reliable) on ``/costbt/human/intention``,
where the robot hears it, and recorded in the session's own world reader as an intention heard
(:meth:`~costbt_backends.ros2.world.WorldState.record_own`; the reader ignores this process's
samples), so a claim from the page takes effect at the next tick as on the sim.

The trace's ``task`` events are the intentions the world reader heard, in their order (the
workers' and the robot's own: :class:`~costbt_backends.ros2.feed.WorldFeed`, as in ``costbt run``);
``--scenario`` is applied as there (:func:`~costbt_backends.ros2.feed.apply_scenario`).
:func:`intention_events` derives events from two snapshots instead, for a world whose reader lost
its log.
"""

from __future__ import annotations

import threading
from typing import TYPE_CHECKING, Any

from costbt_backends.ros2 import qos as ros_qos
from costbt_backends.ros2.backend import Ros2Link, _build, join
from costbt_backends.ros2.world import HUMAN_INTENTION_TYPE, Intention, WorldSnapshot
from costbt_dsl.runtime.blackboard import Blackboard
from costbt_dsl.runtime.node import NodeRuntimeError
from costbt_dsl.runtime.runner import RunObserver, halt_tree, root_tick, stop_after_error
from costbt_dsl.runtime.status import FAILURE, IDLE, SUCCESS

if TYPE_CHECKING:
    from costbt_backends.ros2.feed import WorldFeed
    from costbt_backends.ros2.node import Publisher
    from costbt_dsl.backend import RunRequest
    from costbt_dsl.loader import Loaded

__all__ = ["UNKNOWN_DONER", "Ros2Session", "intention_events"]

#: The ``agent`` of a ``done`` event for a task nobody was seen holding.
UNKNOWN_DONER = "human"


def intention_events(before: WorldSnapshot, after: WorldSnapshot) -> list[dict[str, str]]:
    """The ``task`` events (``task``, ``agent``, ``phase``) that take the world from ``before`` to ``after``.

    Claims first (in ``after``'s order), then withdrawn claims, then finished tasks (in the order
    they were reported). A claim that turned into ``done`` is only ``done``.
    """
    events: list[dict[str, str]] = []
    newly_done = [t for t in after.tasks_done if t not in before.tasks_done]
    for task, agent in after.task_claims.items():
        if before.task_claims.get(task) != agent:
            events.append({"task": task, "agent": agent, "phase": "claim"})
    for task, agent in before.task_claims.items():
        if task not in after.task_claims and task not in newly_done:
            events.append({"task": task, "agent": agent, "phase": "abandon"})
    for task in newly_done:
        agent = before.task_claims.get(task) or after.task_claims.get(task) or UNKNOWN_DONER
        events.append({"task": task, "agent": agent, "phase": "done"})
    return events


class Ros2Session:
    """A ros2 run, one root tick per :meth:`step` (see the module docstring).

    Use :meth:`open`; the constructor takes the parts already made.

    Args:
        link: the DDS participant (closed by :meth:`close`), the action client, the world reader
            and what the leaves share.
        intentions: the publisher of the worker's claims on ``/costbt/human/intention``.
        tree: the built tree (ros2 leaves, wall clock).
        root_bb: the tree's root blackboard.
        observer: the run observer (a trace writer), or None.
        tick_mode: ``once`` or ``exactly-once``.
        feed: what runs before each tick (the world on the blackboard, its task events).
    """

    def __init__(
        self,
        link: Ros2Link,
        intentions: Publisher,
        tree: Any,
        root_bb: Blackboard,
        observer: RunObserver | None,
        feed: WorldFeed,
        tick_mode: str = "once",
    ) -> None:
        self.node = link.node
        self.client = link.client
        self.world = link.world
        self.services = link.services
        self.tree = tree
        self.root_bb = root_bb
        self.observer = observer
        self.tick_mode = tick_mode
        self.ticks = 0
        self.status = IDLE
        self.error: NodeRuntimeError | None = None
        self.intentions = intentions
        self._lock = threading.Lock()
        self._closed = False
        if observer is not None:
            tree.ctx.events = observer.on_event
        self.feed = feed

    @classmethod
    def open(cls, loaded: Loaded, request: RunRequest, observer: RunObserver | None = None) -> Ros2Session:
        """Join the domain (the backend's :func:`~costbt_backends.ros2.backend.join`), settle, build the tree.

        ``request.extra`` takes the backend's keys (``ros_args``, ``world_topics``, ``action``,
        ``answer_timeout``, ``halt_bound``, ``discovery_grace``, ``world_timeout``, ``clock_timeout``;
        the node is ``costbt_serve`` unless ``-r __node:=`` renames it); the server being absent is
        not an error here (its leaves fail with the reason, as in ``costbt run``). The tick mode is
        ``request.options``'.

        Raises:
            DiagnosticError: ``$ROS_DOMAIN_ID`` is invalid (ROS101), or the interfaces or the
                document cannot be built.
        """
        from costbt_backends.ros2.feed import apply_scenario
        from costbt_backends.ros2.leaves import SERVICE

        loaded, scenario = apply_scenario(loaded, request)
        link = join(loaded, request, "costbt_serve")
        try:
            # made before the waits, so the robot has discovered it by the first claim
            intentions = link.node.publisher(link.world.topics.human_intention, HUMAN_INTENTION_TYPE, ros_qos.DEFAULT)
            link.settle(request)
            root_bb = Blackboard()
            tree = _build(loaded, link.services, SERVICE, root_bb, observer, request.factory, link.clock)
            feed = link.feed(tree, root_bb, loaded, scenario, request)
            return cls(link, intentions, tree, root_bb, observer, feed, request.options.tick_mode)
        except BaseException:
            link.node.close()
            raise

    # -- intentions (any thread) ---------------------------------------------------------------
    def publish_claim(self, worker: str, task: str) -> None:
        """Publish ``worker``'s claim of ``task`` on ``/costbt/human/intention`` (reliable)."""
        self._publish(worker, task, Intention.CLAIM)

    def publish_release(self, worker: str, task: str) -> None:
        """Publish ``worker`` giving ``task`` back (``RELEASE``), as :meth:`publish_claim` publishes a claim."""
        self._publish(worker, task, Intention.RELEASE)

    def _publish(self, worker: str, task: str, code: int) -> None:
        from costbt_backends.ros2.action_common import stamp_now

        types = self.node.types
        message = types.message(
            HUMAN_INTENTION_TYPE, stamp=stamp_now(types), worker_id=worker, task_id=task, intention=code
        )
        with self._lock:  # published and recorded in one order, whichever thread calls
            self.intentions.publish(message)
            self.world.record_own(message)

    # -- stepping (the ticking thread) ----------------------------------------------------------
    @property
    def finished(self) -> bool:
        """The root ended (SUCCESS or FAILURE) or a node raised."""
        return self.error is not None or self.status in (SUCCESS, FAILURE)

    def step(self) -> int:
        """One root tick; returns the root's status. After an error it does nothing."""
        if self.error is not None:
            return self.status
        tree = self.tree
        k = self.ticks + 1
        try:
            self.status = root_tick(tree, k, lambda: tree.tick(self.tick_mode), self.observer, self._world_now)
            self.ticks = k
        except NodeRuntimeError as exc:
            self._stop(exc, k)
        except Exception as exc:  # a leaf raised something else: stop safely all the same
            self._stop(NodeRuntimeError(f"{type(exc).__name__}: {exc}", getattr(exc, "node", None)), k)
        return self.status

    def _world_now(self, _k: int = 0) -> None:
        """Take the world (with the claims published so far), report its events, write it."""
        self.feed.update()

    def _stop(self, exc: NodeRuntimeError, k: int) -> None:
        self.error = exc
        self.ticks = k
        stop_after_error(self.tree, self.observer, exc, self.halt)

    # -- ending ----------------------------------------------------------------------------------
    def halt(self) -> list[bytes]:
        """Halt the tree (``halt_tree``: each running goal is canceled), then cancel whatever still runs.

        Returns the ids of goals that neither acknowledged the cancel nor ended within the halt bound.
        """
        from costbt_backends.ros2.goal_tracker import cancel_all

        halt_tree(self.tree, self.observer)
        return cancel_all(self.client, self.services.halt_bound)

    def close(self) -> None:
        """Say how many goals failed, per reason (``GoalFailures.summary``); leave the DDS domain (idempotent)."""
        if not self._closed:
            self._closed = True
            self.services.failures.summary()
            self.node.close()
