"""Sim scenarios (``--scenario``): YAML parsed with every problem located in the scenario file.

```yaml
# yaml-language-server: $schema=../../schemas/sim-scenario.schema.json
period: 0.1            # simulated seconds per root tick (default 0.1)
duration: 300          # stop after this many simulated seconds (or when the tree finishes)
seed: 0                # --seed on the command line wins
noise: 0.0             # relative standard deviation of pick and place times (0: exact times)
tick_mode: once        # optional, else the --tick-mode flag
robot: {start: [0.5, 1.2, 0], speed: 0.5, pick_time: 3, place_time: 3, reach: 0.05}
box: [1.0, 0.0, 0.8]   # the goal location; more named locations: {locations: {home: [0, 0, 0]}}
tasks: {gear1: {position: [2, 1, 1.5]}}     # overrides of the document's task positions
workers:
  - id: human
    speed: 1.0
    pick_time: 2
    place_time: 2
    landmarks: {shoulder: 1.41, waist: 1.03, knee: 0.48}   # or stature: 1.75
    presence: [[12.0, null]]        # intervals [enter, leave], null = until the end
    enters_at: [-1, 1, 0]
    intentions:
      - {at: 20.0, claim: rotor}    # at a time (once present)
      - {after: rotor, claim: gear1}  # once a task is done (by anyone)
    policy: none                    # or nearest-free: take the nearest free task when idle
blackboard: {weight_setting: 4}     # written to the root blackboard before tick 1
```

:func:`parse_scenario_text` checks the shape of the file (codes ``SIM001``-``SIM004``,
``SIM006``-``SIM009``); :func:`check_against_tasks` checks what needs the document: task ids that
the document does not have (``SIM005``). Every diagnostic points at the offending key or value, and
they come sorted by line and column.

Every number is checked where it is read: finite (no ``.inf``/``.nan``), not negative (times,
speeds, …), and at most its maximum in :data:`LIMITS` (``SIM009``): coordinates within ±10 km,
speeds up to 100 m/s, times and the duration up to one day (86 400 s), at most 1 000 000 root
ticks (``duration / period``), heights up to 3 m, ``noise`` up to 10. Numbers in ``blackboard``
values must be finite.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import yaml

from costbt_dsl.diagnostics import Diagnostic, DiagnosticError, SourceSpan, error, sort_key
from costbt_dsl.frontends.yaml_located import LocatedYamlReader, is_number, read_located

CODES: dict[str, str] = {
    "SIM001": "the scenario file cannot be read or is not valid YAML",
    "SIM002": "a scenario key is unknown",
    "SIM003": "a scenario value has the wrong type or shape (a position is three numbers …)",
    "SIM004": "a speed, time or period is negative (or zero where it must be positive)",
    "SIM005": "the scenario names a task the document does not have",
    "SIM006": "a worker's presence interval is malformed or starts after the end of the run",
    "SIM007": "a worker intention is malformed (needs at or after, and claim) or the policy is unknown",
    "SIM008": "a worker id is repeated or is the robot's id",
    "SIM009": "a number is beyond its maximum (coordinates, speeds, times, duration, root ticks; see LIMITS)",
}

#: The largest value each kind of number may take (SIM009); every number of a file is also finite.
#: They keep a run bounded and its arithmetic exact enough: no position so large that distances
#: overflow into inf or NaN costs, no duration that runs (nearly) forever.
LIMITS: dict[str, float] = {
    "coordinate": 10_000.0,  # m, |x|, |y|, |z| of every position; also the robot's reach
    "speed": 100.0,  # m/s
    "time": 86_400.0,  # s: duration, period, pick/place times, presence, intention times (one day)
    "ticks": 1_000_000,  # root ticks a run may take: duration / period
    "height": 3.0,  # m: a worker's stature and landmarks
    "noise": 10.0,  # relative standard deviation of pick and place times
}
#: The largest ``|seed|`` (a 64-bit integer).
MAX_SEED = 2**63 - 1

#: Policies a worker may follow when idle and present.
POLICIES: tuple[str, ...] = ("none", "nearest-free")
#: The agent id of the robot (a worker may not use it).
ROBOT_ID = "robot"

_TOP_KEYS = (
    "period",
    "duration",
    "seed",
    "noise",
    "tick_mode",
    "robot",
    "box",
    "locations",
    "tasks",
    "workers",
    "blackboard",
)
_ROBOT_KEYS = ("start", "speed", "pick_time", "place_time", "reach")
_WORKER_KEYS = (
    "id",
    "speed",
    "pick_time",
    "place_time",
    "landmarks",
    "stature",
    "presence",
    "enters_at",
    "intentions",
    "policy",
)
_LANDMARK_KEYS = ("shoulder", "waist", "knee")
#: Default landmark heights (m) of a 1.75 m worker, as the cost model's defaults.
DEFAULT_LANDMARKS: tuple[float, float, float] = (1.41, 1.03, 0.48)
DEFAULT_STATURE = 1.75

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class RobotSpec:
    """The mobile manipulator: start pose, base speed (m/s), pick and place times (s), reach (m)."""

    start: Vec3 = (0.0, 0.0, 0.0)
    speed: float = 0.5
    pick_time: float = 3.0
    place_time: float = 3.0
    reach: float = 0.05


@dataclass(frozen=True)
class Intention:
    """A claim a worker makes: at a time (``at``) or once a task is done (``after``)."""

    claim: str
    at: float | None = None
    after: str | None = None
    span: SourceSpan | None = None
    claim_span: SourceSpan | None = None
    after_span: SourceSpan | None = None


@dataclass(frozen=True)
class WorkerSpec:
    """One worker: presence intervals, speed, landmarks, where they enter, what they intend."""

    id: str
    speed: float = 1.0
    pick_time: float = 2.0
    place_time: float = 2.0
    landmarks: tuple[float, float, float] = DEFAULT_LANDMARKS
    presence: tuple[tuple[float, float | None], ...] = ()
    enters_at: Vec3 = (0.0, 0.0, 0.0)
    intentions: tuple[Intention, ...] = ()
    policy: str = "none"
    span: SourceSpan | None = None


@dataclass(frozen=True)
class Scenario:
    """A parsed sim scenario (see the module docstring). ``task_spans`` locate the task overrides."""

    path: str
    period: float = 0.1
    duration: float = 300.0
    seed: int | None = None
    noise: float = 0.0
    tick_mode: str | None = None
    robot: RobotSpec = RobotSpec()
    locations: dict[str, Vec3] = field(default_factory=lambda: {"box": (0.0, 0.0, 0.0)})
    tasks: dict[str, Vec3] = field(default_factory=dict)
    task_spans: dict[str, SourceSpan] = field(default_factory=dict)
    workers: tuple[WorkerSpec, ...] = ()
    blackboard: dict[str, object] = field(default_factory=dict)


def landmarks_for_stature(stature: float) -> tuple[float, float, float]:
    """Shoulder, waist and knee heights scaled from the defaults of a 1.75 m worker."""
    k = stature / DEFAULT_STATURE
    return (DEFAULT_LANDMARKS[0] * k, DEFAULT_LANDMARKS[1] * k, DEFAULT_LANDMARKS[2] * k)


def _shown(value: object, limit: int = 60) -> str:
    """``repr(value)`` cut to ``limit`` characters: a message never echoes an unbounded value."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 1] + "…"


class _Parser(LocatedYamlReader[Scenario]):
    """Walks the composed YAML node graph, collecting located diagnostics."""

    def __init__(self, path: str) -> None:
        super().__init__(path, "SIM001")

    # -- helpers ------------------------------------------------------------------------------
    def mapping(self, node: yaml.Node, what: str, keys: tuple[str, ...]) -> list[tuple[str, yaml.Node, yaml.Node]]:
        """The (key, key node, value node) pairs of a mapping; unknown keys are SIM002."""
        if not isinstance(node, yaml.MappingNode):
            self.err("SIM003", f"{what} must be a mapping", node)
            return []
        out = []
        for k, v in node.value:
            key = self.value(k)
            if not isinstance(key, str) or (keys and key not in keys):
                self.err("SIM002", f"{what}: unknown key {_shown(key)} (expected one of {', '.join(keys)})", k)
                continue
            out.append((key, k, v))
        return out

    def number(
        self, node: yaml.Node, what: str, limit: str, *, positive: bool = False, minimum: float = 0.0
    ) -> float | None:
        """A finite number ≥ ``minimum`` (> 0 when ``positive``) and ≤ ``LIMITS[limit]``."""
        v = self.value(node)
        if not is_number(v):
            self.err("SIM003", f"{what} must be a finite number, got {_shown(v)}", node)
            return None
        if positive and v <= 0:
            self.err("SIM004", f"{what} must be > 0, got {_shown(v)}", node)
            return None
        if v < minimum:
            self.err("SIM004", f"{what} must be >= {minimum:g}, got {_shown(v)}", node)
            return None
        if v > LIMITS[limit]:
            self.err("SIM009", f"{what} must be <= {LIMITS[limit]:g} (the maximum {limit}), got {_shown(v)}", node)
            return None
        return float(v)

    def vec3(self, node: yaml.Node, what: str) -> Vec3 | None:
        """``[x, y, z]`` metres, each finite and within ±``LIMITS["coordinate"]``."""
        if not isinstance(node, yaml.SequenceNode) or len(node.value) != 3:
            self.err("SIM003", f"{what} must be [x, y, z] (three numbers, metres)", node)
            return None
        out = []
        biggest = LIMITS["coordinate"]
        for item in node.value:
            v = self.value(item)
            if not is_number(v):
                self.err("SIM003", f"{what}: {_shown(v)} is not a finite number", item)
                return None
            if abs(v) > biggest:
                self.err("SIM009", f"{what}: {_shown(v)} is beyond ±{biggest:g} m (the maximum coordinate)", item)
                return None
            out.append(float(v))
        return (out[0], out[1], out[2])

    def finite_values(self, node: yaml.Node, what: str) -> bool:
        """Whether every number in ``node`` (any depth) is finite; SIM003 at the first one that is not."""
        if isinstance(node, yaml.ScalarNode):
            v = self.value(node)
            if isinstance(v, float) and not math.isfinite(v):
                self.err("SIM003", f"{what}: {_shown(v)} is not a finite number", node)
                return False
            return True
        if isinstance(node, yaml.SequenceNode):
            return all(self.finite_values(item, what) for item in node.value)
        if isinstance(node, yaml.MappingNode):
            return all(self.finite_values(k, what) and self.finite_values(v, what) for k, v in node.value)
        return True

    def text(self, node: yaml.Node, what: str) -> str | None:
        v = self.value(node)
        if not isinstance(v, str) or not v:
            self.err("SIM003", f"{what} must be a non-empty string, got {_shown(v)}", node)
            return None
        return v

    # -- sections -----------------------------------------------------------------------------
    def robot(self, node: yaml.Node) -> RobotSpec:
        fields: dict[str, object] = {}
        for key, _k, v in self.mapping(node, "robot", _ROBOT_KEYS):
            if key == "start":
                fields["start"] = self.vec3(v, "robot.start")
            elif key == "speed":
                fields["speed"] = self.number(v, "robot.speed", "speed", positive=True)
            elif key == "reach":
                fields[key] = self.number(v, "robot.reach", "coordinate")
            else:
                fields[key] = self.number(v, f"robot.{key}", "time")
        return RobotSpec(**{k: x for k, x in fields.items() if x is not None})  # type: ignore[arg-type]

    def landmarks(self, node: yaml.Node, wid: str) -> tuple[float, float, float] | None:
        got = dict(zip(_LANDMARK_KEYS, DEFAULT_LANDMARKS, strict=True))
        for key, _k, v in self.mapping(node, f"worker '{wid}' landmarks", _LANDMARK_KEYS):
            n = self.number(v, f"worker '{wid}' landmarks.{key}", "height", positive=True)
            if n is not None:
                got[key] = n
        s, w, k = got["shoulder"], got["waist"], got["knee"]
        if not s > w > k:
            self.err("SIM003", f"worker '{wid}' landmarks must satisfy shoulder > waist > knee", node)
            return None
        return (s, w, k)

    def presence(self, node: yaml.Node, wid: str, duration: float) -> tuple[tuple[float, float | None], ...]:
        if not isinstance(node, yaml.SequenceNode):
            self.err("SIM003", f"worker '{wid}' presence must be a list of [enter, leave] intervals", node)
            return ()
        out: list[tuple[float, float | None]] = []
        last = -math.inf
        for item in node.value:
            if not isinstance(item, yaml.SequenceNode) or len(item.value) != 2:
                self.err("SIM006", f"worker '{wid}': a presence interval is [enter, leave] (leave may be null)", item)
                continue
            start = self.number(item.value[0], f"worker '{wid}' presence start", "time")
            end_v = self.value(item.value[1])
            end: float | None = None
            if end_v is not None:
                end = self.number(item.value[1], f"worker '{wid}' presence end", "time")
                if end is None:
                    continue
            if start is None:
                continue
            if start >= duration:
                self.err(
                    "SIM006",
                    f"worker '{wid}' enters at {start:g} s, after the end of the run ({duration:g} s)",
                    item.value[0],
                )
                continue
            if end is not None and end <= start:
                self.err("SIM006", f"worker '{wid}': presence ends ({end:g} s) before it starts ({start:g} s)", item)
                continue
            if start < last:
                self.err("SIM006", f"worker '{wid}': presence intervals must be in order and not overlap", item)
                continue
            out.append((start, end))
            last = math.inf if end is None else end
        return tuple(out)

    def intention(self, node: yaml.Node, wid: str) -> Intention | None:
        if not isinstance(node, yaml.MappingNode):
            self.err(
                "SIM007",
                f"worker '{wid}': an intention is {{at: T, claim: TASK}} or {{after: TASK, claim: TASK}}",
                node,
            )
            return None
        at: float | None = None
        after: str | None = None
        claim: str | None = None
        claim_span = after_span = None
        ok = True
        for k, v in node.value:
            key = self.value(k)
            if key == "at":
                at = self.number(v, f"worker '{wid}' intention 'at'", "time")
                ok = ok and at is not None
            elif key == "after":
                after = self.text(v, f"worker '{wid}' intention 'after'")
                after_span = self.span(v)
                ok = ok and after is not None
            elif key == "claim":
                claim = self.text(v, f"worker '{wid}' intention 'claim'")
                claim_span = self.span(v)
                ok = ok and claim is not None
            else:
                self.err(
                    "SIM007", f"worker '{wid}': unknown intention key {_shown(key)} (use at or after, and claim)", k
                )
                ok = False
        if not ok:
            return None
        if claim is None or (at is None) == (after is None):
            self.err("SIM007", f"worker '{wid}': an intention needs exactly one of at/after, and claim", node)
            return None
        return Intention(claim, at, after, self.span(node), claim_span, after_span)

    def worker(self, node: yaml.Node, duration: float, seen: dict[str, yaml.Node]) -> WorkerSpec | None:
        pairs = self.mapping(node, "a worker", _WORKER_KEYS)
        wid: str | None = None
        for key, _k, v in pairs:
            if key == "id":
                wid = self.text(v, "worker id")
                if wid is not None:
                    if wid == ROBOT_ID:
                        self.err("SIM008", f"worker id '{wid}' is the robot's id", v)
                        wid = None
                    elif wid in seen:
                        self.err("SIM008", f"worker id '{wid}' is used twice", v)
                        wid = None
                    else:
                        seen[wid] = v
        if wid is None:
            if isinstance(node, yaml.MappingNode) and not any(k == "id" for k, _, _ in pairs):
                self.err("SIM003", "a worker needs an id", node)
            return None
        fields: dict[str, object] = {}
        stature: float | None = None
        for key, _k, v in pairs:
            if key in ("speed", "pick_time", "place_time"):
                limit = "speed" if key == "speed" else "time"
                fields[key] = self.number(v, f"worker '{wid}' {key}", limit, positive=key == "speed")
            elif key == "stature":
                stature = self.number(v, f"worker '{wid}' stature", "height", positive=True)
            elif key == "landmarks":
                fields["landmarks"] = self.landmarks(v, wid)
            elif key == "presence":
                fields["presence"] = self.presence(v, wid, duration)
            elif key == "enters_at":
                fields["enters_at"] = self.vec3(v, f"worker '{wid}' enters_at")
            elif key == "policy":
                p = self.value(v)
                if p not in POLICIES:
                    self.err("SIM007", f"worker '{wid}': unknown policy {_shown(p)} (use {' or '.join(POLICIES)})", v)
                else:
                    fields["policy"] = p
            elif key == "intentions":
                if not isinstance(v, yaml.SequenceNode):
                    self.err("SIM007", f"worker '{wid}': intentions must be a list", v)
                else:
                    made = [self.intention(item, wid) for item in v.value]
                    fields["intentions"] = tuple(i for i in made if i is not None)
        if stature is not None and "landmarks" not in fields:
            fields["landmarks"] = landmarks_for_stature(stature)
        kept = {k: x for k, x in fields.items() if x is not None}
        return WorkerSpec(wid, span=self.span(node), **kept)  # type: ignore[arg-type]

    def parse(self, root: yaml.Node | None) -> Scenario:
        if root is None:
            return Scenario(self.path)
        pairs = self.mapping(root, "a sim scenario", _TOP_KEYS)
        fields: dict[str, object] = {}
        by_key = {key: v for key, _k, v in pairs}
        duration = 300.0
        end = duration  # the end of the run as the presence checks see it (inf: unknown)
        if "duration" in by_key:
            d = self.number(by_key["duration"], "duration", "time", positive=True)
            if d is not None:
                duration = end = d
            else:
                end = math.inf
        fields["duration"] = duration
        if "period" in by_key:
            period = self.number(by_key["period"], "period", "time", positive=True)
            if period is not None and end < math.inf:
                ratio = duration / period  # may be inf (period 5e-324): compared before any rounding
                if ratio > LIMITS["ticks"]:
                    many = f"about {ratio:.3g}" if math.isfinite(ratio) else "beyond counting"
                    self.err(
                        "SIM009",
                        f"duration / period is {many} root ticks, more than {int(LIMITS['ticks'])}:"
                        " lengthen the period or shorten the duration",
                        by_key["period"],
                    )
                    period = None
            fields["period"] = period
        locations: dict[str, Vec3] = {"box": (0.0, 0.0, 0.0)}
        for key, _k, v in pairs:
            if key == "seed":
                s = self.value(v)
                if isinstance(s, bool) or not isinstance(s, int):
                    self.err("SIM003", f"seed must be an integer, got {_shown(s)}", v)
                elif abs(s) > MAX_SEED:
                    self.err("SIM009", f"seed must be within ±{MAX_SEED} (a 64-bit integer), got {_shown(s)}", v)
                else:
                    fields["seed"] = s
            elif key == "noise":
                fields["noise"] = self.number(v, "noise", "noise")
            elif key == "tick_mode":
                fields["tick_mode"] = self.tick_mode(v, "SIM003")
            elif key == "robot":
                fields["robot"] = self.robot(v)
            elif key == "box":
                box = self.vec3(v, "box")
                if box is not None:
                    locations["box"] = box
            elif key == "locations":
                for name, _nk, lv in self.mapping(v, "locations", ()):
                    pos = self.vec3(lv, f"location '{name}'")
                    if pos is not None:
                        locations[name] = pos
            elif key == "tasks":
                tasks: dict[str, Vec3] = {}
                spans: dict[str, SourceSpan] = {}
                for tid, tk, tv in self.mapping(v, "tasks", ()):
                    for fk, _fkn, fv in self.mapping(tv, f"task '{tid}'", ("position",)):
                        if fk == "position":
                            pos = self.vec3(fv, f"task '{tid}' position")
                            if pos is not None:
                                tasks[tid] = pos
                                spans[tid] = self.span(tk)
                fields["tasks"], fields["task_spans"] = tasks, spans
            elif key == "workers":
                if not isinstance(v, yaml.SequenceNode):
                    self.err("SIM003", "workers must be a list", v)
                else:
                    seen: dict[str, yaml.Node] = {}
                    made = [self.worker(item, end, seen) for item in v.value]
                    fields["workers"] = tuple(w for w in made if w is not None)
            elif key == "blackboard":
                bb: dict[str, object] = {}
                for bk, _bkn, bv in self.mapping(v, "blackboard", ()):
                    if self.finite_values(bv, f"blackboard entry '{bk}'"):
                        bb[bk] = self.value(bv)
                fields["blackboard"] = bb
        fields["locations"] = locations
        kept = {k: x for k, x in fields.items() if x is not None}
        return Scenario(self.path, **kept)  # type: ignore[arg-type]


def parse_scenario_text(text: str, path: str = "<scenario>") -> Scenario:
    """Parse a scenario. Raises DiagnosticError listing every problem, sorted by line and column."""
    try:
        return _Parser(path).parse_text(text)
    except DiagnosticError as exc:
        raise DiagnosticError(sorted(exc.diagnostics, key=sort_key)) from None


def load_scenario(path: str) -> Scenario:
    """Read and parse a scenario file. Raises DiagnosticError (unreadable file, bad YAML, bad content)."""
    return parse_scenario_text(read_located(path, "SIM001", "scenario"), path)


def check_against_tasks(scenario: Scenario, task_ids: list[str]) -> list[Diagnostic]:
    """``SIM005`` for every task id the scenario names that the document does not have, sorted by line."""
    known = set(task_ids)
    listed = ", ".join(task_ids) or "none"
    out: list[Diagnostic] = []

    def unknown(tid: str, span: SourceSpan | None, what: str) -> None:
        if tid not in known:
            where = span or SourceSpan(scenario.path, 1, 1)
            out.append(
                error("SIM005", f"{what} names task '{tid}', which the document does not have ({listed})", where)
            )

    for tid, span in scenario.task_spans.items():
        unknown(tid, span, "a task override")
    for w in scenario.workers:
        for i in w.intentions:
            unknown(i.claim, i.claim_span, f"worker '{w.id}' claim")
            if i.after is not None:
                unknown(i.after, i.after_span, f"worker '{w.id}' intention 'after'")
    return sorted(out, key=sort_key)
