"""A run trace (SPEC.md §7, JSON Lines version 1) read into a typed model for plots and metrics.

:func:`read_trace` reads a file, :func:`parse_trace` any iterable of lines (an in-memory trace of
a sweep run). Both return a :class:`Trace` or raise :class:`~costbt_dsl.diagnostics.DiagnosticError`
with one located diagnostic (``TRACE00x``) per problem found: the trace cannot be read, a line is
not a JSON object, an event lacks a field or has one of the wrong type, the first line is not a
``start`` event of version 1. Events this model does not use (``leaf``, ``status``, ``halt`` …)
are only checked for being JSON objects with an ``event`` field.

What the model keeps, all in trace order:

* :attr:`Trace.costs`: one :class:`CostSample` per ``costs`` event: the weights, C_i per task and the
  four **normalized, unweighted** terms per task (``terms[term][task]``), as the engine writes them.
* :attr:`Trace.plans`: each ``plan`` event (a cost-ordered node's plan changed).
* :attr:`Trace.tasks`: each ``task`` event (an agent claims, starts, finishes or abandons a task).
* :attr:`Trace.agents`: each ``agent`` event (the sim backend's position and carried object of an
  agent, emitted when either changed and for every agent at tick 1).
* :attr:`Trace.world`: the world state of each ``blackboard`` event (robot and worker positions,
  whether the worker is present, claims, done tasks).

Derived views (:meth:`Trace.detections`, :meth:`Trace.paths`, :meth:`Trace.task_events`) fill gaps
in traces from backends that emit fewer events: the dry-run backend writes no ``task`` or ``agent``
events, so paths then come from the blackboard's ``robot_position``/``human_position`` and the
worker's claims and finished tasks from ``task_claims``/``tasks_done``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from costbt_dsl.diagnostics import Diagnostic, DiagnosticError, SourceSpan, error
from costbt_dsl.frontends.json_depth import JsonLimit, loads_located
from costbt_dsl.frontends.text_input import read_regular_text

__all__ = [
    "CODES",
    "MAX_TRACE_NUMBER",
    "MAX_TRACE_TIME",
    "PHASES",
    "ROBOT",
    "AgentSample",
    "CostSample",
    "PlanChange",
    "TaskEvent",
    "Trace",
    "WorkInterval",
    "WorldSample",
    "parse_trace",
    "read_trace",
]

#: The largest magnitude of a cost, weight, term or coordinate read from a trace. costbt's own runs
#: stay far below it (weights ≤ 1e6, normalized terms ≤ 1, positions ≤ 1e6 m); beyond it a plot's
#: arithmetic overflows (a singular matrix, axis limits of inf).
MAX_TRACE_NUMBER = 1.0e12
#: The latest ``time`` (seconds) and the largest ``tick`` read from a trace; both are ≥ 0.
MAX_TRACE_TIME = 1.0e12
#: The texts the trace writer puts for a float that is not finite (SPEC.md §7): read as a missing value.
NON_FINITE_TEXTS = frozenset({"nan", "inf", "-inf"})

CODES: dict[str, str] = {
    "TRACE001": "the trace file cannot be read",
    "TRACE002": "a trace line is not a JSON object with an 'event' field",
    "TRACE003": "an event lacks a field it must have, or a field has the wrong type",
    "TRACE004": "the trace does not begin with a 'start' event of version 1",
    "TRACE005": "the trace is empty",
}

#: The id the robot has in ``task`` and ``agent`` events; every other agent is a worker.
ROBOT = "robot"
#: The phases of a ``task`` event.
PHASES: tuple[str, ...] = ("claim", "start", "done", "abandon")
TRACE_VERSION = 1

Position = tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class CostSample:
    """One ``costs`` event: the cost model evaluated before root tick ``tick``.

    Attributes:
        tick: the root tick (1-based).
        time: the backend's clock, seconds.
        weights: ``eta``, ``rho``, ``xi``, ``upsilon``.
        costs: task id → C_i (tasks not yet done only).
        terms: term (``H``, ``R``, ``E``, ``T``) → task id → normalized, unweighted value.
    """

    tick: int
    time: float
    weights: Mapping[str, float]
    costs: Mapping[str, float]
    terms: Mapping[str, Mapping[str, float]]


@dataclass(frozen=True, slots=True)
class PlanChange:
    """One ``plan`` event: the order in which a cost-ordered node means to do its tasks."""

    tick: int
    time: float
    node: str
    path: str
    order: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class TaskEvent:
    """One ``task`` event: ``agent`` claims, starts, finishes (``done``) or abandons ``task``.

    ``derived`` is True for events inferred from the blackboard (see :meth:`Trace.task_events`).
    """

    tick: int
    time: float
    task: str
    agent: str
    phase: str
    derived: bool = False


@dataclass(frozen=True, slots=True)
class AgentSample:
    """One ``agent`` event: where an agent is and which task's object it carries (None: nothing)."""

    tick: int
    time: float
    agent: str
    position: Position
    carrying: str | None


@dataclass(frozen=True, slots=True)
class WorldSample:
    """The world state in one ``blackboard`` event (missing or malformed entries are None/empty).

    ``human_landmarks`` is the raw blackboard value (None when absent); metrics parse it.
    """

    tick: int
    time: float
    robot_position: Position | None
    human_position: Position | None
    human_present: bool | None
    task_claims: Mapping[str, str]
    tasks_done: tuple[str, ...]
    human_landmarks: object = None


@dataclass(frozen=True, slots=True)
class WorkInterval:
    """An agent working on a task: from its ``start`` (else its ``claim``) to ``done``/``abandon``.

    Attributes:
        agent: who.
        task: which task.
        claimed: when the agent claimed it (None: no claim event).
        start: when the work began (the start, else the claim).
        end: when it was finished or abandoned; None while still running at the end of the trace.
        outcome: ``done``, ``abandon`` or ``running``.
    """

    agent: str
    task: str
    claimed: float | None
    start: float
    end: float | None
    outcome: str


@dataclass(frozen=True)
class Trace:
    """A parsed trace. See the module docstring for what each list holds."""

    path: str
    tree: str
    backend: str
    costs: tuple[CostSample, ...] = ()
    plans: tuple[PlanChange, ...] = ()
    tasks: tuple[TaskEvent, ...] = ()
    agents: tuple[AgentSample, ...] = ()
    world: tuple[WorldSample, ...] = ()
    end_time: float = 0.0
    ticks: int = 0
    status: str | None = None
    task_ids: tuple[str, ...] = field(default=())

    def detections(self) -> list[float]:
        """The times the worker is detected: ``human_present`` goes from false (or unset) to true."""
        out: list[float] = []
        before = False
        for w in self.world:
            now = bool(w.human_present)
            if now and not before:
                out.append(w.time)
            before = now
        return out

    def presence_start(self) -> float | None:
        """The first time the worker is present, or None when the trace never says so."""
        for w in self.world:
            if w.human_present:
                return w.time
        return None

    def task_events(self) -> tuple[TaskEvent, ...]:
        """The ``task`` events; when the trace has none, claims and finished tasks from the blackboard.

        A task that appears in ``task_claims`` under an agent gives that agent a derived ``claim``
        (also taken as the ``start``); when it then appears in ``tasks_done`` the claiming agent gets
        a ``done``; a claim that disappears without the task being done is an ``abandon``.
        """
        if self.tasks:
            return self.tasks
        out: list[TaskEvent] = []
        claims: dict[str, str] = {}
        done: set[str] = set()
        for w in self.world:
            for task in w.tasks_done:
                if task not in done:
                    done.add(task)
                    agent = claims.pop(task, None)
                    if agent is not None:
                        out.append(TaskEvent(w.tick, w.time, task, agent, "done", True))
            for task, agent in sorted(claims.items()):
                if w.task_claims.get(task) != agent and task not in done:
                    out.append(TaskEvent(w.tick, w.time, task, agent, "abandon", True))
                    del claims[task]
            for task, agent in w.task_claims.items():
                if task not in done and claims.get(task) != agent:
                    claims[task] = agent
                    out.append(TaskEvent(w.tick, w.time, task, agent, "claim", True))
                    out.append(TaskEvent(w.tick, w.time, task, agent, "start", True))
        return tuple(out)

    def intervals(self) -> list[WorkInterval]:
        """Who worked on which task when, from :meth:`task_events`, in order of the work's beginning."""
        open_: dict[tuple[str, str], tuple[float | None, float | None]] = {}
        out: list[WorkInterval] = []
        for e in self.task_events():
            key = (e.agent, e.task)
            claimed, started = open_.get(key, (None, None))
            if e.phase == "claim":
                open_[key] = (e.time if claimed is None else claimed, started)
            elif e.phase == "start":
                open_[key] = (claimed, e.time if started is None else started)
            elif key in open_:
                del open_[key]
                begin = started if started is not None else claimed
                out.append(
                    WorkInterval(e.agent, e.task, claimed, begin if begin is not None else e.time, e.time, e.phase)
                )
            elif e.phase == "done":  # done without start or claim: an instant
                out.append(WorkInterval(e.agent, e.task, None, e.time, e.time, "done"))
        for (agent, task), (claimed, started) in open_.items():
            begin = started if started is not None else claimed
            if begin is not None:
                out.append(WorkInterval(agent, task, claimed, begin, None, "running"))
        out.sort(key=lambda w: (w.start, w.agent, w.task))
        return out

    def agent_ids(self) -> list[str]:
        """Every agent the trace mentions, the robot first, then the workers in order of appearance."""
        seen: dict[str, None] = {ROBOT: None}
        for a in self.agents:
            seen.setdefault(a.agent, None)
        for t in self.task_events():
            seen.setdefault(t.agent, None)
        if not self.agents and any(w.human_position is not None for w in self.world):
            seen.setdefault("human", None)
        return list(seen)

    def paths(self) -> dict[str, list[tuple[float, Position]]]:
        """Each agent's positions over time: from ``agent`` events, else from the blackboard.

        Without ``agent`` events the robot's path is ``robot_position`` and the worker's (id
        ``human``) is ``human_position`` while ``human_present`` is not false. Consecutive equal
        positions are kept once.
        """
        out: dict[str, list[tuple[float, Position]]] = {}
        if self.agents:
            for a in self.agents:
                _append_point(out.setdefault(a.agent, []), a.time, a.position)
            return out
        for w in self.world:
            if w.robot_position is not None:
                _append_point(out.setdefault(ROBOT, []), w.time, w.robot_position)
            if w.human_position is not None and w.human_present is not False:
                _append_point(out.setdefault("human", []), w.time, w.human_position)
        return out

    def task_positions(self) -> dict[str, Position]:
        """Where each task's object was first picked up (an agent starts carrying it), from ``agent`` events."""
        out: dict[str, Position] = {}
        carrying: dict[str, str | None] = {}
        for a in self.agents:
            if a.carrying is not None and carrying.get(a.agent) != a.carrying:
                out.setdefault(a.carrying, a.position)
            carrying[a.agent] = a.carrying
        return out

    def drop_positions(self) -> list[Position]:
        """Where agents put down a carried object (carrying changes from a task to nothing)."""
        out: list[Position] = []
        carrying: dict[str, str | None] = {}
        for a in self.agents:
            if a.carrying is None and carrying.get(a.agent) is not None:
                out.append(a.position)
            carrying[a.agent] = a.carrying
        return out


def _append_point(points: list[tuple[float, Position]], time: float, position: Position) -> None:
    if not points or points[-1][1] != position:
        points.append((time, position))


class _Reader:
    """Parses events one line at a time, collecting diagnostics instead of stopping at the first."""

    def __init__(self, path: str) -> None:
        self.path = path
        self.diagnostics: list[Diagnostic] = []
        self.costs: list[CostSample] = []
        self.plans: list[PlanChange] = []
        self.tasks: list[TaskEvent] = []
        self.agents: list[AgentSample] = []
        self.world: list[WorldSample] = []
        self.task_ids: dict[str, None] = {}
        self.tree = ""
        self.backend = ""
        self.end_time = 0.0
        self.ticks = 0
        self.status: str | None = None
        self.line = 0
        self.started = False

    def problem(self, code: str, message: str, column: int = 1) -> None:
        self.diagnostics.append(error(code, message, SourceSpan(self.path, self.line, column)))

    def field(self, obj: Mapping[str, Any], name: str, kind: str) -> Any:
        """The field ``name`` of ``obj`` checked against ``kind``; None (and a diagnostic) if it is wrong."""
        event = obj.get("event")
        if name not in obj:
            self.problem("TRACE003", f"'{_cut(event)}' event without '{name}'")
            return None
        value = obj[name]
        if not _is_kind(value, kind):
            self.problem(
                "TRACE003", f"'{_cut(event)}' event: '{name}' must be {_KIND_NAMES[kind]}, not {_mismatch(value, kind)}"
            )
            return None
        return value

    def clock(self, obj: Mapping[str, Any]) -> tuple[int, float] | None:
        tick = self.field(obj, "tick", "int")
        time = self.field(obj, "time", "number")
        if tick is None or time is None:
            return None
        if not 0 <= tick <= MAX_TRACE_TIME or not 0 <= time <= MAX_TRACE_TIME:
            name, value = ("tick", tick) if not 0 <= tick <= MAX_TRACE_TIME else ("time", time)
            self.problem(
                "TRACE003",
                f"'{_cut(obj.get('event'))}' event: '{name}' is {_compact(value)}; a trace's {name}s are from 0 to "
                f"{MAX_TRACE_TIME:g}",
            )
            return None
        self.ticks = max(self.ticks, tick)
        self.end_time = max(self.end_time, float(time))
        return tick, float(time)

    def feed(self, number: int, text: str) -> None:
        self.line = number
        if not text.strip():
            return
        first = not self.started
        self.started = True
        try:
            obj = loads_located(text)
        except json.JSONDecodeError as exc:
            self.problem("TRACE002", f"not JSON: {exc.msg}", exc.colno)
            return
        except JsonLimit as exc:
            self.problem("TRACE002", f"not JSON costbt can read: {exc}", exc.column)
            return
        if not isinstance(obj, dict) or not isinstance(obj.get("event"), str):
            self.problem("TRACE002", "a trace line must be a JSON object with an 'event' string")
            return
        if first:
            self.start(obj)
            return
        handler = _HANDLERS.get(obj["event"])
        if handler is not None:
            handler(self, obj)

    def start(self, obj: Mapping[str, Any]) -> None:
        if obj.get("event") != "start":
            self.problem("TRACE004", f"the first event is '{_cut(obj.get('event'))}', not 'start'")
            return
        if obj.get("version") != TRACE_VERSION:
            self.problem(
                "TRACE004", f"trace version {_cut(obj.get('version'))} is not supported (only {TRACE_VERSION})"
            )
            return
        self.tree = str(obj.get("tree", ""))
        self.backend = str(obj.get("backend", ""))

    def on_costs(self, obj: Mapping[str, Any]) -> None:
        at = self.clock(obj)
        weights = self.field(obj, "weights", "numbers")
        costs = self.field(obj, "costs", "numbers")
        terms = self.field(obj, "terms", "object")
        if at is None or weights is None or costs is None or terms is None:
            return
        checked: dict[str, dict[str, float]] = {}
        for term, values in terms.items():
            if not _is_kind(values, "numbers"):
                self.problem("TRACE003", f"'costs' event: terms['{_cut(term)}'] must map task ids to numbers")
                return
            checked[term] = _numbers(values)
        for task in costs:
            self.task_ids.setdefault(task, None)
        self.costs.append(
            CostSample(
                at[0],
                at[1],
                _numbers(weights),
                _numbers(costs),
                checked,
            )
        )

    def on_plan(self, obj: Mapping[str, Any]) -> None:
        at = self.clock(obj)
        node = self.field(obj, "node", "str")
        path = self.field(obj, "path", "str")
        order = self.field(obj, "order", "strs")
        if at is None or node is None or path is None or order is None:
            return
        for task in order:
            self.task_ids.setdefault(task, None)
        self.plans.append(PlanChange(at[0], at[1], node, path, tuple(order)))

    def on_task(self, obj: Mapping[str, Any]) -> None:
        at = self.clock(obj)
        task = self.field(obj, "task", "str")
        agent = self.field(obj, "agent", "str")
        phase = self.field(obj, "phase", "str")
        if at is None or task is None or agent is None or phase is None:
            return
        if phase not in PHASES:
            self.problem("TRACE003", f"'task' event: phase '{_cut(phase)}' is not one of {', '.join(PHASES)}")
            return
        self.task_ids.setdefault(task, None)
        self.tasks.append(TaskEvent(at[0], at[1], task, agent, phase))

    def on_agent(self, obj: Mapping[str, Any]) -> None:
        at = self.clock(obj)
        agent = self.field(obj, "agent", "str")
        position = self.field(obj, "position", "position")
        if "carrying" not in obj:
            self.problem("TRACE003", "'agent' event without 'carrying'")
            return
        carrying = obj["carrying"]
        if carrying is not None and not isinstance(carrying, str):
            self.problem("TRACE003", f"'agent' event: 'carrying' must be a task id or null, not {_json_name(carrying)}")
            return
        if at is None or agent is None or position is None:
            return
        if any(v in NON_FINITE_TEXTS for v in position):  # written for a non-finite float: no position
            return
        self.agents.append(AgentSample(at[0], at[1], agent, _position(position), carrying))

    def on_blackboard(self, obj: Mapping[str, Any]) -> None:
        at = self.clock(obj)
        values = self.field(obj, "values", "object")
        if at is None or values is None:
            return
        present = values.get("human_present")
        claims = values.get("task_claims")
        done = values.get("tasks_done")
        self.world.append(
            WorldSample(
                at[0],
                at[1],
                _maybe_position(values.get("robot_position")),
                _maybe_position(values.get("human_position")),
                present if isinstance(present, bool) else None,
                {str(k): str(v) for k, v in claims.items()} if isinstance(claims, dict) else {},
                tuple(str(t) for t in done) if isinstance(done, list) else (),
                values.get("human_landmarks"),
            )
        )

    def on_tick(self, obj: Mapping[str, Any]) -> None:
        self.clock(obj)

    def on_end(self, obj: Mapping[str, Any]) -> None:
        status = obj.get("status")
        self.status = status if isinstance(status, str) else None

    def result(self) -> Trace:
        if self.diagnostics:
            raise DiagnosticError(self.diagnostics)
        if not self.started:
            raise DiagnosticError([error("TRACE005", "the trace is empty", SourceSpan(self.path, 1, 1))])
        return Trace(
            self.path,
            self.tree,
            self.backend,
            tuple(self.costs),
            tuple(self.plans),
            tuple(self.tasks),
            tuple(self.agents),
            tuple(self.world),
            self.end_time,
            self.ticks,
            self.status,
            tuple(self.task_ids),
        )


_HANDLERS = {
    "costs": _Reader.on_costs,
    "plan": _Reader.on_plan,
    "task": _Reader.on_task,
    "agent": _Reader.on_agent,
    "blackboard": _Reader.on_blackboard,
    "tick": _Reader.on_tick,
    "end": _Reader.on_end,
}

_KIND_NAMES = {
    "int": "an integer",
    "number": "a number",
    "str": "a string",
    "strs": "a list of strings",
    "object": "an object",
    "numbers": f"an object of numbers within ±{MAX_TRACE_NUMBER:g}",
    "position": f"a list of 3 numbers within ±{MAX_TRACE_NUMBER:g}",
}


def _is_number(value: object) -> bool:
    """A JSON number within ±MAX_TRACE_NUMBER (so also finite)."""
    return (
        isinstance(value, int | float)
        and not isinstance(value, bool)
        and -MAX_TRACE_NUMBER <= value <= MAX_TRACE_NUMBER
    )


def _is_value(value: object) -> bool:
    """A number within the bound, or the trace writer's text for a non-finite float (a missing value)."""
    return _is_number(value) or (isinstance(value, str) and value in NON_FINITE_TEXTS)


def _numbers(values: Mapping[str, Any]) -> dict[str, float]:
    """An object of numbers (checked by :func:`_is_kind`) without its non-finite entries."""
    return {k: float(v) for k, v in values.items() if not isinstance(v, str)}


def _is_kind(value: object, kind: str) -> bool:
    if kind == "int":
        return isinstance(value, int) and not isinstance(value, bool)
    if kind == "number":
        return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
    if kind == "str":
        return isinstance(value, str)
    if kind == "strs":
        return isinstance(value, list) and all(isinstance(v, str) for v in value)
    if kind == "object":
        return isinstance(value, dict)
    if kind == "numbers":
        return isinstance(value, dict) and all(_is_value(v) for v in value.values())
    if kind == "position":
        return isinstance(value, list) and len(value) == 3 and all(_is_value(v) for v in value)
    raise ValueError(kind)


def _mismatch(value: object, kind: str) -> str:
    """What ``value`` is, said so that it differs from what ``kind`` asks for."""
    if kind == "numbers" and isinstance(value, dict):
        key, item = next((k, v) for k, v in value.items() if not _is_value(v))
        return f"an object whose '{_cut(key)}' is {_json_name(item)}"
    if kind == "position" and isinstance(value, list):
        if len(value) != 3:
            return f"a list of {len(value)}"
        return f"a list holding {_json_name(next(v for v in value if not _is_value(v)))}"
    if kind == "strs" and isinstance(value, list):
        return f"a list holding {_json_name(next(v for v in value if not isinstance(v, str)))}"
    return _json_name(value)


def _json_name(value: object) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, float) and not math.isfinite(value):
        return f"{json.dumps(value)} (not a JSON number)"
    if isinstance(value, int | float):
        return "a number" if abs(value) <= MAX_TRACE_NUMBER else _compact(value)
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "a list"
    return "an object"


def _cut(value: object, limit: int = 60) -> str:
    """``value`` as text, cut to ``limit`` characters (a string as is, anything else as its repr)."""
    if isinstance(value, int) and value.bit_length() > 200:
        return f"an integer of {value.bit_length()} bits"
    text = value if isinstance(value, str) else repr(value)
    return text if len(text) <= limit else text[: limit - 1] + "…"


def _compact(value: float) -> str:
    """A number in at most a few characters (a message never prints hundreds of digits)."""
    if isinstance(value, int) and value.bit_length() > 1000:
        return f"an integer of {value.bit_length()} bits"
    return f"{float(value):.3g}"


def _position(value: list[Any]) -> Position:
    return (float(value[0]), float(value[1]), float(value[2]))


def _maybe_position(value: object) -> Position | None:
    """A blackboard position: ``[x, y, z]`` or ``[x, y]``; anything else is None."""
    if isinstance(value, list) and len(value) in (2, 3) and all(_is_number(v) for v in value):
        return (float(value[0]), float(value[1]), float(value[2]) if len(value) == 3 else 0.0)
    return None


def parse_trace(lines: Iterable[str], path: str = "<trace>") -> Trace:
    """Parse JSON Lines ``lines`` (named ``path`` in diagnostics) into a :class:`Trace`.

    Raises:
        DiagnosticError: one located diagnostic per malformed line (``TRACE002``–``TRACE005``).
    """
    reader = _Reader(path)
    for number, text in enumerate(lines, start=1):
        reader.feed(number, text)
    return reader.result()


def read_trace(path: str) -> Trace:
    """Read and parse the trace file ``path``.

    Raises:
        DiagnosticError: the file cannot be read (``TRACE001``) or is malformed (see :func:`parse_trace`).
    """
    text, problem = read_regular_text(path)
    if text is None:
        raise DiagnosticError([error("TRACE001", f"cannot read the trace: {problem}", SourceSpan(path, 1, 1))])
    return parse_trace(text.splitlines(), path)
