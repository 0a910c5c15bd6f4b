"""Injected clocks with timers. No node reads the wall clock; they ask ``ctx.clock``.

A timer fires from :meth:`Clock.fire_due`, which the engine calls before each root tick, so timer
callbacks (Timeout halting its child, Sleep finishing) run on the engine's thread between ticks —
the single-threaded equivalent of BT.CPP's timer thread. :class:`VirtualClock` (dry-run, sim)
moves only when told; :class:`WallClock` (ros2) follows ``time.monotonic``.
"""

from __future__ import annotations

import heapq
import itertools
import time
from collections.abc import Callable


class Timer:
    """A pending callback; :meth:`cancel` stops it from firing."""

    __slots__ = ("deadline", "callback", "cancelled")

    def __init__(self, deadline: float, callback: Callable[[], None]) -> None:
        self.deadline = deadline
        self.callback = callback
        self.cancelled = False

    def cancel(self) -> None:
        """Do not fire."""
        self.cancelled = True


class Clock:
    """Base clock: timer queue and the firing logic. Subclasses define :meth:`now`."""

    def __init__(self) -> None:
        self._queue: list[tuple[float, int, Timer]] = []
        self._seq = itertools.count()

    @property
    def timers(self) -> list[tuple[float, int, Timer]]:
        """The pending-timer heap itself (empty means nothing can fire); read it, never change it."""
        return self._queue

    def now(self) -> float:
        """Seconds since the clock's epoch."""
        raise TypeError("Clock is abstract; use VirtualClock or WallClock")

    def call_later(self, delay: float, callback: Callable[[], None]) -> Timer:
        """Run ``callback`` once ``delay`` seconds from now (at the next :meth:`fire_due` after that)."""
        t = Timer(self.now() + delay, callback)
        heapq.heappush(self._queue, (t.deadline, next(self._seq), t))
        return t

    def next_deadline(self) -> float | None:
        """The earliest pending deadline, or None."""
        while self._queue and self._queue[0][2].cancelled:
            heapq.heappop(self._queue)
        return self._queue[0][0] if self._queue else None

    def fire_due(self) -> int:
        """Fire every timer whose deadline has passed, in deadline order; return how many fired."""
        fired = 0
        now = self.now()
        while self._queue and self._queue[0][0] <= now:
            _, _, t = heapq.heappop(self._queue)
            if not t.cancelled:
                t.cancelled = True
                t.callback()
                fired += 1
        return fired


class VirtualClock(Clock):
    """A clock that moves only through :meth:`advance` / :meth:`set`."""

    def __init__(self, start: float = 0.0) -> None:
        super().__init__()
        self._now = start

    def now(self) -> float:
        """The virtual time."""
        return self._now

    def advance(self, dt: float) -> None:
        """Move time forward by ``dt`` seconds (timers fire at the next :meth:`fire_due`).

        Time is kept on a 1 ns grid, so that 80 ticks of 0.1 s read 8.0, not 7.999999999999…, in traces
        and in the nodes that compare times.
        """
        if dt < 0:
            raise ValueError("time cannot go backwards")
        self._now = round(self._now + dt, 9)

    def set(self, t: float) -> None:
        """Jump to time ``t`` (not earlier than now)."""
        self.advance(t - self._now)


class WallClock(Clock):
    """Monotonic wall time, zero at construction."""

    def __init__(self) -> None:
        super().__init__()
        self._t0 = time.monotonic()

    def now(self) -> float:
        """Seconds since construction."""
        return time.monotonic() - self._t0
