"""A programmatic sim run, one root tick at a time: for the worker's web page and the ROS 2 robot process.

::

    session = SimSession.open("trees/paper/experiment.xml", "trees/paper/cooperative.scenario.yaml")
    session.set_present("worker", True)      # from any thread: applied at the start of the next tick
    session.claim("worker", "rotor")         # the same `task` claim event as a scripted claim
    while not session.finished:
        session.step()                       # one root tick; pacing="wall" sleeps to keep real time
        snap = session.snapshot()            # tick, time, robot task and plan, claims, done, costs

:class:`SimSession` owns the tree and the cell. :meth:`SimSession.step` does what the shared run
loop does for one root tick call (advance the virtual clock by the period from the second tick on,
``on_tick``, due timers, the cell's step and the world on the blackboard, the cost model, the tick,
``on_root``, ``on_blackboard``), so a session and ``costbt run --backend sim`` produce the same
trace for the same inputs. A node that raises stops the session safely (every running node is
halted; :attr:`SimSession.error` holds the error). Intentions from other threads go into a
lock-protected queue; snapshots are immutable and built after each step.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from typing import Literal

from costbt_backends.sim.backend import SimClock, SimProgram, build_sim
from costbt_backends.sim.scenario import Scenario, load_scenario
from costbt_dsl.diagnostics import DiagnosticError
from costbt_dsl.runtime.clock import VirtualClock
from costbt_dsl.runtime.node import NodeRuntimeError, Observer
from costbt_dsl.runtime.runner import RunObserver, root_tick, stop_after_error
from costbt_dsl.runtime.status import FAILURE, IDLE, SUCCESS, status_name

Pacing = Literal["virtual", "wall"]


@dataclass(frozen=True)
class Snapshot:
    """The state after a tick (read-only).

    Attributes:
        tick: root tick calls so far.
        time: the virtual clock, seconds.
        status: the root's last status (``IDLE`` before the first tick).
        robot_task: the task the robot works on, or None.
        robot_position: ``[x, y, z]``.
        plan: the last plan of the tree's cost-ordered node (task ids), or ``[]``.
        claims: task id → agent id.
        done: finished task ids, in order.
        costs: task id → cost of the last evaluation.
        human_present: whether a worker is in the cell.
    """

    tick: int
    time: float
    status: str
    robot_task: str | None
    robot_position: tuple[float, float, float]
    plan: tuple[str, ...]
    claims: dict[str, str] = field(default_factory=dict)
    done: tuple[str, ...] = ()
    costs: dict[str, float] = field(default_factory=dict)
    human_present: bool = False


class _PlanWatcher(RunObserver):
    """Keeps the last ``plan`` and forwards every event to an optional observer."""

    def __init__(self, inner: RunObserver | None) -> None:
        self.inner = inner
        self.plan: tuple[str, ...] = ()

    def on_event(self, event: str, **fields: object) -> None:
        """Remember plans; forward."""
        if event == "plan":
            order = fields.get("order")
            self.plan = tuple(str(t) for t in order) if isinstance(order, list | tuple) else ()
        if self.inner is not None:
            self.inner.on_event(event, **fields)


class SimSession:
    """A sim run driven one root tick at a time (see the module docstring).

    Args:
        program: a built sim program (:func:`costbt_backends.sim.backend.build_sim`).
        tick_mode: ``once`` or ``exactly-once``.
        pacing: ``virtual`` (as fast as possible) or ``wall`` (each tick waits until its virtual time
            has passed on the wall clock, scaled by ``speedup``).
        observer: a run observer (a trace writer) that hears what ``costbt run`` would report.
        speedup: virtual seconds per wall second under ``wall`` pacing.
    """

    def __init__(
        self,
        program: SimProgram,
        tick_mode: str = "once",
        pacing: Pacing = "virtual",
        observer: RunObserver | None = None,
        speedup: float = 1.0,
    ) -> None:
        self.program = program
        self.tree = program.tree
        self.cell = program.cell
        self.observer = observer
        self.pacing = pacing
        self.speedup = speedup
        self.tick_mode = tick_mode
        self.ticks = 0
        self.status = IDLE
        self.error: NodeRuntimeError | None = None
        self._watch = _PlanWatcher(observer)
        self.tree.ctx.events = self._watch.on_event
        self._lock = threading.Lock()
        self._pending: list[tuple[str, str, object]] = []
        self._wall0: float | None = None
        self._snapshot = self._make_snapshot()

    @classmethod
    def open(
        cls,
        document: str,
        scenario: str | None = None,
        seed: int | None = None,
        pacing: Pacing = "virtual",
        observer: RunObserver | None = None,
    ) -> SimSession:
        """Load a document and a scenario file and build a session.

        Raises:
            DiagnosticError: the document or the scenario has errors.
        """
        from costbt_backends.sim.backend import SimBackend
        from costbt_dsl.backend import backend_factory

        factory = backend_factory(SimBackend())
        loaded = factory.load(document)
        if not loaded.ok:
            raise DiagnosticError(loaded.diagnostics)
        sc = load_scenario(scenario) if scenario else Scenario("<none>")
        node_observers: list[Observer] = [observer] if observer is not None else []  # type: ignore[list-item]
        program = build_sim(
            loaded, sc, seed if seed is not None else (sc.seed or 0), node_observers, SimClock(), factory=factory
        )
        return cls(program, sc.tick_mode or "once", pacing, observer)

    # -- intentions from other threads ------------------------------------------------------------
    def claim(self, worker_id: str, task_id: str) -> None:
        """Queue a worker's claim; applied at the start of the next tick.

        Raises:
            CellError: no such worker or task (checked at once, in the caller's thread).
        """
        self.cell.check_intention(worker_id, task_id)
        with self._lock:
            self._pending.append(("claim", worker_id, task_id))

    def release(self, worker_id: str, task_id: str) -> None:
        """Queue a worker giving a claimed task back; applied at the start of the next tick.

        Raises:
            CellError: no such worker or task (checked at once, in the caller's thread).
        """
        self.cell.check_intention(worker_id, task_id)
        with self._lock:
            self._pending.append(("release", worker_id, task_id))

    def set_present(self, worker_id: str, present: bool) -> None:
        """Queue a worker entering or leaving; applied at the start of the next tick.

        Raises:
            CellError: no such worker (checked at once, in the caller's thread).
        """
        self.cell.check_intention(worker_id)
        with self._lock:
            self._pending.append(("present", worker_id, bool(present)))

    # -- stepping ---------------------------------------------------------------------------------
    @property
    def finished(self) -> bool:
        """The tree ended (SUCCESS or FAILURE), a node raised, or the scenario's duration is over."""
        return self.error is not None or self.status in (SUCCESS, FAILURE) or self.ticks >= self.program.ticks()

    def step(self) -> int:
        """One root tick call; returns the root's status. After an error it does nothing."""
        if self.error is not None:
            return self.status
        tree = self.tree
        clock = tree.clock
        k = self.ticks + 1
        if k > 1 and isinstance(clock, VirtualClock):
            clock.advance(self.program.scenario.period)
        self._pace(clock.now())
        try:
            self.status = root_tick(tree, k, lambda: tree.tick(self.tick_mode), self.observer, self._before_tick)
            self.ticks = k
        except NodeRuntimeError as exc:
            self._stop(exc, k)
        except Exception as exc:  # a leaf or a hook raised something else: stop safely all the same
            self._stop(NodeRuntimeError(f"{type(exc).__name__}: {exc}", getattr(exc, "node", None)), k)
        self._snapshot = self._make_snapshot()
        return self.status

    def _before_tick(self, _k: int) -> None:
        """The intentions queued since the last tick, then the cell moved to the clock's time."""
        self._apply_pending()
        self.program.sync()

    def run(self, max_ticks: int | None = None) -> int:
        """Step until :attr:`finished` (or ``max_ticks`` more ticks); returns the last status."""
        n = 0
        while not self.finished and (max_ticks is None or n < max_ticks):
            self.step()
            n += 1
        return self.status

    def _pace(self, virtual: float) -> None:
        if self.pacing != "wall":
            return
        now = time.monotonic()
        if self._wall0 is None:
            self._wall0 = now - virtual / self.speedup
        wait = self._wall0 + virtual / self.speedup - now
        if wait > 0:
            time.sleep(wait)

    def _apply_pending(self) -> None:
        with self._lock:
            pending, self._pending = self._pending, []
        cell = self.cell
        for kind, worker, arg in pending:
            if kind == "claim":
                cell.claim(worker, str(arg))
            elif kind == "release":
                cell.release(worker, str(arg))
            else:
                cell.set_present(worker, bool(arg))

    def _stop(self, exc: NodeRuntimeError, k: int) -> None:
        self.error = exc
        self.ticks = k
        stop_after_error(self.tree, self.observer, exc)

    # -- reading ----------------------------------------------------------------------------------
    def snapshot(self) -> Snapshot:
        """The state after the last tick (safe to call from any thread)."""
        return self._snapshot

    def _make_snapshot(self) -> Snapshot:
        cell = self.cell
        raw = self.tree.blackboard.get("task_costs", None)
        costs: dict[str, float] = {}
        get = getattr(raw, "items", None)
        if callable(get):
            costs = {str(k): float(v) for k, v in get()}
        p = cell.robot_position
        return Snapshot(
            tick=self.ticks,
            time=cell.time,
            status=status_name(self.status),
            robot_task=cell.robot_task,
            robot_position=(p[0], p[1], p[2]),
            plan=self._watch.plan,
            claims=dict(cell.claims),
            done=tuple(cell.done),
            costs=costs,
            human_present=cell.human_present,
        )
