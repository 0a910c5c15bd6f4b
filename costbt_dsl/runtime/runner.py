"""The run loop every backend shares: N root tick calls (or until done), time, events, safe stop.

Per root tick call ``k`` (1-based): the clock advances by the period (from the second call on),
the run observer hears ``on_tick``, due timers fire, the backend's ``before_tick`` hook runs
(script events, world updates), the root is ticked in the tick mode, then ``on_root``, the
``after_tick`` hook and ``on_blackboard``. A node that raises stops the run safely: the error is
reported, every running node is halted (``halt_tree``), the blackboard is reported, and the
outcome carries the error (exit code 4 at the command line). A stop signal (Ctrl-C, SIGTERM; see
:mod:`costbt_dsl.runtime.interrupt`) stops it the same way: every running node is halted
(``halt_tree``), ``end`` is written, and the outcome names the signal (exit 130 or 143).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from costbt_dsl.runtime.clock import VirtualClock
from costbt_dsl.runtime.engine import Tree
from costbt_dsl.runtime.interrupt import holding_signals, signal_gate, signum_of
from costbt_dsl.runtime.node import NodeRuntimeError, RuntimeNode
from costbt_dsl.runtime.status import FAILURE, IDLE, RUNNING, SUCCESS

#: Root tick calls made when neither a tick count nor --until-done limits a run that never ends.
SAFETY_TICKS = 100_000
#: The most root tick calls a run may be asked for (``--ticks``, a dry-run script's ``ticks:``).
MAX_TICKS = 1_000_000


@dataclass(frozen=True)
class RunOptions:
    """How to run: ``ticks`` root tick calls (None: until done), ``until_done``, tick mode, period (s)."""

    ticks: int | None = None
    until_done: bool = False
    tick_mode: str = "once"
    period: float = 0.01


@dataclass
class RunOutcome:
    """How a run ended: the last root status, how many root tick calls, the error if a node raised,
    the signal that stopped it (``interrupted``: ``signal.SIGINT``/``SIGTERM``, else None)."""

    status: int = IDLE
    ticks: int = 0
    error: NodeRuntimeError | None = None
    error_node: RuntimeNode | None = None
    truncated: bool = False
    interrupted: int | None = None


class RunObserver:
    """Run-level events (the trace writer subclasses this). Default: ignore everything."""

    def on_tick(self, tick: int, time: float) -> None:
        """A root tick call begins."""

    def on_root(self, status: int) -> None:
        """A root tick call ended with ``status``."""

    def on_halt_tree(self) -> None:
        """The whole tree is about to be halted."""

    def on_blackboard(self, tree: Tree) -> None:
        """After each root tick call (and after a halt_tree)."""

    def on_error(self, error: NodeRuntimeError, node: RuntimeNode | None) -> None:
        """A node raised."""

    def on_end(self, ticks: int, status: int) -> None:
        """The run is over."""

    def on_event(self, event: str, **fields: object) -> None:
        """Another event inside the current tick (``costs``, ``plan``, ``task``)."""


Hook = Callable[[int], None]


def halt_tree(tree: Tree, observer: RunObserver | None) -> None:
    """Halt the whole tree, reporting it (``halt_tree`` then ``blackboard``)."""
    if observer is not None:
        observer.on_halt_tree()
    try:
        tree.halt_tree()
    finally:  # a halt that raised has still halted every other node (Tree.halt_tree)
        if observer is not None:
            observer.on_blackboard(tree)


def run(
    tree: Tree,
    options: RunOptions,
    observer: RunObserver | None = None,
    before_tick: Hook | None = None,
    after_tick: Hook | None = None,
) -> RunOutcome:
    """Run ``tree`` as ``options`` say; never raises for a node's error (see the module docstring)."""
    clock = tree.clock
    limit = options.ticks if options.ticks is not None else SAFETY_TICKS
    until_done = options.until_done or options.ticks is None
    outcome = RunOutcome()
    mode = options.tick_mode
    tick = tree.tick_once if mode == "once" else tree.tick_exactly_once
    advance = clock.advance if isinstance(clock, VirtualClock) else None
    period = options.period
    if observer is not None:
        tree.ctx.events = observer.on_event
    gate = signal_gate()  # a stop signal waits while a root tick call begins: `ticks` and the trace agree
    k = 0
    try:
        while k < limit:
            if advance is not None and k:
                advance(period)
            if gate is not None:
                gate.defer()
                try:
                    k += 1
                    outcome.ticks = k
                    if observer is not None:
                        observer.on_tick(k, clock.now())
                finally:  # (an observer that raises must not leave signals deferred for good)
                    gate.release()
            else:
                k += 1
                outcome.ticks = k
                if observer is not None:
                    observer.on_tick(k, clock.now())
            st = root_tick(tree, k, tick, None, before_tick, observer)
            outcome.status = st
            if after_tick is not None:
                after_tick(k)
            if until_done and (st == SUCCESS or st == FAILURE):
                break
        else:
            outcome.truncated = options.ticks is None
    except NodeRuntimeError as exc:
        with holding_signals():  # the halt after an error runs whole, as after a signal
            _stop_on_error(tree, observer, outcome, exc, exc.node, k)
    except KeyboardInterrupt as exc:  # Ctrl-C or SIGTERM (costbt_dsl.runtime.interrupt): stop cleanly
        outcome.interrupted = signum_of(exc)
        with holding_signals():
            _stop_on_signal(tree, observer, outcome)
    except Exception as exc:  # a backend leaf or script raised something else
        err = NodeRuntimeError(f"{type(exc).__name__}: {exc}", getattr(exc, "node", None))
        with holding_signals():
            _stop_on_error(tree, observer, outcome, err, err.node, k)
    with holding_signals():
        if outcome.error is None and outcome.interrupted is None and tree.root.status == RUNNING:
            _stop_at_end(tree, observer, outcome)
        if observer is not None:
            observer.on_end(outcome.ticks, outcome.status)
        driver = tree.ctx.async_driver
        if driver is not None:  # the run is over: cancel what async actions still run, close their loop
            driver.close()
    return outcome


def _stop_on_signal(tree: Tree, observer: RunObserver | None, outcome: RunOutcome) -> None:
    """Halt every running node after a stop signal (``end`` keeps the last root status).

    A halt that raises does not keep the others running (:meth:`Tree.halt_tree`); its error is kept
    in the outcome, after the signal.
    """
    try:
        halt_tree(tree, observer)
    except NodeRuntimeError as exc:
        outcome.error, outcome.error_node = exc, exc.node
    except Exception as exc:  # a backend leaf's halt raised something else
        outcome.error = NodeRuntimeError(f"{type(exc).__name__}: {exc}", getattr(exc, "node", None))
        outcome.error_node = outcome.error.node


def _stop_at_end(tree: Tree, observer: RunObserver | None, outcome: RunOutcome) -> None:
    """The run is over (its tick count, the safety limit) with the tree still RUNNING: halt it, as a
    shutdown does, so nothing is left running (a robot's goal is canceled). A halt that raises is
    reported like a node's error (exit 4)."""
    try:
        halt_tree(tree, observer)
    except NodeRuntimeError as exc:
        _stop_on_error(tree, observer, outcome, exc, exc.node, outcome.ticks)
    except Exception as exc:  # a backend leaf's halt raised something else
        err = NodeRuntimeError(f"{type(exc).__name__}: {exc}", getattr(exc, "node", None))
        _stop_on_error(tree, observer, outcome, err, err.node, outcome.ticks)


def root_tick(
    tree: Tree,
    k: int,
    tick: Callable[[], int],
    observer: RunObserver | None = None,
    before_tick: Hook | None = None,
    announced: RunObserver | None = None,
) -> int:
    """Root tick call ``k``: report it, let async actions run, fire due timers, ``before_tick(k)``, the
    pre-tick hooks (the cost model), ``tick()``, then report the root's status and the blackboard. Returns the status.

    The one definition of a root tick call, for :func:`run` and for backends that step a tree
    themselves (the sim and ros2 sessions). Raises what a node raises (see :func:`stop_after_error`).
    ``announced``: the observer already told the call began (``on_tick``); it hears the rest.
    """
    clock = tree.clock
    if observer is not None:
        observer.on_tick(k, clock.now())
    else:
        observer = announced
    driver = tree.ctx.async_driver
    if driver is not None:  # the tree's asyncio actions run what is ready (costbt_dsl.api.asyncio_driver)
        driver.pump()
    if clock.timers:  # the timer heap: fire_due() is only called when something is pending
        clock.fire_due()
    if before_tick is not None:
        before_tick(k)
    for hook in tree.pre_tick:
        hook()
    st = tick()
    if observer is not None:
        observer.on_root(st)
        observer.on_blackboard(tree)
    return st


def stop_after_error(
    tree: Tree,
    observer: RunObserver | None,
    exc: NodeRuntimeError,
    halt: Callable[[], object] | None = None,
) -> None:
    """Report ``exc`` and halt every running node (``halt()``, default :func:`halt_tree`).

    A halt that fails itself must not hide the first error: the nodes are then set IDLE.
    """
    if observer is not None:
        observer.on_error(exc, exc.node)
    try:
        if halt is not None:
            halt()
        else:
            halt_tree(tree, observer)
    except Exception:  # a halt callback failing must not hide the first error
        for n in tree.nodes:
            n.status = IDLE


def _stop_on_error(
    tree: Tree,
    observer: RunObserver | None,
    outcome: RunOutcome,
    exc: NodeRuntimeError,
    node: RuntimeNode | None,
    k: int,
) -> None:
    outcome.error = exc
    outcome.error_node = node
    outcome.ticks = k
    stop_after_error(tree, observer, exc)
