"""Dry-run scripts: parsing, defaults, and every problem located in the script file."""

from __future__ import annotations

import pytest

from costbt_backends.dryrun.script import CODES, parse_script_text
from costbt_dsl.diagnostics import DiagnosticError
from costbt_dsl.runtime.status import FAILURE, RUNNING, SUCCESS

FULL = """\
tick_mode: exactly-once
ticks: 4
default: FAILURE
period_ms: 50
leaves:
  A: [SUCCESS]
  B: [RUNNING, RUNNING, SUCCESS]
  K: {kind: condition, returns: [SUCCESS, FAILURE, SUCCESS]}
  T: {kind: condition, returns: [FAILURE, SUCCESS], cycle: true}
  S: RUNNING
blackboard: {x: 1, v: "1.0", f: 2.5}
events:
  - {before_tick: 2, set: {go: 0}}
  - {after_tick: 1, halt_tree: true}
"""


def test_full_script() -> None:
    s = parse_script_text(FULL, "s.yaml")
    assert s.tick_mode == "exactly-once" and s.ticks == 4 and s.default == "FAILURE"
    assert s.period == pytest.approx(0.05)
    assert s.leaves["A"].returns == (SUCCESS,) and s.leaves["A"].kind == "action"
    assert s.leaves["B"].returns == (RUNNING, RUNNING, SUCCESS)
    assert s.leaves["K"].kind == "condition" and not s.leaves["K"].cycle
    assert s.leaves["T"].cycle and s.leaves["T"].returns == (FAILURE, SUCCESS)
    assert s.leaves["S"].returns == (RUNNING,)
    # YAML types are kept: int stays int, quoted text stays a string
    assert s.blackboard == {"x": 1, "v": "1.0", "f": 2.5}
    assert [(e.when, e.tick, e.set, e.halt_tree) for e in s.events] == [
        ("before_tick", 2, {"go": 0}, False),
        ("after_tick", 1, {}, True),
    ]


def test_empty_script_is_all_defaults() -> None:
    s = parse_script_text("", "e.yaml")
    assert s.leaves == {} and s.ticks is None and s.default == "SUCCESS"


@pytest.mark.parametrize(
    ("text", "code", "line", "col"),
    [
        ("leaves: [a\n", "DRY001", 2, 1),
        ("tikcs: 3\n", "DRY002", 1, 1),
        ("tick_mode: twice\n", "DRY002", 1, 12),
        ("leaves:\n  A: [SUCESS]\n", "DRY003", 2, 7),
        ("leaves:\n  A: {kind: sensor}\n", "DRY002", 2, 13),
        ("leaves:\n  A: {returns: [SUCCESS], colour: red}\n", "DRY002", 2, 27),
        ("events:\n  - {set: {x: 1}}\n", "DRY004", 2, 5),
        ("events:\n  - {before_tick: 0, set: {x: 1}}\n", "DRY005", 2, 19),
        ("ticks: -2\n", "DRY005", 1, 8),
        ("leaves: 3\n", "DRY002", 1, 9),
    ],
)
def test_errors_are_located(text: str, code: str, line: int, col: int) -> None:
    with pytest.raises(DiagnosticError) as info:
        parse_script_text(text, "bad.yaml")
    d = info.value.diagnostics[0]
    assert (d.code, d.span.path, d.span.line, d.span.column) == (code, "bad.yaml", line, col)


def test_every_problem_is_reported_not_just_the_first() -> None:
    with pytest.raises(DiagnosticError) as info:
        parse_script_text("ticks: 0\nleaves:\n  A: [NOPE]\nfoo: 1\n", "m.yaml")
    assert sorted(d.code for d in info.value.diagnostics) == ["DRY002", "DRY003", "DRY005"]


def test_every_code_is_documented() -> None:
    assert set(CODES) == {"DRY001", "DRY002", "DRY003", "DRY004", "DRY005", "DRY006", "DRY007", "DRY008"}


@pytest.mark.parametrize(
    ("text", "code", "words"),
    [
        ("period_ms: .nan\n", "DRY001", "the number '.nan' is not finite"),
        ("period_ms: .inf\n", "DRY001", "the number '.inf' is not finite"),
        ("period_ms: 1.0e+300\n", "DRY002", "period_ms must be a number of milliseconds from 0 to 86400000"),
        ("period_ms: -1\n", "DRY002", "period_ms must be a number of milliseconds from 0 to 86400000"),
        ("period_ms: true\n", "DRY002", "got True"),
    ],
)
def test_period_ms_is_finite_and_in_range(text: str, code: str, words: str) -> None:
    """Issue 13, item 17: a NaN or infinite period would reach the trace's ``time`` field."""
    with pytest.raises(DiagnosticError) as info:
        parse_script_text(text, "p.yaml")
    (d,) = info.value.diagnostics
    assert (d.code, d.span.line, d.span.column) == (code, 1, 12) and words in d.message


def test_tiny_and_largest_periods_read() -> None:
    assert parse_script_text("period_ms: 5.0e-324\n").period == 0.0
    assert parse_script_text("period_ms: 86400000\n").period == 86400.0


def test_leaf_keys_are_located() -> None:
    s = parse_script_text("leaves:\n  A: [SUCCESS]\n  Grsp: FAILURE\n", "s.yaml")
    assert {k: (v.line, v.column) for k, v in s.leaf_spans.items()} == {"A": (2, 3), "Grsp": (3, 3)}


@pytest.mark.parametrize(
    "text",
    [
        "blackboard:\n  robot_position: [1.0e+308, 0, 0]\n",
        "events:\n  - {before_tick: 1, set: {human_position: [0, -2.0e+6]}}\n",
    ],
)
def test_a_world_position_beyond_the_bound_is_located(text: str) -> None:
    """A coordinate of 1e308 m is finite, but the cost of every task became NaN at tick 1."""
    with pytest.raises(DiagnosticError) as info:
        parse_script_text(text, "w.yaml")
    (d,) = info.value.diagnostics
    assert d.code == "DRY008" and d.span.line == 2 and "within ±1e+06" in d.message


def test_positions_within_the_bound_and_other_keys_read() -> None:
    s = parse_script_text("blackboard:\n  robot_position: [1.0e+6, -1.0e+6, 0]\n  other: [1.0e+308]\n")
    assert s.blackboard == {"robot_position": [1.0e6, -1.0e6, 0], "other": [1.0e308]}


def test_messages_never_echo_an_unbounded_value() -> None:
    with pytest.raises(DiagnosticError) as info:
        parse_script_text("period_ms: '" + "9" * 5000 + "'\nticks: '" + "x" * 5000 + "'\n", "p.yaml")
    assert len(info.value.diagnostics) == 2
    assert all(len(d.message) < 200 for d in info.value.diagnostics), info.value.diagnostics
