"""What ``costbt serve`` needs from a running session of a backend.

A *live session* owns a built tree and its world (the simulated cell, or the robot's topics),
ticks it on a thread of its own at the backend's pace, and accepts the worker's intentions from
other threads. Its trace goes to the :class:`~costbt_dsl.gui.events.TraceFanout` the server
gave it when it was opened; everything the page shows is folded from that trace, so the
protocol itself stays small.

Intentions are *queued*: :meth:`LiveSession.claim`, :meth:`LiveSession.release` and
:meth:`LiveSession.set_present` return at once and take effect at the start of the next root
tick, where the backend records them exactly as it records a scripted intention (a ``task``
event with ``phase: claim`` for a claim, ``abandon`` for a release).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

__all__ = ["IntentionError", "LiveSession", "SessionInfo"]


@dataclass(frozen=True)
class SessionInfo:
    """Fixed facts about a session, known before its first tick.

    Attributes:
        tree: the main tree's ID.
        backend: the backend's name.
        tasks: the document's task ids, in document order.
        workers: the ids of the workers who may claim tasks and whose presence can be switched.
        period: seconds of the backend's clock per root tick.
        presence_settable: whether the page may switch a worker's presence (on ros2 it comes from
            the robot's sensors, ``/costbt/human/present``, and the switch is read-only).
        releasable: whether a worker may give a claimed task back from the page.
    """

    tree: str
    backend: str
    tasks: tuple[str, ...]
    workers: tuple[str, ...]
    period: float
    presence_settable: bool = True
    releasable: bool = True


class IntentionError(ValueError):
    """The session refused an intention (an unknown worker or task, a claim it cannot take)."""


@runtime_checkable
class LiveSession(Protocol):
    """A running tree that takes the worker's intentions (see the module docstring)."""

    @property
    def info(self) -> SessionInfo:
        """Fixed facts about the session."""
        ...

    def start(self) -> None:
        """Start ticking on the session's own thread (its ``start`` trace event is already written)."""
        ...

    def step(self) -> bool:
        """One root tick on the caller's thread (only while not started); False when the run is over."""
        ...

    def claim(self, worker: str, task: str) -> None:
        """Queue ``worker``'s claim of ``task``. Raises IntentionError for an unknown worker or task."""
        ...

    def release(self, worker: str, task: str) -> None:
        """Queue ``worker`` giving ``task`` back. Raises IntentionError for an unknown id or when not supported."""
        ...

    def set_present(self, worker: str, present: bool) -> None:
        """Queue a change of ``worker``'s presence. Raises IntentionError for an unknown worker."""
        ...

    def stop(self) -> None:
        """Stop ticking, halt the tree (``halt_tree`` in the trace), write ``end``; idempotent, joins the thread.

        A started session does this by itself, on its own thread, when the run ends (the root
        finished, a node raised, the scenario's duration is over), so ``end`` is written then.
        """
        ...

    @property
    def running(self) -> bool:
        """True while the session's thread ticks the tree."""
        ...

    @property
    def ended_by_itself(self) -> bool:
        """True when the run ended on its own (the root finished, a node raised, the duration), not by ``stop``."""
        ...


def require_known(kind: str, value: str, known: Sequence[str]) -> None:
    """Raise IntentionError unless ``value`` is one of ``known`` (``kind`` names it in the message)."""
    if value not in known:
        raise IntentionError(f"unknown {kind} {value!r} (known: {', '.join(known) or 'none'})")
