"""A tree execution server: other ROS nodes start, watch and cancel costbt trees (``costbt ros2 serve``).

::

    server = TreeServer.open([loaded], RunRequest(RunOptions(period=0.01)), node_name="costbt")
    server.wait()                 # serve until stop() (the command: until Ctrl-C or SIGTERM)
    server.stop("SIGINT")         # halt a running tree, abort its goal
    server.close()                # leave the DDS domain

It serves ``costbt_interfaces/action/ExecuteTree`` (like BehaviorTree.ROS2's TreeExecutionServer) on
``~/execute_tree``: ``/costbt/execute_tree`` for the node ``costbt`` in the root namespace. A goal
names a tree of the served documents (``target_tree``; empty: the first document's main tree) and
may carry a ``payload``: a JSON object puts each of its entries on the tree's root blackboard before
the first tick, any other non-empty text becomes the entry ``payload``.

* One tree at a time: a goal that arrives while one runs is rejected, as is a goal naming a tree
  the server does not have; the reason is said on the log (a rejected goal has no result).
* Each accepted goal builds a fresh tree (a fresh root blackboard) with the ros2 backend's leaves
  and node types (:func:`~costbt_backends.ros2.backend._build`), joined through the backend's
  :func:`~costbt_backends.ros2.backend.join` (the ExecuteTask client, the world reader, the cost
  model's world feed before every tick), and ticks it every ``period`` wall seconds (a tick that
  runs long is followed at once by the next) until it ends. The tree's own clock (its timers,
  ``Sleep``, ``Timeout``) is the link's: ``/clock`` under ``use_sim_time``, else the wall clock.
* Feedback (the tick, the running leaves' paths, one line for people) is published at most once
  per tick: on the first tick, when the running leaves change, and at least every
  ``feedback_interval`` seconds while the tree runs.
* SUCCESS ends the goal SUCCEEDED; FAILURE ends it ABORTED (as BehaviorTree.ROS2 does), the result
  saying FAILURE. A cancel halts the tree (every running node halted, each running ExecuteTask
  goal canceled and waited for, at most ``halt_bound`` s) and the goal ends CANCELED. A node that
  raises halts the tree and ends the goal ABORTED with the error in ``return_message``; so does
  :meth:`TreeServer.stop` (the command's Ctrl-C or SIGTERM).
* ``trace``: each goal's run is written as one JSONL trace (the format of ``costbt run --trace``).
  ``{n}`` in the path is replaced by the goal's number (1, 2, …) and ``{tree}`` by the tree's ID;
  without them each goal's trace replaces the previous one.

Problems with the served documents are diagnostics with the codes of :data:`CODES`.
"""

from __future__ import annotations

import json
import sys
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import IO, TYPE_CHECKING, Any, cast

from costbt_backends.ros2.action_common import GoalStatus
from costbt_backends.ros2.action_server import ActionServer, ServerGoalHandle
from costbt_backends.ros2.backend import (
    DEFAULT_DISCOVERY_GRACE,
    DEFAULT_WORLD_TIMEOUT,
    Ros2Link,
    _build,
    join,
    stop_goals,
)
from costbt_dsl.diagnostics import DiagnosticError, SourceSpan, error, render_concise
from costbt_dsl.runtime.blackboard import Blackboard
from costbt_dsl.runtime.node import NodeRuntimeError
from costbt_dsl.runtime.runner import RunObserver, halt_tree, root_tick, stop_after_error
from costbt_dsl.runtime.status import FAILURE, IDLE, RUNNING, SUCCESS, status_name

if TYPE_CHECKING:
    from costbt_backends.ros2.interfaces import ActionTypes
    from costbt_backends.ros2.node import Ros2Node
    from costbt_dsl.backend import RunRequest
    from costbt_dsl.loader import Loaded
    from costbt_dsl.runtime.trace import TraceFile

__all__ = [
    "ACTION_TYPE",
    "CODES",
    "DEFAULT_ACTION",
    "DEFAULT_FEEDBACK_INTERVAL",
    "ServedTree",
    "TraceTarget",
    "TreeServer",
    "action_name",
    "apply_payload",
    "served_trees",
]

CODES: dict[str, str] = {
    "ROS301": "two served documents define a tree with the same ID",
    "ROS302": "a served document has no tree",
    "ROS303": "the action's name is not a valid ROS name",
}

#: The action's type.
ACTION_TYPE = "costbt_interfaces/action/ExecuteTree"
#: The action's name, relative to the node: ``<namespace>/<node name>/execute_tree``.
DEFAULT_ACTION = "~/execute_tree"
#: Seconds between feedbacks while the running leaves stay the same.
DEFAULT_FEEDBACK_INTERVAL = 1.0
#: Seconds :meth:`TreeServer.stop` waits for the running goal to halt its tree and end.
STOP_BOUND = 10.0
#: Seconds the goal thread sleeps at most between checks for a cancel or a stop.
_POLL = 0.02
#: The ExecuteTask leaves: the start-up waits for their action server only when a document uses one.
_TASK_LEAVES = frozenset({"PickAndPlace", "MoveTo", "Pick", "Place"})


def _stderr(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


@dataclass(frozen=True)
class ServedTree:
    """A tree the server can run: its ID, and its document loaded with that tree as the main tree."""

    id: str
    loaded: Loaded


def served_trees(documents: Sequence[Loaded]) -> tuple[dict[str, ServedTree], str | None]:
    """Every tree of ``documents`` (their includes' too) by ID, and the ID an empty ``target_tree`` runs.

    The default is the first document's main tree. A tree defined in two documents is an error,
    unless it is one definition (a file both include).

    Raises:
        DiagnosticError: ROS301 for a clash (at the second definition), ROS302 for a document without trees.
    """
    trees: dict[str, ServedTree] = {}
    problems = []
    default: str | None = None
    for index, loaded in enumerate(documents):
        doc = loaded.document
        if doc is None:
            continue
        tree_map = doc.tree_map()
        if not tree_map:
            problems.append(error("ROS302", "the document has no tree to serve", doc.span))
        if index == 0:
            default = loaded.main_tree
        for tree_id, definition in tree_map.items():
            known = trees.get(tree_id)
            if known is not None:
                assert known.loaded.document is not None
                first = known.loaded.document.tree_map()[tree_id]
                if first.span != definition.span:
                    where = f"{first.span.path}:{first.span.line}"
                    problems.append(
                        error(
                            "ROS301",
                            f"tree '{tree_id}' is also defined at {where}; tree IDs must be unique",
                            definition.span,
                        )
                    )
                continue
            trees[tree_id] = ServedTree(tree_id, replace(loaded, main_tree=tree_id))
    if problems:
        raise DiagnosticError(problems)
    return trees, default


def action_name(node: Ros2Node, name: str = DEFAULT_ACTION) -> str:
    """``name`` as a ROS name of ``node`` (``~/execute_tree`` → ``<ns>/<node>/execute_tree``; ``resolve_name``)."""
    return node.resolve_name(name)


def apply_payload(bb: Blackboard, payload: str) -> list[str]:
    """Put ``payload`` on ``bb`` (the module docstring); returns the keys written.

    A JSON object's entries go on as their JSON values (text, numbers, booleans, lists, objects;
    ``null``: an empty entry); anything else non-empty is the text entry ``payload``.
    """
    if not payload.strip():
        return []
    try:
        value = json.loads(payload)
    except ValueError:
        value = None
    if not isinstance(value, dict):
        bb.set("payload", payload)
        return ["payload"]
    for key, entry in value.items():
        if entry is None:
            bb.declare(key)
        else:
            bb.set(key, entry)
    return list(value)


@dataclass(frozen=True)
class TraceTarget:
    """Where each goal's trace goes: ``path`` with ``{n}`` (the goal's number) and ``{tree}`` replaced.

    ``inputs`` are the served documents' files, which a trace must never overwrite.
    """

    path: str
    inputs: tuple[str, ...] = ()

    def path_for(self, number: int, tree_id: str) -> str:
        """The trace file of goal ``number`` running ``tree_id``."""
        return self.path.replace("{n}", str(number)).replace("{tree}", tree_id)

    def open(self, number: int, tree_id: str) -> TraceFile:
        """Open goal ``number``'s trace file (folders made).

        Raises:
            OSError: the folder cannot be made.
            TraceFileError: RUN002, RUN004 or RUN005 (:meth:`costbt_dsl.runtime.trace.TraceFile.open`).
        """
        import os

        from costbt_dsl.runtime.trace import TraceFile

        path = self.path_for(number, tree_id)
        folder = os.path.dirname(path)
        if folder:
            os.makedirs(folder, exist_ok=True)
        return TraceFile.open(path, self.inputs)


class _Stopped(Exception):
    """The goal's run ends early: a cancel, or the server stopping."""

    def __init__(self, canceled: bool, reason: str) -> None:
        super().__init__(reason)
        self.canceled = canceled
        self.reason = reason


class TreeServer:
    """Serves ExecuteTree for ``trees`` over ``link`` (see the module docstring). Use :meth:`open`.

    Args:
        link: the ros2 backend's connection (closed by :meth:`close`).
        trees: the servable trees by ID.
        default_tree: the tree an empty ``target_tree`` runs (None: such goals are rejected).
        request: the run request (its ``factory`` and ``extra`` as for the ros2 backend).
        period: wall seconds per root tick.
        tick_mode: ``once`` or ``exactly-once``.
        name: the action's name (relative names in the node's namespace, ``~/`` under the node).
        trace: where each goal's trace goes, or None.
        feedback_interval: seconds between feedbacks while the running leaves stay the same (0: every tick).
        say: receives one line per goal event (accepted, rejected, ended); default standard error.
    """

    def __init__(
        self,
        link: Ros2Link,
        trees: dict[str, ServedTree],
        default_tree: str | None,
        request: RunRequest,
        *,
        period: float,
        tick_mode: str = "once",
        name: str = DEFAULT_ACTION,
        trace: TraceTarget | None = None,
        feedback_interval: float = DEFAULT_FEEDBACK_INTERVAL,
        say: Callable[[str], None] = _stderr,
    ) -> None:
        """Create the action server on ``link``'s node."""
        self.link = link
        self.trees = trees
        self.default_tree = default_tree
        self.request = request
        self.period = period
        self.tick_mode = tick_mode
        self.trace = trace
        self.feedback_interval = feedback_interval
        self.say = say
        self.types: ActionTypes = link.node.types.action(ACTION_TYPE)
        self.name = action_name(link.node, name)
        self._lock = threading.Lock()
        self._busy = False
        self._goals = 0
        self._stop_reason: str | None = None
        self._stopped = threading.Event()
        self._closed = False
        self.server = ActionServer(link.node, self.name, self.types, self._execute, accept=self._accept)

    @classmethod
    def open(
        cls,
        documents: Sequence[Loaded],
        request: RunRequest,
        node_name: str = "costbt",
        **options: Any,
    ) -> TreeServer:
        """Join the domain as ``node_name`` (the backend's :func:`join`), settle, serve ``documents``' trees.

        The start-up waits, as ``costbt run`` does, for the world topics' first samples and (only
        when a document uses an ExecuteTask leaf) for the ExecuteTask server. ``options`` are the
        constructor's keyword arguments.

        Raises:
            DiagnosticError: ROS301/ROS302 (:func:`served_trees`), ROS303 (the action's name is not a
                ROS name), ``$ROS_DOMAIN_ID`` is invalid (ROS101),
                or the interface files cannot be read.
            KeyboardInterrupt: Ctrl-C or SIGTERM during the start-up waits, after leaving DDS.
        """
        trees, default = served_trees(documents)
        link = join(documents[0], request, node_name)
        try:
            tasks = {t.id for d in documents if d.document is not None for t in d.document.task_list()}
            link.world.tasks = tasks or None  # the world reader hears intentions about every served task
            if _uses_leaves(documents, _TASK_LEAVES):
                link.settle(request)
            else:  # only the world topics' first samples (Ros2Link.settle without the ExecuteTask server)
                extra = request.extra
                link.world.settle(
                    float(extra.get("discovery_grace", DEFAULT_DISCOVERY_GRACE)),  # type: ignore[arg-type]
                    float(extra.get("world_timeout", DEFAULT_WORLD_TIMEOUT)),  # type: ignore[arg-type]
                )
            try:
                return cls(link, trees, default, request, **options)
            except ValueError as exc:  # the name (--action, --node-name) is not a ROS name
                name = str(options.get("name", DEFAULT_ACTION))
                problem = error("ROS303", f"action name {name!r}: {exc}", SourceSpan("--action", 1, 1))
                raise DiagnosticError([problem]) from None
        except BaseException:
            link.node.close()
            raise

    # --- goals (the listener thread: quick) -----------------------------------------------------

    def _target(self, goal: Any) -> tuple[ServedTree | None, str]:
        """The tree a goal names, or None and why not."""
        wanted = str(goal.target_tree) or self.default_tree
        if wanted is None:
            return None, "no target_tree given and the first document has no main tree"
        tree = self.trees.get(wanted)
        if tree is None:
            known = ", ".join(sorted(self.trees)) or "none"
            return None, f"no tree '{wanted}' (trees: {known})"
        return tree, ""

    def _accept(self, goal: Any) -> bool:
        tree, why = self._target(goal)
        with self._lock:
            if tree is not None and self._stop_reason is not None:
                why = "the server is stopping"
            elif tree is not None and self._busy:
                why = "a tree is already running (one goal at a time; cancel it first)"
            elif tree is not None:
                self._busy = True
                self._goals += 1
                return True
        self.say(f"{self.name}: rejected a goal for '{goal.target_tree}': {why}")
        return False

    # --- a goal's run (its own thread) ----------------------------------------------------------

    def _execute(self, handle: ServerGoalHandle) -> None:
        with self._lock:
            number = self._goals
        try:
            tree, _why = self._target(handle.goal)
            assert tree is not None  # accepted: the tree exists
            _GoalRun(self, handle, tree, number).run()
        finally:
            self.release()

    def release(self) -> None:
        """The running goal is over: the next one may be accepted."""
        with self._lock:
            self._busy = False

    def result(self, status: int, message: str, ticks: int) -> Any:
        """An ExecuteTree result."""
        return self.link.node.types.message(self.types.result, status=status, return_message=message, ticks=ticks)

    @property
    def busy(self) -> bool:
        """Whether a goal is running."""
        with self._lock:
            return self._busy

    def stop_reason(self) -> str | None:
        """Why the server is stopping (:meth:`stop`), or None while it serves."""
        with self._lock:
            return self._stop_reason

    # --- life ------------------------------------------------------------------------------------

    def wait(self, timeout: float | None = None) -> bool:
        """Serve until :meth:`stop` (or ``timeout`` s); whether it was stopped. Signals interrupt the wait."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while not self._stopped.is_set():
            left = _POLL * 25 if deadline is None else min(_POLL * 25, deadline - time.monotonic())
            if left <= 0:
                break
            self._stopped.wait(left)
        return self._stopped.is_set()

    def stop(self, reason: str, timeout: float = STOP_BOUND) -> bool:
        """Refuse new goals; halt a running tree and end its goal ABORTED saying ``reason``.

        Waits up to ``timeout`` s for the goal to end; whether it did (or none ran).
        """
        with self._lock:
            if self._stop_reason is None:
                self._stop_reason = reason
        self._stopped.set()
        return self.server.join(timeout)

    def close(self) -> None:
        """Stop (if not yet), cancel whatever ExecuteTask goal is left, leave the DDS domain (idempotent)."""
        from costbt_backends.ros2.goal_tracker import cancel_all

        if self._closed:
            return
        self._closed = True
        self.stop("the server closed")
        services = self.link.services
        every_client = getattr(services, "cancel_all", None)  # every action client's goals, where it has that
        if callable(every_client):
            every_client(services.halt_bound)
        else:
            cancel_all(self.link.client, services.halt_bound)
        self.link.node.close()


class _GoalRun:
    """One accepted goal: build the tree, tick it, report, end the goal."""

    def __init__(self, server: TreeServer, handle: ServerGoalHandle, tree: ServedTree, number: int) -> None:
        self.server = server
        self.handle = handle
        self.served = tree
        self.number = number
        self.tag = f"goal {number} ({handle.goal_id.hex()[:8]}) '{tree.id}'"
        self.ticks = 0
        self.status = IDLE
        self._last_running: tuple[str, ...] | None = None
        self._last_feedback = 0.0

    def run(self) -> None:
        """Run the goal; the server is free again (and the trace closed) before the goal ends.

        A client that has the result may send its next goal at once: it must not be rejected as busy.
        """
        server = self.server
        trace = None
        try:
            if server.trace is not None:
                from costbt_dsl.runtime.trace import TraceFileError

                try:
                    trace = server.trace.open(self.number, self.served.id)
                except (OSError, TraceFileError) as exc:
                    reason = exc.message if isinstance(exc, TraceFileError) else f"cannot write the trace: {exc}"
                    outcome = (GoalStatus.ABORTED, reason)
                else:
                    outcome = self._run(trace)
            else:
                outcome = self._run(None)
        finally:
            if trace is not None:
                trace.close()
                if trace.error is not None:
                    server.say(f"{self.tag}: cannot write the trace {trace.path}: {trace.error}")
            server.release()
        self._end(*outcome)

    def _run(self, trace: TraceFile | None) -> tuple[GoalStatus, str]:
        from costbt_backends.ros2.leaves import SERVICE

        server, link = self.server, self.server.link
        observer: RunObserver | None = None
        if trace is not None:
            from costbt_dsl.runtime.trace import TraceWriter

            observer = TraceWriter(cast("IO[str]", trace), self.served.id, "ros2", server.tick_mode)
        root_bb = Blackboard()
        keys = apply_payload(root_bb, str(self.handle.goal.payload))
        try:
            build: Any = _build
            args = [self.served.loaded, link.services, SERVICE, root_bb, observer, server.request.factory]
            clock = getattr(link, "clock", None)  # /clock under use_sim_time, where the link has one
            tree = build(*args, clock) if clock is not None else build(*args)
        except DiagnosticError as exc:
            if observer is not None:  # the trace still ends with its `end` line
                observer.on_end(0, IDLE)
            return GoalStatus.ABORTED, "; ".join(render_concise(d) for d in exc.diagnostics)
        if observer is not None:
            tree.ctx.events = observer.on_event
        feed = link.feed(tree, root_bb, self.served.loaded, None, server.request)
        extra = f" (payload: {', '.join(keys)})" if keys else ""
        server.say(f"{self.tag}: started{extra}")
        try:
            return self._tick_until_done(tree, feed.update, observer)
        finally:
            stop_goals(tree, link.services.halt_bound)
            link.services.failures.summary()
            if observer is not None:
                observer.on_end(self.ticks, self.status)

    def _tick_until_done(
        self, tree: Any, before_tick: Callable[[], object], observer: RunObserver | None
    ) -> tuple[GoalStatus, str]:
        """Tick on the wall clock until the root ends, a cancel, a stop or an error; the goal's end."""
        server = self.server

        def world(_k: int) -> None:
            before_tick()

        start = time.monotonic()
        k = 0
        try:
            while True:
                self._check(tree, observer)
                k += 1
                status = root_tick(tree, k, lambda: tree.tick(server.tick_mode), observer, world)
                self.ticks, self.status = k, status
                if status == SUCCESS or status == FAILURE:
                    self._feedback(tree, k, force=True)
                    done = GoalStatus.SUCCEEDED if status == SUCCESS else GoalStatus.ABORTED
                    return done, f"{self.served.id}: {status_name(status)} after {k} tick(s)"
                self._feedback(tree, k)
                self._pause(start + k * server.period, tree, observer)
        except _Stopped as stop:
            return (GoalStatus.CANCELED if stop.canceled else GoalStatus.ABORTED), stop.reason
        except Exception as exc:  # a node raised: halt what runs, end the goal with the error
            err = exc if isinstance(exc, NodeRuntimeError) else NodeRuntimeError(f"{type(exc).__name__}: {exc}")
            node = err.node if isinstance(exc, NodeRuntimeError) else getattr(exc, "node", None)
            self.ticks = max(self.ticks, k)
            stop_after_error(tree, observer, err)
            who = f"node '{node.name}' ({node.id}) " if node is not None else ""
            return GoalStatus.ABORTED, f"{who}raised at tick {k}: {err.message}"

    def _pause(self, until: float, tree: Any, observer: RunObserver | None) -> None:
        """Wait for the next tick's time, checking for a cancel or a stop."""
        while True:
            self._check(tree, observer)
            left = until - time.monotonic()
            if left <= 0:
                return
            self.handle.cancel_requested.wait(min(left, _POLL))

    def _check(self, tree: Any, observer: RunObserver | None) -> None:
        """Raise :class:`_Stopped` (after halting the tree) on a cancel or a stop."""
        canceled = self.handle.cancel_requested.is_set()
        reason = self.server.stop_reason()
        if not canceled and reason is None:
            return
        halt_tree(tree, observer)
        if canceled:
            raise _Stopped(True, f"{self.served.id}: canceled at tick {self.ticks}; the tree was halted")
        raise _Stopped(False, f"{self.served.id}: {reason} at tick {self.ticks}; the tree was halted")

    def _feedback(self, tree: Any, k: int, force: bool = False) -> None:
        running = [n for n in tree.nodes if n.status == RUNNING and not n.children]
        paths = tuple(n.path for n in running)
        now = time.monotonic()
        due = force or paths != self._last_running or now - self._last_feedback >= self.server.feedback_interval
        if not due:
            return
        self._last_running, self._last_feedback = paths, now
        first = running[0] if running else None
        if first is None:
            message = f"tick {k}: {status_name(self.status)}"
        else:
            label = first.id if first.name in ("", first.id) else f"{first.name} ({first.id})"
            message = f"tick {k}: running {label}"
        types = self.server.link.node.types
        feedback = types.message(
            self.server.types.feedback,
            tick=k,
            running_node=first.path if first is not None else "",
            running_nodes=list(paths),
            message=message,
        )
        self.handle.publish_feedback(feedback)

    def _end(self, status: GoalStatus, message: str) -> None:
        server, handle = self.server, self.handle
        result = server.result(self.status, message, self.ticks)
        if status == GoalStatus.SUCCEEDED:
            handle.succeed(result)
        elif status == GoalStatus.CANCELED:
            handle.canceled(result)
        else:
            handle.abort(result)
        server.say(f"{self.tag}: {status.name}: {message}")


def _uses_leaves(documents: Sequence[Loaded], ids: frozenset[str]) -> bool:
    """Whether a tree of ``documents`` has a node whose ID is in ``ids``."""
    for loaded in documents:
        doc = loaded.document
        if doc is None:
            continue
        stack = [t.root for t in doc.tree_map().values() if t.root is not None]
        while stack:
            node = stack.pop()
            if node.id in ids:
                return True
            stack.extend(node.children)
    return False
