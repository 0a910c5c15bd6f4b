"""The full snapshot a page gets when it connects, serialised at most once per trace batch, off the event loop.

Two hundred phones connecting at once must not stall the server: building and serialising the
snapshot for each of them on the event loop held every other request up (a claim waited seconds).
:class:`SnapshotCache` builds the JSON text in a worker thread (:func:`asyncio.to_thread`), and
every client that asks while a build runs, or before the next batch, shares that one text.

A client subscribes to the stream *before* it asks for the snapshot, so the snapshot it gets must
hold every change made before that moment (every batch folded, every intention the page sent):
:meth:`SnapshotCache.get` takes the state's ``version`` when asked and only accepts a text built
from that version or a later one.
"""

from __future__ import annotations

import asyncio
import threading
from collections.abc import Callable

__all__ = ["SnapshotCache"]


class SnapshotCache:
    """One serialised snapshot per batch, shared by every client (see the module docstring).

    Args:
        build: returns ``(version, json_text)`` of the state now; called on a worker thread.
        current_version: the state's ``version`` now (cheap; called on the loop).
    """

    def __init__(self, build: Callable[[], tuple[int, str]], current_version: Callable[[], int]) -> None:
        self._build = build
        self._current_version = current_version
        self._text: tuple[int, str] | None = None
        self._inflight: asyncio.Future[tuple[int, str]] | None = None
        #: Snapshots built so far (for tests and diagnostics).
        self.builds = 0
        #: The thread ids the builds ran on (never the loop's).
        self.build_threads: set[int] = set()

    async def get(self) -> str:
        """The snapshot as JSON text, holding at least every batch folded when this was called."""
        wanted = self._current_version()
        while True:
            cached = self._text
            if cached is not None and cached[0] >= wanted:
                return cached[1]
            flight = self._inflight
            if flight is None or flight.done():
                flight = asyncio.ensure_future(self._fly())
                self._inflight = flight
            version, text = await asyncio.shield(flight)
            if version >= wanted:
                return text

    async def _fly(self) -> tuple[int, str]:
        """One build on a worker thread; the text is cached before any waiter resumes."""
        version, text = await asyncio.to_thread(self._run_build)
        if self._text is None or version > self._text[0]:
            self._text = (version, text)
        return version, text

    def _run_build(self) -> tuple[int, str]:
        self.builds += 1
        self.build_threads.add(threading.get_ident())
        return self._build()
