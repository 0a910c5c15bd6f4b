"""What the sim and ros2 live sessions share: a run ticked on the wall clock by a :class:`Ticker`.

A subclass names its run (``finished``, ``step()``) through :meth:`TickedSession._run_finished` and
:meth:`TickedSession._run_step`, and ends it in :meth:`TickedSession._finish`; this class keeps the
ticker, the session's facts and an idempotent :meth:`stop`.
"""

from __future__ import annotations

import threading
from abc import ABC, abstractmethod

from costbt_dsl.gui.session_protocol import SessionInfo, require_known
from costbt_dsl.gui.ticker import Ticker
from costbt_dsl.runtime.trace import TraceWriter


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
        self._ticker = Ticker(self.step, info.period, speed, name=name)
        self._stop_lock = threading.Lock()
        self._stopped = False

    @property
    def info(self) -> SessionInfo:
        """Tree, tasks, workers and period."""
        return self._info

    @property
    def running(self) -> bool:
        """True while the ticker thread lives."""
        return self._ticker.running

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
        """Stop ticking, then end the run once (:meth:`_finish`, under the ticker's lock). Idempotent."""
        with self._stop_lock:
            if self._stopped:
                return
            self._stopped = True
        self._ticker.stop()
        self._finish(self._ticker.lock)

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
