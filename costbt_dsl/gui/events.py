"""Fan-out of the trace to the pages: a text stream the trace writer writes into.

:class:`TraceFanout` is handed to :class:`~costbt_dsl.runtime.trace.TraceWriter` as its stream.
Each time the writer flushes (once per root tick call, and on halt/end) the complete lines are
copied to the trace file (when there is one), folded into the :class:`~costbt_dsl.gui.live_state.LiveState`
and offered to every subscriber as one batch, ``{"seq": n, "state": {...}, "events": [...]}``
(ready for an SSE ``data:`` field; ``state`` is the state after the batch, without its history, so
the pages never re-derive it). ``seq`` counts batches; the state remembers the last one it folded, so a page
that took a snapshot skips the batches the snapshot already holds.

Subscribers live on the server's asyncio loop; the tree's thread only calls
``loop.call_soon_threadsafe``, which never blocks. Each subscriber's queue is bounded: a client
that falls :data:`QUEUE_BATCHES` batches behind is cut off (it gets :data:`OVERFLOW` and its page
reconnects and starts again from a fresh snapshot), so a slow client never slows the tree.
"""

from __future__ import annotations

import asyncio
import json
import threading
from collections.abc import Callable
from typing import IO, Any

from costbt_dsl.gui.live_state import LiveState

__all__ = ["CLOSED", "OVERFLOW", "QUEUE_BATCHES", "Subscription", "TraceFanout"]

#: Batches a subscriber may have waiting before it is cut off.
QUEUE_BATCHES = 256
#: Put in a queue that overflowed; nothing follows it.
OVERFLOW = "overflow"
#: Put in every queue when the server shuts down; nothing follows it.
CLOSED = "closed"


class Subscription:
    """One client's bounded queue of batches on the server's loop.

    Items are batch strings (``{"seq": n, "state": {...}, "events": [...]}``), then possibly :data:`OVERFLOW` or
    :data:`CLOSED`, after which the stream must end.
    """

    def __init__(self, loop: asyncio.AbstractEventLoop, maxsize: int) -> None:
        self.loop = loop
        self.queue: asyncio.Queue[str] = asyncio.Queue(maxsize=maxsize + 1)
        self.maxsize = maxsize
        self.ended = False

    def offer(self, item: str) -> None:
        """Queue ``item`` (on the loop's thread); on overflow empty the queue and end with OVERFLOW."""
        if self.ended:
            return
        if item in (OVERFLOW, CLOSED):
            self._end(item)
            return
        if self.queue.qsize() >= self.maxsize:
            self._end(OVERFLOW)
            return
        self.queue.put_nowait(item)

    def _end(self, marker: str) -> None:
        self.ended = True
        while not self.queue.empty():
            self.queue.get_nowait()
        self.queue.put_nowait(marker)

    async def get(self) -> str:
        """The next batch or end marker."""
        return await self.queue.get()


class TraceFanout:
    """A write-only text stream that splits the trace into events for the state and the pages.

    An ``OSError`` while writing the tee (a full disk, a FIFO whose reader went away) never reaches
    the run: the tee is dropped, the error kept in :attr:`tee_error` and ``on_tee_error`` called
    once (on the thread that wrote); the run and the pages go on without the trace.

    Args:
        state: the state to fold events into.
        tee: where the trace also goes (the ``--trace`` file), or None.
        queue_batches: the bound of each subscriber's queue.
        on_tee_error: called once with the first OSError of the tee.
    """

    def __init__(
        self,
        state: LiveState,
        tee: IO[str] | None = None,
        queue_batches: int = QUEUE_BATCHES,
        on_tee_error: Callable[[OSError], None] | None = None,
    ) -> None:
        self.state = state
        self.tee = tee
        self.tee_error: OSError | None = None
        self.queue_batches = queue_batches
        self._on_tee_error = on_tee_error
        self._buffer = ""
        self._subs: list[Subscription] = []
        self._lock = threading.Lock()
        self._closed = False
        self._seq = 0

    # -- the stream side (the tree's thread) -------------------------------------------------
    def write(self, text: str) -> int:
        """Buffer trace text; complete lines are published at :meth:`flush`."""
        self._buffer += text
        return len(text)

    def flush(self) -> None:
        """Publish the complete lines written since the last flush."""
        if "\n" not in self._buffer:
            return
        head, _, self._buffer = self._buffer.rpartition("\n")
        lines = [line for line in head.split("\n") if line.strip()]
        if not lines:
            return
        tee = self.tee
        if tee is not None:
            self.to_tee(lambda: (tee.write("\n".join(lines) + "\n"), tee.flush()))
        events: list[dict[str, Any]] = [json.loads(line) for line in lines]
        self._seq += 1
        self.state.apply(events, self._seq)
        snap = json.dumps(self.state.snapshot(history=False), separators=(",", ":"), default=str)
        body = ",".join(lines)
        self.publish(f'{{"seq":{self._seq},"state":{snap},"events":[{body}]}}')

    def writable(self) -> bool:
        """A stream one can write to."""
        return True

    def to_tee(self, action: Callable[[], object]) -> None:
        """Run ``action`` on the tee (a write, a flush, a held trace's ``begin``); an OSError drops the tee."""
        if self.tee is None:
            return
        try:
            action()
        except OSError as exc:
            self.tee = None
            self.tee_error = exc
            if self._on_tee_error is not None:
                self._on_tee_error(exc)

    # -- the subscriber side -----------------------------------------------------------------
    def subscribe(self, loop: asyncio.AbstractEventLoop) -> Subscription:
        """A new subscription whose items arrive on ``loop`` (already ended if the fan-out is closed)."""
        sub = Subscription(loop, self.queue_batches)
        with self._lock:
            if self._closed:
                sub.offer(CLOSED)
                return sub
            self._subs.append(sub)
        return sub

    def unsubscribe(self, sub: Subscription) -> None:
        """Stop sending to ``sub``."""
        with self._lock:
            if sub in self._subs:
                self._subs.remove(sub)

    @property
    def subscribers(self) -> int:
        """How many clients are subscribed."""
        with self._lock:
            return len(self._subs)

    def publish(self, item: str) -> None:
        """Offer ``item`` to every subscriber without blocking; a subscriber whose loop is gone is dropped."""
        with self._lock:
            subs = list(self._subs)
        for sub in subs:
            try:
                sub.loop.call_soon_threadsafe(sub.offer, item)
            except RuntimeError:  # the loop is closed: that client is gone
                self.unsubscribe(sub)

    def close(self) -> None:
        """End every subscription (server shutdown); later subscriptions end at once."""
        with self._lock:
            self._closed = True
            subs = list(self._subs)
            self._subs.clear()
        for sub in subs:
            try:
                sub.loop.call_soon_threadsafe(sub.offer, CLOSED)
            except RuntimeError:
                pass
