"""The thread that ticks a live session at wall-clock pace.

Root tick ``k`` is due ``k · period / speed`` wall seconds after the start (``speed`` is backend
seconds per wall second: 1 is real time, 10 runs the simulated cell ten times faster). A ticker
that falls more than :data:`MAX_LAG_S` behind (a slow machine, a debugger) does not burst to catch
up: it starts counting again from now. :meth:`Ticker.stop` wakes a sleeping ticker at once.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable

__all__ = ["MAX_LAG_S", "Ticker"]

#: Seconds behind schedule after which the ticker re-bases its schedule instead of bursting.
MAX_LAG_S = 1.0

LOG = logging.getLogger("costbt.gui")


class Ticker:
    """Calls ``step`` once per period on a daemon thread until it returns False or :meth:`stop`.

    Args:
        step: one root tick; returns False when the run is over (no more ticks).
        period: backend seconds per root tick (> 0).
        speed: backend seconds per wall second (> 0).
        name: the thread's name.
        clock: monotonic wall seconds (injected for tests).
        on_end: called on the ticker's thread when the run ends by itself (``step`` returned False
            or raised), not after :meth:`stop`; the session ends its run there.
    """

    def __init__(
        self,
        step: Callable[[], bool],
        period: float,
        speed: float,
        name: str = "costbt-ticker",
        clock: Callable[[], float] = time.monotonic,
        on_end: Callable[[], None] | None = None,
    ) -> None:
        if period <= 0 or speed <= 0:
            raise ValueError("period and speed must be > 0")
        self._step = step
        self.interval = period / speed
        self._clock = clock
        self._on_end = on_end
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name=name, daemon=True)
        self._lock = threading.Lock()
        #: The exception that ended the loop, if one did.
        self.error: BaseException | None = None
        #: True once the step function said the run is over.
        self.finished = False

    def start(self) -> None:
        """Start the thread."""
        self._thread.start()

    @property
    def running(self) -> bool:
        """True while the thread lives."""
        return self._thread.is_alive()

    def stop(self, timeout: float = 10.0) -> None:
        """Stop after the tick in progress (if any) and wait for the thread."""
        self._stop.set()
        if self._thread.is_alive() and threading.current_thread() is not self._thread:
            self._thread.join(timeout)

    def on_own_thread(self) -> bool:
        """True when called on the ticker's own thread (from ``step`` or ``on_end``)."""
        return threading.current_thread() is self._thread

    @property
    def lock(self) -> threading.Lock:
        """Held while a tick runs: take it to act between ticks (halting the tree, say)."""
        return self._lock

    def _loop(self) -> None:
        if self._ticks() and self._on_end is not None and not self._stop.is_set():
            try:
                self._on_end()
            except BaseException as exc:  # the session reports its own errors; the thread only ends
                LOG.error("ending the run failed: %s: %s", type(exc).__name__, exc)

    def _ticks(self) -> bool:
        """Tick until stopped (False) or the run ended by itself (True)."""
        base = self._clock()
        k = 0
        while not self._stop.is_set():
            with self._lock:
                if self._stop.is_set():
                    break
                try:
                    more = self._step()
                except BaseException as exc:  # the session reports its own errors; the loop only stops
                    self.error = exc
                    LOG.error("the tree's thread stopped: %s: %s", type(exc).__name__, exc)
                    return True
            if not more:
                self.finished = True
                return True
            k += 1
            due = base + k * self.interval
            now = self._clock()
            if now - due > MAX_LAG_S:
                base, k = now, 0
                continue
            if due > now:
                self._stop.wait(due - now)
        return False
