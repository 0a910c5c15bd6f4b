"""The event loop behind a tree's asyncio actions: the tree owns one, or joins the caller's.

A tree with no async action never creates any of this. The first :class:`~costbt_dsl.AsyncActionNode`
that is built puts an :class:`AsyncDriver` into its tree's context. From then on:

* **Owned loop** (the tree is ticked from plain synchronous code: ``tree.tick_once()``, ``costbt
  run``): the driver's own loop, whose time is the tree's clock (:class:`ClockLoop`), so an
  ``await asyncio.sleep(2)`` takes two seconds of *virtual* time under the dry-run and sim backends
  and two real seconds under a wall clock. Before every root tick the loop runs everything that is
  ready (:meth:`AsyncDriver.pump`) and never blocks there; ``tick_while_running`` lets it run while
  it waits between ticks.
* **Joined loop** (``await tree.tick_once_async()`` and the other ``*_async`` methods, inside a
  running loop): tasks are created on the running loop and run whenever the caller awaits.

A halt cancels the task (``task.cancel()``, once) and awaits its clean-up: with an owned loop at
once, until the coroutine has finished or for at most ``halt_timeout`` seconds (under a virtual clock,
until it waits for time, which cannot pass during a halt); with a joined loop before the ``*_async``
call returns. An exception raised by the clean-up is raised by the halt (or by that call).

A tree keeps to the loop its async actions run on: ticking with the sync methods while tasks run on
the caller's loop, or with the ``*_async`` methods while they run on the tree's own loop, is a
clear ``RuntimeError`` (:meth:`AsyncDriver.check_loop`) rather than a task that never progresses.
"""

from __future__ import annotations

import asyncio
import contextlib
from collections.abc import Coroutine
from typing import Any

from costbt_dsl.runtime.clock import Clock, VirtualClock
from costbt_dsl.runtime.node import TreeContext

#: Loop iterations one pump may run before it gives up (a coroutine that never stops yielding).
MAX_PUMP_ITERATIONS = 10_000


class ClockLoop(asyncio.SelectorEventLoop):
    """An event loop whose ``time()`` is the tree's clock: timers follow virtual time under a virtual clock."""

    def __init__(self, clock: Clock) -> None:
        super().__init__()
        self._tree_clock = clock

    def time(self) -> float:
        """The tree clock's time."""
        return self._tree_clock.now()

    def has_ready(self) -> bool:
        """True while callbacks are ready to run (asyncio's own ready queue)."""
        return bool(getattr(self, "_ready", ()))


def running_loop() -> asyncio.AbstractEventLoop | None:
    """The loop running in this thread, if any."""
    try:
        return asyncio.get_running_loop()
    except RuntimeError:
        return None


class AsyncDriver:
    """Creates, pumps and cancels the tasks of one tree's async actions (see the module docstring).

    Args:
        ctx: the tree's context (its clock, and the wake-up flag a finished task sets).
        halt_timeout: the longest a halt waits for a cancelled coroutine's clean-up, in seconds.
    """

    def __init__(self, ctx: TreeContext, halt_timeout: float = 5.0) -> None:
        self.ctx = ctx
        self.halt_timeout = halt_timeout
        self._own: ClockLoop | None = None
        self._wake: asyncio.Event | None = None
        #: Cancelled tasks of a joined loop (with their nodes), awaited by the tree's ``*_async`` methods.
        self.cancelled: dict[asyncio.Task[Any], Any] = {}
        self.tasks: set[asyncio.Task[Any]] = set()
        #: The loop the running tasks are on (None: none runs).
        self.tasks_loop: asyncio.AbstractEventLoop | None = None

    @classmethod
    def of(cls, ctx: TreeContext) -> AsyncDriver:
        """The driver of the tree ``ctx`` belongs to (made on first use)."""
        driver = ctx.async_driver
        if driver is None:
            driver = ctx.async_driver = cls(ctx)
        return driver  # type: ignore[no-any-return]

    # -- the loop ----------------------------------------------------------------------------
    def own_loop(self) -> ClockLoop:
        """The tree's own loop (created on first use)."""
        if self._own is None or self._own.is_closed():
            self._own = ClockLoop(self.ctx.clock)
        return self._own

    def loop(self) -> asyncio.AbstractEventLoop:
        """The running loop when there is one (joined), else the tree's own."""
        return running_loop() or self.own_loop()

    def start(self, coro: Coroutine[Any, Any, object]) -> asyncio.Task[Any]:
        """Schedule ``coro`` as a task; its end wakes the tree (BT.CPP's ``emitWakeUpSignal``).

        On the owned loop the coroutine runs at once up to its first ``await`` that waits (so an
        ``asyncio.sleep(2)`` started at t = 0 ends at t = 2); on a joined loop, when the caller awaits.
        """
        loop = self.loop()
        task = loop.create_task(coro)
        self.tasks.add(task)
        self.tasks_loop = loop
        task.add_done_callback(self._done)
        self.pump()
        return task

    def _done(self, task: asyncio.Task[Any]) -> None:
        self.tasks.discard(task)
        if not self.tasks:
            self.tasks_loop = None
        self.ctx.emit_wakeup()
        if self._wake is not None:
            self._wake.set()

    def check_loop(self) -> None:
        """Refuse an ``*_async`` tick while the running async actions are on another loop (the tree's own).

        Raises:
            RuntimeError: the tick would leave the running tasks without a loop that runs them.
        """
        if self.tasks and self.tasks_loop is not None and self.tasks_loop is not running_loop():
            where = "the tree's own loop" if self.tasks_loop is self._own else "another event loop"
            raise RuntimeError(
                f"this tree's async actions run on {where}: keep to one way of ticking it "
                "(the sync methods, or the *_async methods inside one running loop)"
            )

    def pump(self) -> None:
        """Run the owned loop until nothing is ready (timers due by the clock fire); never blocks."""
        loop = self._own
        if loop is None or loop.is_closed() or loop.is_running() or running_loop() is not None:
            return
        for _ in range(MAX_PUMP_ITERATIONS):
            loop.call_soon(loop.stop)
            loop.run_forever()
            if not loop.has_ready():
                break

    def wait(self, seconds: float) -> None:
        """Let the owned loop run for ``seconds`` of wall time, or until a task ends (``tick_while_running``)."""
        loop = self.own_loop()
        if self._wake is None:
            self._wake = asyncio.Event()
        wake = self._wake
        wake.clear()

        async def sleep() -> None:
            with contextlib.suppress(asyncio.TimeoutError):
                await asyncio.wait_for(wake.wait(), seconds)

        loop.run_until_complete(sleep())

    def cancel(self, task: asyncio.Task[Any], node: Any = None) -> None:
        """Cancel ``task`` (of ``node``) once and await its clean-up as the module docstring says."""
        if task.done():
            return
        task.cancel()
        if task.get_loop() is not self._own:  # joined: the *_async call awaits it
            self.cancelled[task] = node
            return
        loop = self._own
        if loop is None or loop.is_closed() or loop.is_running() or running_loop() is not None:
            return  # the owned loop cannot run now (inside another loop): cancelled, not awaited
        if isinstance(self.ctx.clock, VirtualClock):
            self.pump()
            return

        async def settle() -> None:
            await asyncio.wait([task], timeout=self.halt_timeout)

        loop.run_until_complete(settle())

    async def settle_cancelled(self) -> None:
        """Await the clean-up of tasks cancelled while joined (at most ``halt_timeout`` seconds).

        Raises:
            NodeRuntimeError: a clean-up raised (the first one; located at the user's line).
        """
        if not self.cancelled:
            return
        pending = dict(self.cancelled)
        self.cancelled.clear()
        await asyncio.wait(list(pending), timeout=self.halt_timeout)
        for task, node in pending.items():
            if task.done() and not task.cancelled() and task.exception() is not None:
                from costbt_dsl.api.user_errors import user_error

                raise user_error(node, task.exception()) from task.exception()  # type: ignore[arg-type]

    def close(self) -> None:
        """Cancel what still runs on the owned loop, let it clean up, close the loop.

        Inside another running loop the owned loop cannot run: its tasks are cancelled without
        waiting for their clean-up, and it is closed all the same.
        """
        loop = self._own
        if loop is None or loop.is_closed() or loop.is_running():
            return
        own = [task for task in self.tasks if task.get_loop() is loop]
        if running_loop() is None:
            for task in own:
                self.cancel(task)
            self.pump()
            loop.run_until_complete(loop.shutdown_asyncgens())
        else:
            for task in own:
                task.cancel()
        self.tasks.difference_update(own)
        loop.close()
