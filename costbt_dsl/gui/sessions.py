"""Opening a live session for ``costbt serve`` by backend name.

The server only knows :class:`~costbt_dsl.gui.session_protocol.LiveSession`; this module turns a
backend name, a loaded document and the command's options into one. ``sim`` is served by
:mod:`costbt_dsl.gui.sim_live`, ``ros2`` by :mod:`costbt_dsl.gui.ros2_live`; a backend without a live session yet raises
:class:`SessionUnavailable` with a sentence saying so.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from costbt_dsl.backend import Backend, RunRequest
from costbt_dsl.gui.events import TraceFanout
from costbt_dsl.gui.session_protocol import LiveSession
from costbt_dsl.runtime.runner import RunOptions

if TYPE_CHECKING:
    from costbt_dsl.loader import Loaded

__all__ = ["SessionOptions", "SessionUnavailable", "open_session"]


class SessionUnavailable(RuntimeError):
    """The backend cannot be driven live by ``costbt serve`` (yet); the message says why."""


@dataclass(frozen=True)
class SessionOptions:
    """What ``costbt serve`` was asked for.

    Attributes:
        scenario: the sim scenario file, or None for the backend's defaults.
        seed: the random seed (None: the scenario's).
        speed: backend seconds per wall second.
        allow_unknown: accept node IDs without a model.
        tick_mode: ``once`` or ``exactly-once`` (None: the scenario's, else ``once``).
        factory: the node types of the run (:func:`costbt_dsl.backend.backend_factory`); None: the backend's.
    """

    scenario: str | None = None
    seed: int | None = None
    speed: float = 1.0
    allow_unknown: bool = False
    tick_mode: str | None = None
    factory: Any = None

    def request(self) -> RunRequest:
        """The backend's run request for these options."""
        return RunRequest(
            options=RunOptions(tick_mode=self.tick_mode or "once"),
            scenario=self.scenario,
            seed=self.seed or 0,
            allow_unknown=self.allow_unknown,
            tick_mode_given=self.tick_mode is not None,
            extra={"seed_given": self.seed is not None},
            factory=self.factory,
        )

    def leaf_names(self, backend: Backend) -> set[str]:
        """Leaf types the backend implements without a node model. Raises DiagnosticError."""
        return backend.leaf_names(self.request())


def open_session(backend: str, loaded: Loaded, options: SessionOptions, fanout: TraceFanout) -> LiveSession:
    """A live session of ``loaded``'s main tree on ``backend``, its trace written into ``fanout``.

    Raises:
        SessionUnavailable: the backend has no live session.
        DiagnosticError: the scenario or the document is invalid (located).
    """
    if backend == "sim":
        from costbt_dsl.gui.sim_live import open_sim_session

        return open_sim_session(loaded, options, fanout)
    if backend == "ros2":
        from costbt_dsl.gui.ros2_live import open_ros2_session

        return open_ros2_session(loaded, options, fanout)
    raise SessionUnavailable(f"backend '{backend}' has no live session for costbt serve; use --backend sim or ros2")
