"""check_cost_document: every code, with its severity and location."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pytest

from costbt_dsl.cost.check import CODES, check_cost_document
from costbt_dsl.diagnostics import UNKNOWN_SPAN, Diagnostic, Severity, SourceSpan
from costbt_dsl.ir.tasks import CostModel, Task, WeightRule, Weights, WeightSchedule
from costbt_dsl.scripting import ScriptSyntaxError, compile_script

PATH = "cell.xml"
TASK_SPAN = SourceSpan(PATH, 10, 5)
FIELDS = (
    "id",
    "position",
    "weight",
    "duration_nominal",
    "duration_mean",
    "horizontal",
    "lifts_per_minute",
    "hours_per_day",
    "agents",
)
# each field of the task on line 10 is written at column 20 + 5·k
FIELD_SPANS = tuple((name, SourceSpan(PATH, 10, 20 + 5 * k)) for k, name in enumerate(FIELDS))


def at(name: str) -> SourceSpan:
    return dict(FIELD_SPANS)[name]


def task(make_task: Callable[..., Task], task_id: str = "t", **fields: Any) -> Task:
    return make_task(task_id, span=TASK_SPAN, field_spans=FIELD_SPANS, **fields)


def only(diags: list[Diagnostic], code: str) -> Diagnostic:
    found = [d for d in diags if d.code == code]
    assert len(found) == 1, diags
    return found[0]


def test_a_valid_document_is_clean(make_task: Callable[..., Task]) -> None:
    schedule = WeightSchedule(
        (WeightRule("human_present", Weights(0.51, 0.49, 0.6, 0.0)),), WeightRule(None, Weights(0.0, 1.0, 0.0, 0.0))
    )
    assert check_cost_document([task(make_task)], CostModel(), schedule) == []


@pytest.mark.parametrize(
    ("fields", "code", "field"),
    [
        ({"position": (0.0, 0.0)}, "COST003", "position"),
        ({"position": (0.0, float("inf"), 1.0)}, "COST003", "position"),
        ({"position": (0.0, True, 1.0)}, "COST003", "position"),
        ({"weight": -0.5}, "COST004", "weight"),
        ({"weight": 1000.0}, "COST004", "weight"),
        ({"weight": float("nan")}, "COST004", "weight"),
        ({"duration_nominal": 0.0}, "COST005", "duration_nominal"),
        ({"duration_mean": (("robot", -1.0),)}, "COST005", "duration_mean"),
        ({"duration_mean": (("drone", 5.0),)}, "COST006", "duration_mean"),
        ({"lifts_per_minute": -1.0}, "COST007", "lifts_per_minute"),
        ({"hours_per_day": 25.0}, "COST008", "hours_per_day"),
        ({"hours_per_day": -0.1}, "COST008", "hours_per_day"),
        ({"horizontal": "near"}, "COST009", "horizontal"),
        ({"horizontal": -0.2}, "COST009", "horizontal"),
        ({"agents": ("robot", "dog")}, "COST010", "agents"),
    ],
)
def test_task_field_errors(make_task: Callable[..., Task], fields: dict[str, Any], code: str, field: str) -> None:
    d = only(check_cost_document([task(make_task, **fields)], None, None), code)
    assert d.severity is Severity.ERROR and d.span == at(field)
    assert "'t'" in d.message


def test_task_field_limits_are_inclusive(make_task: Callable[..., Task]) -> None:
    ok = task(make_task, weight=0.0, lifts_per_minute=0.0, hours_per_day=24.0, horizontal=0.0)
    assert check_cost_document([ok], None, None) == []
    assert check_cost_document([task(make_task, weight=999.99, hours_per_day=0.0)], None, None) == []


def test_duplicate_ids(make_task: Callable[..., Task]) -> None:
    first = make_task("box", field_spans=(("id", SourceSpan(PATH, 3, 7)),))
    second = make_task("box", field_spans=(("id", SourceSpan(PATH, 9, 7)),))
    d = only(check_cost_document([first, second], None, None), "COST001")
    assert d.severity is Severity.ERROR and d.span == SourceSpan(PATH, 9, 7)
    assert d.notes == (("first used here", SourceSpan(PATH, 3, 7)),)


@pytest.mark.parametrize("bad", ["", " box", "a;b"])
def test_invalid_ids(make_task: Callable[..., Task], bad: str) -> None:
    d = only(check_cost_document([task(make_task, bad)], None, None), "COST002")
    assert d.severity is Severity.ERROR and d.span == at("id")


def test_no_agent_is_a_warning(make_task: Callable[..., Task]) -> None:
    d = only(check_cost_document([task(make_task, agents=())], None, None), "COST011")
    assert d.severity is Severity.WARNING and d.span == at("agents")


def test_niosh_beyond_eight_hours(make_task: Callable[..., Task]) -> None:
    long_day = task(make_task, hours_per_day=10.0)
    assert check_cost_document([long_day], CostModel(ergonomics="wisha"), None) == []
    d = only(check_cost_document([long_day], CostModel(ergonomics="niosh"), None), "COST012")
    assert d.severity is Severity.WARNING and d.span == at("hours_per_day")


def test_known_agents_parameter(make_task: Callable[..., Task]) -> None:
    t = task(make_task, agents=("robot", "agv"))
    assert [d.code for d in check_cost_document([t], None, None)] == ["COST010"]
    assert check_cost_document([t], None, None, known_agents=("robot", "human", "agv")) == []


MODEL_SPANS = (
    ("terms", SourceSpan(PATH, 2, 11)),
    ("epsilon", SourceSpan(PATH, 2, 30)),
    ("ergonomics", SourceSpan(PATH, 2, 45)),
    ("duration_agent", SourceSpan(PATH, 2, 60)),
)


@pytest.mark.parametrize(
    ("model", "code", "field", "severity"),
    [
        (CostModel(ergonomics="reba"), "COST020", "ergonomics", Severity.ERROR),
        (CostModel(epsilon=0.0), "COST021", "epsilon", Severity.ERROR),
        (CostModel(epsilon=-1e-3), "COST021", "epsilon", Severity.ERROR),
        (CostModel(epsilon=float("inf")), "COST021", "epsilon", Severity.ERROR),
        (CostModel(epsilon=5e-324), "COST021", "epsilon", Severity.ERROR),
        (CostModel(epsilon=1e308), "COST021", "epsilon", Severity.ERROR),
        (CostModel(terms=("H", "X")), "COST022", "terms", Severity.ERROR),
        (CostModel(duration_agent="drone"), "COST023", "duration_agent", Severity.ERROR),
        (CostModel(terms=("R", "R")), "COST024", "terms", Severity.WARNING),
    ],
)
def test_cost_model(model: CostModel, code: str, field: str, severity: Severity) -> None:
    model = CostModel(
        model.terms, model.epsilon, model.ergonomics, model.duration_agent, SourceSpan(PATH, 2, 1), MODEL_SPANS
    )
    d = only(check_cost_document([], model, None), code)
    assert d.severity is severity and d.span == dict(MODEL_SPANS)[field]


def test_cost_model_without_field_spans_points_at_the_model() -> None:
    model = CostModel(epsilon=0.0, span=SourceSpan(PATH, 2, 1))
    assert only(check_cost_document([], model, None), "COST021").span == SourceSpan(PATH, 2, 1)
    assert only(check_cost_document([], CostModel(epsilon=0.0), None), "COST021").span == UNKNOWN_SPAN


RULE_SPAN = SourceSpan(PATH, 20, 3)
WEIGHT_SPANS = (("eta", SourceSpan(PATH, 21, 9)), ("rho", SourceSpan(PATH, 21, 20)), ("xi", SourceSpan(PATH, 21, 30)))


def rule(when: str | None, weights: Weights, when_span: SourceSpan | None = None) -> WeightRule:
    return WeightRule(when, weights, name="r", span=RULE_SPAN, when_span=when_span, field_spans=WEIGHT_SPANS)


ROBOT_ONLY = Weights(0.0, 1.0, 0.0, 0.0)


def schedule_of(*rules: WeightRule, default: Weights = ROBOT_ONLY) -> WeightSchedule:
    return WeightSchedule(
        tuple(rules), WeightRule(None, default, span=SourceSpan(PATH, 30, 3)), SourceSpan(PATH, 19, 1)
    )


def test_condition_syntax_error_column() -> None:
    # the condition starts at line 20, column 15; "human_present &&" is missing an operand at offset 16
    bad = rule("human_present &&", Weights(0.51, 0.49, 0, 0), when_span=SourceSpan(PATH, 20, 15))
    d = only(check_cost_document([], None, schedule_of(bad)), "COST030")
    assert d.severity is Severity.ERROR and d.span.line == 20 and d.span.column == 15 + 16
    assert "does not parse" in d.message


def test_condition_syntax_error_on_a_later_line() -> None:
    text = "human_present &&\n  (x > "
    with pytest.raises(ScriptSyntaxError) as info:
        compile_script(text)
    assert info.value.line == 2
    bad = rule(text, Weights(0.51, 0.49, 0, 0), when_span=SourceSpan(PATH, 20, 15))
    d = only(check_cost_document([], None, schedule_of(bad)), "COST030")
    # line 2 of the condition is line 21 of the file, and its columns are the file's columns
    assert d.span.line == 21 and d.span.column == info.value.column


def test_condition_syntax_error_without_when_span() -> None:
    d = only(check_cost_document([], None, schedule_of(rule("1 +", Weights(0.51, 0.49, 0, 0)))), "COST030")
    assert d.span == RULE_SPAN


def test_rule_without_condition() -> None:
    d = only(check_cost_document([], None, schedule_of(rule(None, Weights(0.51, 0.49, 0, 0)))), "COST031")
    assert d.severity is Severity.WARNING and d.span == RULE_SPAN


@pytest.mark.parametrize("value", [-0.1, float("nan"), float("inf")])
def test_negative_or_non_finite_weight(value: float) -> None:
    d = only(
        check_cost_document([], None, schedule_of(rule("human_present", Weights(0.51, 0.49, value, 0)))), "COST032"
    )
    assert d.severity is Severity.ERROR and d.span == dict(WEIGHT_SPANS)["xi"]


def test_a_weight_above_the_maximum() -> None:
    """1e308 was a finite weight: costs overflowed to inf and the plan fell to the tie-break."""
    found = check_cost_document([], None, schedule_of(rule("human_present", Weights(1e308, 1e308, 1e6, 0))))
    assert [(d.code, d.span) for d in found] == [
        ("COST032", dict(WEIGHT_SPANS)["eta"]),
        ("COST032", dict(WEIGHT_SPANS)["rho"]),
    ]  # no COST033 warning about eta + rho = inf; xi = 1e6 is the maximum, accepted
    assert found[0].message == "weight rule r: eta is 1e+308; a weight is at most 1e+06"


def test_negative_weight_in_the_default() -> None:
    d = only(check_cost_document([], None, schedule_of(default=Weights(0.0, 1.0, 0.0, -1.0))), "COST032")
    assert d.span == SourceSpan(PATH, 30, 3) and "default" in d.message


def test_eta_plus_rho_not_one() -> None:
    d = only(check_cost_document([], None, schedule_of(rule("human_present", Weights(0.6, 0.6, 0, 0)))), "COST033")
    assert d.severity is Severity.WARNING and d.span == dict(WEIGHT_SPANS)["eta"]
    assert check_cost_document([], None, schedule_of(default=Weights(0.0, 0.0, 1.0, 0.0))) == []  # both zero: fine
    default = only(check_cost_document([], None, schedule_of(default=Weights(0.0, 0.5, 0.0, 0.0))), "COST033")
    assert default.span == SourceSpan(PATH, 30, 3)


@pytest.mark.parametrize(
    ("when", "warned"),
    [
        ("human_present", True),
        ("human_present == true", True),
        ("@human_present", True),
        ("!human_present", False),  # applies when the human is absent
        ("human_present && shift == 2", False),  # reads shift: cannot be decided, no warning
        ("human_present || busy", False),  # BT.CPP's || evaluates both sides: busy is unknown, undecided
        ("count > 3", False),  # does not mention human_present
    ],
)
def test_eta_not_above_rho_when_human_present(when: str, warned: bool) -> None:
    diags = check_cost_document([], None, schedule_of(rule(when, Weights(0.49, 0.51, 0, 0))))
    got = [d for d in diags if d.code == "COST034"]
    assert bool(got) is warned
    if got:
        assert got[0].severity is Severity.WARNING and got[0].span == dict(WEIGHT_SPANS)["eta"]


def test_equal_eta_and_rho_when_present_is_warned() -> None:
    diags = check_cost_document([], None, schedule_of(rule("human_present", Weights(0.5, 0.5, 0, 0))))
    assert [d.code for d in diags] == ["COST034"]


def test_weight_for_an_unused_term() -> None:
    model = CostModel(terms=("H", "R"))
    d = only(check_cost_document([], model, schedule_of(rule("human_present", Weights(0.51, 0.49, 0.6, 0)))), "COST035")
    assert d.severity is Severity.WARNING and d.span == dict(WEIGHT_SPANS)["xi"]


def test_one_document_with_every_mistake_emits_every_code(make_task: Callable[..., Task]) -> None:
    tasks = [
        make_task("a", position=(0.0, 0.0), weight=-1.0, duration_nominal=0.0, duration_mean=(("drone", 1.0),)),
        make_task("a", lifts_per_minute=-1.0, hours_per_day=30.0, horizontal="near", agents=("dog",)),
        make_task("b;c", agents=(), hours_per_day=9.0),
    ]
    model = CostModel(terms=("H", "R", "R", "Q"), epsilon=0.0, ergonomics="niosh", duration_agent="drone")
    schedule = schedule_of(
        rule("human_present &&", Weights(0.5, 0.5, 0.0, 0.0)),
        rule("human_present", Weights(0.4, 0.5, 0.0, -1.0)),
        rule("human_present == 1", Weights(0.4, 0.6, 0.3, 0.0)),
        rule(None, ROBOT_ONLY),
    )
    diags = check_cost_document(tasks, model, schedule)
    invalid = check_cost_document([], CostModel(ergonomics="reba"), None)
    assert {d.code for d in diags + invalid} == set(CODES)
    for d in diags + invalid:
        assert d.code in CODES and d.message and d.span is not None
