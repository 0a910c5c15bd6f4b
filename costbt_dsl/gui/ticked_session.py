"""What the sim and ros2 live sessions share: a run ticked on the wall clock by a :class:`Ticker`.

A subclass names its run (``finished``, ``step()``) through :meth:`TickedSession._run_finished` and
:meth:`TickedSession._run_step`, and ends it in :meth:`TickedSession._finish`; this class keeps the
ticker, the session's facts and an idempotent :meth:`stop`.
"""

from __future__ import annotations

import logging
import threading
from abc import ABC, abstractmethod

from costbt_dsl.gui.session_protocol import SessionInfo, require_known
from costbt_dsl.gui.ticker import Ticker
from costbt_dsl.runtime.trace import TraceWriter

LOG = logging.getLogger("costbt.gui")

#: Seconds a second caller of :meth:`TickedSession.stop` waits for the first to end the run.
STOP_WAIT_S = 30.0


class TickedSession(ABC):
    """A live session whose root ticks come from a wall-clock ticker thread.

    Args:
        writer: the trace writer the run reports to (its ``start`` line is written).
        info: tree, tasks, workers and period.
        speed: backend seconds per wall second.
        name: the ticker thread's name.
    """

    def __init__(self, writer: TraceWriter, info: SessionInfo, speed: float, name: str) -> None:
        self.writer = writer
        self._info = info
        self._ticker = Ticker(self.step, info.period, speed, name=name, on_end=self._ended_by_itself)
        self._stop_lock = threading.Lock()
        self._stopped = False
        self._ended = threading.Event()
        self._by_itself = False

    @property
    def info(self) -> SessionInfo:
        """Tree, tasks, workers and period."""
        return self._info

    @property
    def running(self) -> bool:
        """True while the ticker thread lives."""
        return self._ticker.running

    @property
    def ended_by_itself(self) -> bool:
        """True when the run ended on its own (root finished, a node raised, the duration), not by :meth:`stop`."""
        return self._by_itself

    def start(self) -> None:
        """Start ticking at the session's pace."""
        self._ticker.start()

    def step(self) -> bool:
        """One root tick; False when the run is over (the root finished, a node raised, the duration)."""
        if self._run_finished():
            return False
        self._run_step()
        return not self._run_finished()

    def require_claimable(self, worker: str, task: str) -> None:
        """Raise :class:`~costbt_dsl.gui.session_protocol.IntentionError` for an unknown worker or task."""
        require_known("worker", worker, self._info.workers)
        require_known("task", task, self._info.tasks)

    def stop(self) -> None:
        """Stop ticking, then end the run once (:meth:`_finish`, under the ticker's lock). Idempotent.

        The ticker calls it on its own thread when the run ends by itself, so the trace's ``end``
        is written then and the pages show the run is over (claims and presence are refused).
        """
        with self._stop_lock:
            first = not self._stopped
            self._stopped = True
        if not first:  # another thread ends the run: wait for its end (unless that is this thread's caller)
            if not self._ticker.on_own_thread():
                self._ended.wait(STOP_WAIT_S)
            return
        try:
            self._ticker.stop()
            self._finish(self._ticker.lock)
        finally:
            self._ended.set()

    def _ended_by_itself(self) -> None:
        """The ticker saw the run over: end it now (``end`` in the trace) and say so once in the log."""
        self._by_itself = True
        self.stop()
        LOG.warning("the run is over (%s); the pages say so, Ctrl-C stops the server", self._end_reason())

    def _end_reason(self) -> str:
        """Why the run ended, in words (a subclass may know better)."""
        return "the tree finished, a node raised, or its time ran out"

    # -- what a subclass supplies -----------------------------------------------------------
    @abstractmethod
    def _run_finished(self) -> bool:
        """True once the run is over."""

    @abstractmethod
    def _run_step(self) -> None:
        """One root tick of the run."""

    @abstractmethod
    def _finish(self, tick_lock: threading.Lock) -> None:
        """Halt the run and write ``end``, holding ``tick_lock`` while the tree is touched."""
