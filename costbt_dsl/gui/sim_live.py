"""The live session of the ``sim`` backend: a thin adapter from the sim's own session to the server's protocol.

:class:`costbt_backends.sim.session.SimSession` owns the tree and the cell, steps one root tick at
a time exactly as ``costbt run --backend sim`` does, and queues the worker's intentions from other
threads (applied at the start of the next tick through the cell's own ``claim``/``set_present``,
so a claim from the page is the same ``task`` claim event a scripted claim is). This adapter adds
what the server needs on top: ids checked before they are queued, a wall-clock
:class:`~costbt_dsl.gui.ticker.Ticker` thread, and a stop that halts the tree between two ticks
and ends the trace.
"""

from __future__ import annotations

import threading
from typing import TYPE_CHECKING

from costbt_backends.sim.backend import SimBackend, build_sim, resolve_seed
from costbt_backends.sim.session import SimSession
from costbt_dsl.gui.events import TraceFanout
from costbt_dsl.gui.session_protocol import SessionInfo, require_known
from costbt_dsl.gui.sessions import SessionOptions
from costbt_dsl.gui.ticked_session import TickedSession
from costbt_dsl.runtime.clock import VirtualClock
from costbt_dsl.runtime.runner import halt_tree
from costbt_dsl.runtime.status import status_name
from costbt_dsl.runtime.trace import TraceWriter

if TYPE_CHECKING:
    from costbt_dsl.loader import Loaded

__all__ = ["SimLiveSession", "open_sim_session"]


def open_sim_session(loaded: Loaded, options: SessionOptions, fanout: TraceFanout) -> SimLiveSession:
    """Build the sim cell and tree for ``options.scenario``; the trace goes into ``fanout``.

    Raises:
        DiagnosticError: the scenario is invalid or does not fit the document.
    """
    request = options.request()
    scenario = SimBackend().scenario_for(request)
    tick_mode = options.tick_mode or scenario.tick_mode or "once"
    tree_name = loaded.main_tree or ""
    writer = TraceWriter(fanout, tree_name, "sim", tick_mode)  # type: ignore[arg-type]
    program = build_sim(
        loaded,
        scenario,
        resolve_seed(request, scenario),
        [writer],  # type: ignore[list-item]
        VirtualClock(),
        factory=request.factory,
    )
    sim = SimSession(program, tick_mode, pacing="virtual", observer=writer)
    return SimLiveSession(sim, writer, tree_name, options.speed)


class SimLiveSession(TickedSession):
    """A :class:`~costbt_dsl.gui.session_protocol.LiveSession` over a :class:`SimSession`.

    Args:
        sim: the sim's session (virtual pacing: the ticker keeps the wall-clock pace).
        writer: the trace writer the session reports to (its ``start`` line is written).
        tree_name: the main tree's ID.
        speed: simulated seconds per wall second.
    """

    def __init__(self, sim: SimSession, writer: TraceWriter, tree_name: str, speed: float) -> None:
        self.sim = sim
        info = SessionInfo(
            tree=tree_name,
            backend="sim",
            tasks=tuple(sim.cell.objects),
            workers=tuple(sim.cell.worker_ids()),
            period=sim.program.scenario.period,
        )
        super().__init__(writer, info, speed, "costbt-sim")

    def claim(self, worker: str, task: str) -> None:
        """Queue ``worker``'s claim of ``task`` (applied at the start of the next tick)."""
        self.require_claimable(worker, task)
        self.sim.claim(worker, task)

    def release(self, worker: str, task: str) -> None:
        """Queue ``worker`` giving ``task`` back (applied at the start of the next tick)."""
        self.require_claimable(worker, task)
        self.sim.release(worker, task)

    def set_present(self, worker: str, present: bool) -> None:
        """Queue ``worker`` entering or leaving the cell."""
        require_known("worker", worker, self._info.workers)
        self.sim.set_present(worker, bool(present))

    def _end_reason(self) -> str:
        sim = self.sim
        if sim.error is not None:
            return f"a node raised: {sim.error}"
        if sim.ticks >= sim.program.ticks():
            return f"the scenario's duration ran out after {sim.ticks} tick(s)"
        return f"the tree returned {status_name(sim.status)} after {sim.ticks} tick(s)"

    def _run_finished(self) -> bool:
        return self.sim.finished

    def _run_step(self) -> None:
        self.sim.step()

    def _finish(self, tick_lock: threading.Lock) -> None:
        """Halt the tree (``halt_tree``; already done if a node raised), write ``end``."""
        with tick_lock:
            if self.sim.error is None:
                halt_tree(self.sim.tree, self.writer)
            self.writer.on_end(self.sim.ticks, self.sim.status)
