"""The log of refused requests, aggregated: one line per client and code per window, repeats counted.

Any host of the LAN can make the server refuse it (a request without the token is a 401), so one
line per refusal would let it fill the log. :class:`RefusalLog` writes the first refusal of each
``(client, code)`` in a window of :data:`WINDOW_S` seconds as a full line, counts the repeats, and
writes the count (``… 57 more 401 token-missing from 192.168.1.20 in the last 60 s``) when the
next window starts for that key, when the key is evicted (at most :data:`MAX_KEYS` are held) or
at :meth:`RefusalLog.flush` (the server's shutdown).
"""

from __future__ import annotations

import logging
import threading
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass

__all__ = ["MAX_KEYS", "WINDOW_S", "RefusalLog"]

#: Seconds during which repeats of one client's refusal with one code are only counted.
WINDOW_S = 60.0
#: ``(client, code)`` keys held at most; the oldest is summarised and forgotten first.
MAX_KEYS = 1024


@dataclass
class _Window:
    start: float
    status: int
    repeats: int = 0


class RefusalLog:
    """Writes refusals to ``logger`` as warnings, aggregated (see the module docstring).

    Args:
        logger: where the lines go (``costbt.gui``).
        window: seconds per window.
        clock: monotonic seconds (injected for tests).
    """

    def __init__(
        self, logger: logging.Logger, window: float = WINDOW_S, clock: Callable[[], float] = time.monotonic
    ) -> None:
        self.logger = logger
        self.window = window
        self.clock = clock
        self._windows: OrderedDict[tuple[str, str], _Window] = OrderedDict()
        self._lock = threading.Lock()

    def refused(self, method: str, path: str, client: str, status: int, code: str, message: str) -> None:
        """Record one refusal: a line if it is the first of its window, else a count."""
        now = self.clock()
        key = (client, code)
        summaries: list[tuple[tuple[str, str], _Window, float]] = []
        with self._lock:
            win = self._windows.get(key)
            if win is not None and now - win.start < self.window:
                win.repeats += 1
                return
            if win is not None:
                summaries.append((key, win, now))
            self._windows[key] = _Window(now, status)
            self._windows.move_to_end(key)
            while len(self._windows) > MAX_KEYS:
                old_key, old = self._windows.popitem(last=False)
                summaries.append((old_key, old, now))
        for k, w, t in summaries:
            self._summary(k, w, t)
        self.logger.warning("refused %s %s from %s: %d %s: %s", method, path, client, status, code, message)

    def flush(self) -> None:
        """Write the counts still held and forget them."""
        now = self.clock()
        with self._lock:
            held = list(self._windows.items())
            self._windows.clear()
        for key, win in held:
            self._summary(key, win, now)

    def _summary(self, key: tuple[str, str], win: _Window, now: float) -> None:
        if win.repeats:
            client, code = key
            self.logger.warning(
                "… %d more %d %s from %s in the last %.0f s", win.repeats, win.status, code, client, now - win.start
            )
