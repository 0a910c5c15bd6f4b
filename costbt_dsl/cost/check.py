"""Static checks of a document's tasks, cost model and weight schedule (SPEC.md §3, §5).

:func:`check_cost_document` returns :class:`~costbt_dsl.diagnostics.Diagnostic` values with the
codes of :data:`CODES`, located at the field that is wrong (``Task.field_spans`` and friends, by
field name: ``id``, ``position``, ``weight``, ``duration_nominal``, ``duration_mean``,
``horizontal``, ``lifts_per_minute``, ``hours_per_day``, ``agents``; ``terms``, ``epsilon``,
``ergonomics``, ``duration_agent`` on the cost model; ``eta``/``rho``/``xi``/``upsilon`` (else
``weights``) on a rule), falling back to the object's span.

The paper's constraint (6) is checked as warnings: η + ρ = 1 whenever either is non-zero (H and R
are normalized jointly), and η > ρ when the human is present. A rule *applies when the human is
present* if its condition mentions ``human_present`` and is true on a probe blackboard that holds
only ``human_present = true`` (a condition that reads anything else cannot be decided and is not
warned about). The default rule is not probed: a schedule without a "human present" rule may be
meant for a cell without a worker.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence

from costbt_dsl.cost.tables import niosh_tables, wisha_tables
from costbt_dsl.cost.world import MAX_COORDINATE_M
from costbt_dsl.diagnostics import UNKNOWN_SPAN, Diagnostic, SourceSpan, error, warning
from costbt_dsl.ir.tasks import (
    AGENTS,
    ERGONOMICS_METHODS,
    TERMS,
    WEIGHT_NAMES,
    CostModel,
    Task,
    WeightRule,
    WeightSchedule,
)
from costbt_dsl.runtime.blackboard import Blackboard
from costbt_dsl.scripting import ScriptRuntimeError, ScriptSyntaxError, compile_script

__all__ = ["CODES", "MAX_TASK_WEIGHT_KG", "MAX_WEIGHT", "check_cost_document"]

#: A task weight at or above this (kg) is taken as a unit mistake (grams?).
MAX_TASK_WEIGHT_KG = 1000.0
#: The largest cost weight (η, ρ, ξ, υ). The terms are normalized to [0, 1], so a weight states how much
#: one term counts against the others; beyond this the weighted sum overflows (1e308 → inf costs).
MAX_WEIGHT = 1.0e6
#: The smallest epsilon (metres) of H = 1 / (d + epsilon): at 5e-324 a worker on a task gave H = inf.
MIN_EPSILON_M = 1.0e-9
#: The largest task coordinate, metres: farther apart, the cost model's distances overflow to NaN.
MAX_TASK_COORDINATE_M = MAX_COORDINATE_M

CODES: dict[str, str] = {
    # --- tasks
    "COST001": "a task id is used by more than one task",
    "COST002": "a task id is empty, has surrounding spaces or contains ';' (the list separator)",
    "COST003": "a task position is not three finite numbers [x, y, z] in metres, each within ±1e6 m",
    "COST004": "a task weight is not a number of kg in [0, 1000)",
    "COST005": "a task duration (nominal or mean) is not a number of seconds > 0",
    "COST006": "a mean duration is given for an unknown agent",
    "COST007": "lifts_per_minute is not a number >= 0",
    "COST008": "hours_per_day is not a number of hours in [0, 24]",
    "COST009": "horizontal is neither close/moderate/far nor a distance >= 0 m",
    "COST010": "a task names an unknown agent",
    "COST011": "no agent may do a task (warning)",
    "COST012": "hours_per_day above 8, beyond the NIOSH equation's range (warning)",
    # --- cost model
    "COST020": "unknown ergonomics method (expected wisha or niosh)",
    "COST021": "epsilon is not a number of metres from 1e-9 to 1e6",
    "COST022": "unknown cost term (expected H, R, E, T)",
    "COST023": "duration_agent is not a known agent",
    "COST024": "a cost term is listed twice (warning)",
    # --- weight schedule
    "COST030": "a weight rule's condition does not parse",
    "COST031": "a weight rule other than the default has no condition: later rules never apply (warning)",
    "COST032": "a weight is not a number from 0 to 1e6",
    "COST033": "eta + rho != 1 while either is non-zero, against the paper's constraint (6) (warning)",
    "COST034": "eta <= rho in a rule that applies when the human is present, against (6) (warning)",
    "COST035": "a non-zero weight for a term the cost model does not use (warning)",
}

_WEIGHT_TERM = {"eta": "H", "rho": "R", "xi": "E", "upsilon": "T"}
_MENTIONS_HUMAN = re.compile(r"(?<![\w])human_present(?![\w])")
_ID_SEPARATOR = ";"


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _first(*spans: SourceSpan | None) -> SourceSpan:
    for s in spans:
        if s is not None:
            return s
    return UNKNOWN_SPAN


def _field(field_spans: Sequence[tuple[str, SourceSpan]], *names: str) -> SourceSpan | None:
    for name in names:
        for n, s in field_spans:
            if n == name:
                return s
    return None


def _check_task(
    task: Task, known: Sequence[str], method: str, out: list[Diagnostic], first_span: dict[str, SourceSpan]
) -> None:
    def at(name: str) -> SourceSpan:
        return _first(task.field_span(name))

    tid = task.id
    label = f"task {tid!r}"
    if not isinstance(tid, str) or not tid or tid != tid.strip() or _ID_SEPARATOR in tid:
        out.append(
            error("COST002", f"invalid task id {tid!r}: ids must be non-empty, without ';' or spaces around", at("id"))
        )
    elif tid in first_span:
        out.append(
            error(
                "COST001",
                f"task id {tid!r} is used twice",
                at("id"),
                ("first used here", first_span[tid]),
            )
        )
    else:
        first_span[tid] = at("id")

    pos = task.position
    if (
        not isinstance(pos, Sequence)
        or isinstance(pos, str)
        or len(pos) != 3
        or not all(_is_number(v) and abs(v) <= MAX_TASK_COORDINATE_M for v in pos)
    ):
        out.append(
            error(
                "COST003",
                f"{label}: position must be [x, y, z], three finite numbers of metres within "
                f"±{MAX_TASK_COORDINATE_M:g}, got {pos!r}",
                at("position"),
            )
        )

    w = task.weight
    if not _is_number(w) or not 0 <= w < MAX_TASK_WEIGHT_KG:
        out.append(
            error("COST004", f"{label}: weight must be kg in [0, {MAX_TASK_WEIGHT_KG:g}), got {w!r}", at("weight"))
        )

    if not _is_number(task.duration_nominal) or not task.duration_nominal > 0:
        out.append(
            error(
                "COST005",
                f"{label}: duration_nominal must be seconds > 0, got {task.duration_nominal!r}",
                at("duration_nominal"),
            )
        )
    for agent, seconds in task.duration_mean:
        if agent not in known:
            out.append(
                error(
                    "COST006",
                    f"{label}: mean duration for unknown agent {agent!r} (known: {', '.join(known)})",
                    at("duration_mean"),
                )
            )
        if not _is_number(seconds) or not seconds > 0:
            out.append(
                error(
                    "COST005",
                    f"{label}: mean duration of {agent!r} must be seconds > 0, got {seconds!r}",
                    at("duration_mean"),
                )
            )

    lpm = task.lifts_per_minute
    if not _is_number(lpm) or lpm < 0:
        out.append(error("COST007", f"{label}: lifts_per_minute must be >= 0, got {lpm!r}", at("lifts_per_minute")))

    hours = task.hours_per_day
    if not _is_number(hours) or not 0 <= hours <= 24:
        out.append(error("COST008", f"{label}: hours_per_day must be in [0, 24], got {hours!r}", at("hours_per_day")))
    elif method == "niosh" and hours > 8:
        out.append(
            warning(
                "COST012",
                f"{label}: hours_per_day {hours:g} is above 8; the NIOSH equation gives no limit there "
                "(the 2-8 h column is used)",
                at("hours_per_day"),
            )
        )

    h = task.horizontal
    categories = wisha_tables().horizontal_categories
    if isinstance(h, str):
        if h not in categories or h not in niosh_tables().horizontal_category_m:
            out.append(
                error(
                    "COST009",
                    f"{label}: unknown horizontal category {h!r} (expected {', '.join(categories)}, or metres)",
                    at("horizontal"),
                )
            )
    elif not _is_number(h) or h < 0:
        out.append(error("COST009", f"{label}: horizontal distance must be metres >= 0, got {h!r}", at("horizontal")))

    unknown = [a for a in task.agents if a not in known]
    for agent in unknown:
        out.append(error("COST010", f"{label}: unknown agent {agent!r} (known: {', '.join(known)})", at("agents")))
    if not task.agents:
        out.append(warning("COST011", f"{label}: no agent may do this task", at("agents")))


def _check_cost_model(model: CostModel, known: Sequence[str], out: list[Diagnostic]) -> None:
    def at(name: str) -> SourceSpan:
        return _first(_field(model.field_spans, name), model.span)

    if model.ergonomics not in ERGONOMICS_METHODS:
        out.append(
            error(
                "COST020",
                f"unknown ergonomics method {model.ergonomics!r} (expected {' or '.join(ERGONOMICS_METHODS)})",
                at("ergonomics"),
            )
        )
    eps = model.epsilon
    if not _is_number(eps) or not MIN_EPSILON_M <= eps <= MAX_COORDINATE_M:
        out.append(
            error(
                "COST021",
                f"epsilon must be metres from {MIN_EPSILON_M:g} to {MAX_COORDINATE_M:g}, got {eps!r}",
                at("epsilon"),
            )
        )
    seen: set[str] = set()
    for term in model.terms:
        if term not in TERMS:
            out.append(error("COST022", f"unknown cost term {term!r} (expected {', '.join(TERMS)})", at("terms")))
        elif term in seen:
            out.append(warning("COST024", f"cost term {term!r} is listed twice", at("terms")))
        seen.add(term)
    if model.duration_agent not in known:
        out.append(
            error(
                "COST023",
                f"duration_agent {model.duration_agent!r} is not a known agent (known: {', '.join(known)})",
                at("duration_agent"),
            )
        )


def _condition_span(rule: WeightRule, schedule: WeightSchedule, exc: ScriptSyntaxError) -> SourceSpan:
    base = rule.when_span or _field(rule.field_spans, "when")
    if base is None:
        return _first(rule.span, schedule.span)
    line = base.line + exc.line - 1
    column = base.column + exc.column - 1 if exc.line == 1 else exc.column
    return SourceSpan(base.path, line, column)


def _applies_when_human_present(rule: WeightRule, enums: Mapping[str, int] | None) -> bool:
    if rule.when is None or not _MENTIONS_HUMAN.search(rule.when):
        return False
    probe = Blackboard()
    probe.set("human_present", True)
    try:
        return compile_script(rule.when, enums).test(probe)
    except (ScriptRuntimeError, ScriptSyntaxError):
        return False


def _check_rule(
    rule: WeightRule,
    schedule: WeightSchedule,
    model: CostModel,
    is_default: bool,
    enums: Mapping[str, int] | None,
    out: list[Diagnostic],
) -> None:
    def at(name: str) -> SourceSpan:
        return _first(_field(rule.field_spans, name, "weights"), rule.span, schedule.span)

    label = "the default weights" if is_default else f"weight rule {rule.name or repr(rule.when)}"
    parsed = True
    if not is_default:
        if rule.when is None:
            out.append(
                warning("COST031", f"{label} has no condition, so it is always true", _first(rule.span, schedule.span))
            )
        else:
            try:
                compile_script(rule.when, enums)
            except ScriptSyntaxError as exc:
                parsed = False
                out.append(
                    error(
                        "COST030",
                        f"{label}: the condition does not parse: {exc.message}",
                        _condition_span(rule, schedule, exc),
                    )
                )
    values = dict(zip(WEIGHT_NAMES, rule.weights.as_tuple(), strict=True))
    finite = True
    for name, value in values.items():
        if not _is_number(value):
            finite = False
            out.append(
                error("COST032", f"{label}: {name} must be a number from 0 to {MAX_WEIGHT:g}, got {value!r}", at(name))
            )
        elif value < 0:
            out.append(error("COST032", f"{label}: {name} is negative ({value:g}); weights must be >= 0", at(name)))
        elif value > MAX_WEIGHT:
            finite = False  # the constraint checks below would add overflowing sums
            out.append(
                error("COST032", f"{label}: {name} is {value:.3g}; a weight is at most {MAX_WEIGHT:g}", at(name))
            )
        elif value != 0 and _WEIGHT_TERM[name] not in model.terms:
            out.append(
                warning(
                    "COST035",
                    f"{label}: {name} = {value:g} but the cost model does not use term {_WEIGHT_TERM[name]}",
                    at(name),
                )
            )
    if not finite:
        return
    eta, rho = values["eta"], values["rho"]
    if (eta != 0 or rho != 0) and not math.isclose(eta + rho, 1.0, rel_tol=0.0, abs_tol=1e-9):
        out.append(
            warning(
                "COST033",
                f"{label}: eta + rho = {eta + rho:g}, but the paper's constraint (6) asks eta + rho = 1 "
                "(the two distances are normalized jointly)",
                at("eta"),
            )
        )
    if parsed and not is_default and (eta != 0 or rho != 0) and eta <= rho and _applies_when_human_present(rule, enums):
        out.append(
            warning(
                "COST034",
                f"{label} applies when the human is present, but eta ({eta:g}) <= rho ({rho:g}); "
                "the paper asks eta > rho then, so that the robot leaves a task equally near both to the human",
                at("eta"),
            )
        )


def check_cost_document(
    tasks: Sequence[Task],
    cost_model: CostModel | None,
    schedule: WeightSchedule | None,
    known_agents: Sequence[str] = AGENTS,
    *,
    enums: Mapping[str, int] | None = None,
) -> list[Diagnostic]:
    """Check tasks, cost model and weight schedule; return every problem found.

    Args:
        tasks: the document's tasks (with its includes').
        cost_model: the cost model, or None (then only tasks and schedule are checked).
        schedule: the weight schedule, or None.
        known_agents: the agent names tasks may use.
        enums: the tree's scripting enums, for compiling conditions.

    Returns:
        Diagnostics with codes from :data:`CODES`, in the order found (tasks, cost model, schedule).
    """
    out: list[Diagnostic] = []
    known = tuple(known_agents)
    model = cost_model if cost_model is not None else CostModel()
    first_span: dict[str, SourceSpan] = {}
    for task in tasks:
        _check_task(task, known, model.ergonomics, out, first_span)
    if cost_model is not None:
        _check_cost_model(cost_model, known, out)
    if schedule is not None:
        for rule in schedule.rules:
            _check_rule(rule, schedule, model, False, enums, out)
        _check_rule(schedule.default, schedule, model, True, enums, out)
    return out
