"""SIGINT and SIGTERM as one clean stop: the run halts its tree, writes ``halt_tree`` … ``end``, exits 128+N.

Python turns SIGINT into :class:`KeyboardInterrupt`; SIGTERM (systemd, ``docker stop``, ``kill``) would end
the process at once, leaving a robot's goal running and the trace without its last lines. Inside
:func:`stop_signals` both raise :class:`Interrupted` (a ``KeyboardInterrupt``, so code that already cleans
up after Ctrl-C cleans up after SIGTERM too) in the main thread. The run loop catches it, halts every
running node and records the signal in its outcome; the command exits with :func:`exit_code`.

While a stop is under way, further signals are held back (a halt that cancels a robot's goal is bounded by
the backend; a second Ctrl-C must not cut it short). The first one is kept for the exit code.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator
from types import FrameType

#: The signals that stop a run cleanly.
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Interrupted(KeyboardInterrupt):
    """A stop signal arrived; ``signum`` is which (``signal.SIGINT`` for a plain Ctrl-C)."""

    def __init__(self, signum: int = signal.SIGINT) -> None:
        super().__init__(int(signum))  # the args are the signal number: the exception pickles (worker processes)
        self.signum = int(signum)

    def __str__(self) -> str:
        return signal_name(self.signum)


def signal_name(signum: int) -> str:
    """``SIGINT``, ``SIGTERM``, … for ``signum``."""
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"


def signum_of(exc: BaseException) -> int:
    """The signal behind ``exc``: its own for :class:`Interrupted`, SIGINT for any other KeyboardInterrupt."""
    return exc.signum if isinstance(exc, Interrupted) else int(signal.SIGINT)


def exit_code(signum: int) -> int:
    """The shell's convention for a process stopped by ``signum``: 128 + N (130 for SIGINT, 143 for SIGTERM)."""
    return 128 + int(signum)


class SignalGate:
    """The installed handler: raises :class:`Interrupted`, or holds the signal back.

    ``holding`` (a count, see :func:`holding_signals`): signals are dropped, a clean stop is under way.
    ``deferring`` (see :meth:`defer`/:meth:`release`): a signal waits until :meth:`release`, so that a
    few statements (the run loop's "a root tick call begins") happen whole or not at all; two
    attribute writes, cheap enough for every tick.
    """

    def __init__(self) -> None:
        self.holding = 0
        self.deferring = 0  # nested defer()/release() pairs open
        self.deferred: int | None = None
        self.fired: int | None = None  # the first stop signal that arrived
        self.reported = False  # whoever said so on stderr sets this (one line per stop)

    def __call__(self, signum: int, frame: FrameType | None) -> None:
        if self.fired is None:
            self.fired = signum
        if self.holding:
            return
        if self.deferring:
            self.deferred = signum
            return
        raise Interrupted(signum)

    def defer(self) -> None:
        """Hold the next signal back until the matching :meth:`release`."""
        self.deferring += 1

    def release(self) -> None:
        """End :meth:`defer`; the outermost one raises the signal that arrived meanwhile, if one did."""
        self.deferring -= 1
        if not self.deferring and self.deferred is not None:
            signum, self.deferred = self.deferred, None
            raise Interrupted(signum)


@contextlib.contextmanager
def stop_signals() -> Iterator[SignalGate | None]:
    """Within the block, SIGINT and SIGTERM raise :class:`Interrupted` in the main thread; yields the gate.

    Outside the main thread nothing changes (yields None). Inside a block already open, its gate is
    reused. The previous handlers come back when the block ends.
    """
    if threading.current_thread() is not threading.main_thread():
        yield None
        return
    current = signal_gate()
    if current is not None:
        yield current
        return
    handler = SignalGate()
    previous = {sig: signal.signal(sig, handler) for sig in STOP_SIGNALS}
    try:
        yield handler
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


@contextlib.contextmanager
def holding_signals() -> Iterator[None]:
    """Within the block, stop signals do not interrupt (the clean stop itself runs here).

    A signal that arrives meanwhile is dropped: the stop is already happening. Does nothing outside
    :func:`stop_signals`.
    """
    handler = signal_gate()
    if handler is None:
        yield
        return
    handler.holding += 1
    try:
        yield
    finally:
        handler.holding -= 1


def signal_gate() -> SignalGate | None:
    """The gate :func:`stop_signals` installed, when this is the main thread inside it; else None."""
    if threading.current_thread() is not threading.main_thread():
        return None
    installed = signal.getsignal(signal.SIGINT)
    return installed if isinstance(installed, SignalGate) else None
