"""The live session of the ``ros2`` backend: a :class:`~costbt_backends.ros2.session.Ros2Session` behind the protocol.

The tree ticks on the wall clock with the ros2 backend's leaves and world reader, every
``period`` seconds (the scenario's when ``--scenario`` is given, else :data:`DEFAULT_PERIOD`),
on a :class:`~costbt_dsl.gui.ticker.Ticker` thread (``--speed`` does not apply: the robot keeps
its own time).

- A claim from the page is *published* as a ``HumanIntention`` ``CLAIM`` on
  ``/costbt/human/intention`` and recorded in the backend's world reader as if heard; the next
  tick writes the ``task`` claim event and the tree's ``task_claims`` follow (so does the robot
  process, which hands page claims to its simulated worker). Giving a claim back publishes a
  ``RELEASE`` the same way (the robot process's worker gives the task back: ``abandon``).
- Presence comes from the robot's sensors (``/costbt/human/present``): :meth:`set_present` is
  refused with :class:`~costbt_dsl.gui.session_protocol.IntentionError`, as publishing on the
  sensor's topic would race the sensor itself.
- The workers who may claim are the scenario's (the same file the robot process runs), else
  :data:`DEFAULT_WORKERS`: a ROS 2 cell does not announce its workers.
- Stopping halts the tree between two ticks (each running goal is canceled and its
  acknowledgement awaited), cancels whatever goal the client still has, writes ``end`` and leaves
  the DDS domain.
"""

from __future__ import annotations

import threading
from dataclasses import replace
from typing import TYPE_CHECKING

from costbt_backends.ros2.backend import run_options
from costbt_backends.ros2.session import Ros2Session
from costbt_dsl.backend import RunRequest
from costbt_dsl.gui.events import TraceFanout
from costbt_dsl.gui.session_protocol import IntentionError, SessionInfo, require_known
from costbt_dsl.gui.sessions import SessionOptions
from costbt_dsl.gui.ticked_session import TickedSession
from costbt_dsl.runtime.runner import RunOptions
from costbt_dsl.runtime.trace import TraceWriter

if TYPE_CHECKING:
    from costbt_dsl.loader import Loaded

__all__ = [
    "DEFAULT_PERIOD",
    "DEFAULT_WORKERS",
    "PRESENCE_READ_ONLY",
    "Ros2LiveSession",
    "open_ros2_session",
]

#: Wall seconds per root tick without a scenario.
DEFAULT_PERIOD = 0.1
#: The workers who may claim without a scenario naming them.
DEFAULT_WORKERS = ("worker",)
#: Why the page cannot switch presence on ros2.
PRESENCE_READ_ONLY = "on ros2 presence comes from the robot's sensors (/costbt/human/present)"


def open_ros2_session(loaded: Loaded, options: SessionOptions, fanout: TraceFanout) -> Ros2LiveSession:
    """Join the robot's DDS domain (``$ROS_DOMAIN_ID``) and build the tree; the trace goes into ``fanout``.

    Raises:
        DiagnosticError: ``$ROS_DOMAIN_ID`` or the scenario is invalid (located), or the document
            cannot be built.
    """
    workers: tuple[str, ...] = DEFAULT_WORKERS
    if options.scenario is not None:
        from costbt_backends.sim.scenario import load_scenario

        workers = tuple(w.id for w in load_scenario(options.scenario).workers) or DEFAULT_WORKERS
    asked = RunRequest(
        options=RunOptions(tick_mode=options.tick_mode or "once", period=DEFAULT_PERIOD),
        scenario=options.scenario,
        allow_unknown=options.allow_unknown,
        tick_mode_given=options.tick_mode is not None,
    )
    run_opts = run_options(asked)  # the scenario's period and tick mode, as costbt run --backend ros2 takes them
    request = replace(asked, options=run_opts)
    tick_mode, period = run_opts.tick_mode, run_opts.period
    tree_name = loaded.main_tree or ""
    writer = TraceWriter(fanout, tree_name, "ros2", tick_mode)  # type: ignore[arg-type]
    ros = Ros2Session.open(loaded, request, observer=writer)
    tasks = tuple(t.id for t in loaded.document.task_list()) if loaded.document is not None else ()
    info = SessionInfo(
        tree=tree_name,
        backend="ros2",
        tasks=tasks,
        workers=workers,
        period=period,
        presence_settable=False,
    )
    return Ros2LiveSession(ros, writer, info)


class Ros2LiveSession(TickedSession):
    """A :class:`~costbt_dsl.gui.session_protocol.LiveSession` over a :class:`Ros2Session`.

    Args:
        ros: the ros2 run (its node is closed by :meth:`stop`).
        writer: the trace writer the run reports to (its ``start`` line is written).
        info: tree, tasks, workers and period.
    """

    def __init__(self, ros: Ros2Session, writer: TraceWriter, info: SessionInfo) -> None:
        self.ros = ros
        super().__init__(writer, info, 1.0, "costbt-ros2")

    def claim(self, worker: str, task: str) -> None:
        """Publish ``worker``'s claim of ``task`` (the tree sees it at the next tick)."""
        self.require_claimable(worker, task)
        self.ros.publish_claim(worker, task)

    def release(self, worker: str, task: str) -> None:
        """Publish ``worker`` giving ``task`` back (``RELEASE``; the tree sees it at the next tick)."""
        self.require_claimable(worker, task)
        self.ros.publish_release(worker, task)

    def set_present(self, worker: str, present: bool) -> None:
        """Refused: presence comes from the robot's sensors (see the module docstring)."""
        require_known("worker", worker, self._info.workers)
        raise IntentionError(PRESENCE_READ_ONLY)

    def _run_finished(self) -> bool:
        return self.ros.finished

    def _run_step(self) -> None:
        self.ros.step()

    def _finish(self, tick_lock: threading.Lock) -> None:
        """Halt the tree and cancel its goals (unless a node raised: halted then), write ``end``, leave DDS."""
        try:
            with tick_lock:
                try:
                    if self.ros.error is None:
                        self.ros.halt()
                finally:  # the trace ends even if the halt failed
                    self.writer.on_end(self.ros.ticks, self.ros.status)
        finally:
            self.ros.close()
