"""Sim scenarios: parsing, defaults, the JSON Schema, and every problem located in the scenario file."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import pytest
import yaml
from typer.testing import CliRunner

from costbt_backends.sim.scenario import (
    CODES,
    DEFAULT_LANDMARKS,
    LIMITS,
    check_against_tasks,
    landmarks_for_stature,
    parse_scenario_text,
)
from costbt_dsl.cli.app import app
from costbt_dsl.diagnostics import Diagnostic, DiagnosticError

REPO = Path(__file__).resolve().parents[2]
SCHEMA = REPO / "schemas" / "sim-scenario.schema.json"
PAPER = REPO / "trees" / "paper"
SCENARIOS = sorted(PAPER.glob("*.scenario.yaml"))

FULL = """\
period: 0.2
duration: 60
seed: 7
noise: 0.1
tick_mode: exactly-once
robot: {start: [0.5, 1.2, 0.8], speed: 0.4, pick_time: 2, place_time: 2.5, reach: 0.1}
box: [1.0, 0.0, 0.8]
locations: {home: [0, 0, 0]}
tasks: {gear1: {position: [2, 1, 1.5]}}
workers:
  - id: anna
    speed: 1.2
    stature: 1.60
    presence: [[5.0, 20.0], [30, null]]
    enters_at: [-1, 1, 0]
    intentions:
      - {at: 6.0, claim: rotor}
      - {after: rotor, claim: gear1}
  - id: ben
    landmarks: {shoulder: 1.5, waist: 1.1, knee: 0.5}
    policy: nearest-free
blackboard: {weight_setting: 4, name: "x"}
"""


def test_full_scenario() -> None:
    s = parse_scenario_text(FULL, "s.yaml")
    assert (s.period, s.duration, s.seed, s.noise, s.tick_mode) == (0.2, 60.0, 7, 0.1, "exactly-once")
    assert s.robot.start == (0.5, 1.2, 0.8) and s.robot.speed == 0.4 and s.robot.reach == 0.1
    assert (s.robot.pick_time, s.robot.place_time) == (2.0, 2.5)
    assert s.locations == {"box": (1.0, 0.0, 0.8), "home": (0.0, 0.0, 0.0)}
    assert s.tasks == {"gear1": (2.0, 1.0, 1.5)}
    anna, ben = s.workers
    assert anna.id == "anna" and anna.speed == 1.2 and anna.landmarks == landmarks_for_stature(1.60)
    assert anna.presence == ((5.0, 20.0), (30.0, None))
    assert [(i.at, i.after, i.claim) for i in anna.intentions] == [(6.0, None, "rotor"), (None, "rotor", "gear1")]
    assert ben.landmarks == (1.5, 1.1, 0.5) and ben.policy == "nearest-free" and ben.presence == ()
    assert s.blackboard == {"weight_setting": 4, "name": "x"}


def test_defaults() -> None:
    s = parse_scenario_text("", "s.yaml")
    assert s.period == 0.1 and s.duration == 300.0 and s.seed is None and s.workers == ()
    assert s.locations == {"box": (0.0, 0.0, 0.0)}
    w = parse_scenario_text("workers: [{id: w}]", "s.yaml").workers[0]
    assert w.landmarks == DEFAULT_LANDMARKS and w.policy == "none"


# Each case: the scenario, the document's task ids, and the (code, line, col) it must report.
CASES: dict[str, tuple[str, tuple[int, int]]] = {
    "SIM001": ("robot: [1, 2\n", (2, 1)),
    "SIM002": ("period: 0.1\nrobt: {speed: 1}\n", (2, 1)),
    "SIM003": ("robot:\n  start: [1, 2]\n", (2, 10)),
    "SIM004": ("robot: {speed: -0.5}\n", (1, 16)),
    "SIM005": ("workers:\n  - id: w\n    intentions:\n      - {after: rotor, claim: gearX}\n", (4, 31)),
    "SIM006": ("duration: 60\nworkers:\n  - id: w\n    presence: [[75, null]]\n", (4, 17)),
    "SIM007": ("workers:\n  - id: w\n    intentions:\n      - {claim: rotor}\n", (4, 9)),
    "SIM008": ("workers:\n  - id: w\n  - id: w\n", (3, 9)),
    "SIM009": ("robot: {start: [1.0e+308, 0, 0]}\n", (1, 17)),
}


def diagnostics_of(text: str) -> list[Diagnostic]:
    try:
        s = parse_scenario_text(text, "s.yaml")
    except DiagnosticError as exc:
        return exc.diagnostics
    return check_against_tasks(s, ["rotor", "gear1"])


@pytest.mark.parametrize("code", sorted(CODES))
def test_every_code_is_emitted_with_its_location(code: str) -> None:
    text, (line, col) = CASES[code]
    diags = diagnostics_of(text)
    assert [(d.code, d.span.path, d.span.line, d.span.column) for d in diags] == [(code, "s.yaml", line, col)]


def test_cases_cover_exactly_the_codes() -> None:
    assert set(CASES) == set(CODES)


@pytest.mark.parametrize(
    ("text", "code", "where"),
    [
        ("workers:\n  - id: robot\n", "SIM008", (2, 9)),
        ("- 1\n", "SIM003", (1, 1)),
        ("workers:\n  - {id: w, presence: [[10, 5]]}\n", "SIM006", (2, 24)),
        ("workers:\n  - {id: w, presence: [[0, 10], [5, 20]]}\n", "SIM006", (2, 33)),
        ("workers:\n  - {id: w, policy: lazy}\n", "SIM007", (2, 21)),
        ("workers:\n  - {id: w, intentions: [{at: 1, after: a, claim: b}]}\n", "SIM007", (2, 26)),
        ("workers:\n  - {id: w, landmarks: {shoulder: 1.0, waist: 1.2}}\n", "SIM003", (2, 24)),
        ("workers:\n  - {speed: 1}\n", "SIM003", (2, 5)),
        ("robot: {pick_time: -1}\n", "SIM004", (1, 20)),
        ("period: 0\n", "SIM004", (1, 9)),
        ("seed: 1.5\n", "SIM003", (1, 7)),
        ("tasks: {rotor: {position: [0, 0, 0], weight: 3}}\n", "SIM002", (1, 38)),
        ("tasks: {gear9: {position: [0, 0, 0]}}\n", "SIM005", (1, 9)),
        ("box: [0, 0, x]\n", "SIM003", (1, 13)),
    ],
)
def test_more_problems_are_located(text: str, code: str, where: tuple[int, int]) -> None:
    diags = diagnostics_of(text)
    assert [(d.code, d.span.line, d.span.column) for d in diags] == [(code, *where)]


def test_every_problem_is_reported_at_once() -> None:
    text = "robt: 1\nperiod: -1\nrobot: {speed: 0}\n"
    assert [d.code for d in diagnostics_of(text)] == ["SIM002", "SIM004", "SIM004"]


def test_schema_accepts_the_paper_scenarios_and_rejects_unknown_keys() -> None:
    schema = json.loads(SCHEMA.read_text())
    jsonschema.Draft7Validator.check_schema(schema)
    assert len(SCENARIOS) == 6
    for path in SCENARIOS:
        jsonschema.validate(yaml.safe_load(path.read_text()), schema)
        parse_scenario_text(path.read_text(), str(path))  # the parser agrees
        assert path.read_text().startswith("# yaml-language-server: $schema=../../schemas/sim-scenario.schema.json")
    v = jsonschema.Draft7Validator(schema)
    bads: list[dict[str, object]] = [{"robt": {}}, {"robot": {"speed": -1}}, {"workers": [{"id": "robot"}]}]
    for bad in [*bads, {"box": [1, 2]}]:
        assert list(v.iter_errors(bad)), bad
    assert list(v.iter_errors({"workers": [{"id": "w", "intentions": [{"claim": "a"}]}]}))


@pytest.mark.parametrize(
    ("scenario", "code"),
    [
        ("duration: 60\nworkers:\n  - id: w\n    presence: [[75, null]]\n", "SIM006"),
        ("workers:\n  - id: w\n    intentions: [{at: 1, claim: gear9}]\n", "SIM005"),
        ("tasks: {gear9: {position: [0, 0, 0]}}\n", "SIM005"),
    ],
)
def test_a_bad_scenario_is_one_located_line_and_exit_1(tmp_path: Path, scenario: str, code: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(scenario)
    r = CliRunner().invoke(app, ["run", str(PAPER / "experiment.xml"), "--backend", "sim", "--scenario", str(path)])
    assert r.exit_code == 1
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"{path}:") and f"error[{code}]" in lines[0]
    assert "Traceback" not in r.stdout + r.stderr


# -- every number is finite and within its range, checked where it is read (issue 13, item 17) ----


@pytest.mark.parametrize(
    ("text", "code", "where"),
    [
        ("duration: 1.0e+300\n", "SIM009", (1, 11)),
        ("period: 0.00001\n", "SIM009", (1, 9)),  # 30 million root ticks
        ("period: 5.0e-324\n", "SIM009", (1, 9)),  # duration / period overflows: was an OverflowError (exit 70)
        ("duration: 86400\nperiod: 0.01\n", "SIM009", (2, 9)),
        ("period: .inf\n", "SIM001", (1, 9)),
        ("noise: .nan\n", "SIM001", (1, 8)),
        ("noise: 1.0e+300\n", "SIM009", (1, 8)),
        ("seed: 100000000000000000000\n", "SIM001", (1, 7)),
        ("robot: {speed: 1.0e+300}\n", "SIM009", (1, 16)),
        ("robot: {pick_time: 1.0e+300}\n", "SIM009", (1, 20)),
        ("robot: {place_time: -.inf}\n", "SIM001", (1, 21)),
        ("robot: {reach: 1.0e+5}\n", "SIM009", (1, 16)),
        ("box: [0, 0, -1.0e+308]\n", "SIM009", (1, 13)),
        ("locations: {home: [0, .inf, 0]}\n", "SIM001", (1, 23)),
        ("locations: {home: [20000, 0, 0]}\n", "SIM009", (1, 20)),
        ("tasks: {rotor: {position: [0, 1.0e+308, 0]}}\n", "SIM009", (1, 31)),
        ("workers:\n  - {id: w, speed: 1.0e+9}\n", "SIM009", (2, 20)),
        ("workers:\n  - {id: w, pick_time: 1.0e+300}\n", "SIM009", (2, 24)),
        ("workers:\n  - {id: w, stature: 17.5}\n", "SIM009", (2, 22)),
        ("workers:\n  - {id: w, landmarks: {shoulder: 1.0e+308}}\n", "SIM009", (2, 35)),
        ("workers:\n  - {id: w, presence: [[0, 1.0e+300]]}\n", "SIM009", (2, 28)),
        ("workers:\n  - {id: w, enters_at: [1.0e+308, 0, 0]}\n", "SIM009", (2, 25)),
        ("workers:\n  - {id: w, intentions: [{at: 1.0e+300, claim: rotor}]}\n", "SIM009", (2, 31)),
        ("blackboard: {w: [1, .inf]}\n", "SIM001", (1, 21)),
    ],
)
def test_every_number_is_finite_and_in_range(text: str, code: str, where: tuple[int, int]) -> None:
    diags = diagnostics_of(text)
    assert [(d.code, d.span.line, d.span.column) for d in diags] == [(code, *where)], diags


def test_the_limits_themselves_are_accepted() -> None:
    s = parse_scenario_text(
        "duration: 86400\nperiod: 0.0864\nrobot: {start: [10000, -10000, 0], speed: 100}\n"
        "workers: [{id: w, stature: 3.0, presence: [[0, 86400]]}]\n",
        "s.yaml",
    )
    assert s.duration == LIMITS["time"] and s.robot.start == (10_000.0, -10_000.0, 0.0)


def test_a_huge_duration_is_refused_with_its_maximum() -> None:
    (d,) = diagnostics_of("duration: 1.0e+300\n")
    assert d.message == "duration must be <= 86400 (the maximum time), got 1e+300"


@pytest.mark.parametrize(
    "scenario",
    ["robot: {start: [1.0e+308, 1.0, 0.8]}\n", "duration: 1.0e+300\n", "box: [1.0e+308, 0, 0.8]\n"],
)
def test_a_number_out_of_range_stops_the_run_before_it_starts(tmp_path: Path, scenario: str) -> None:
    path = tmp_path / "huge.yaml"
    path.write_text(scenario)
    args = ["run", str(PAPER / "experiment.xml"), "--backend", "sim", "--scenario", str(path), "--ticks", "50"]
    r = CliRunner().invoke(app, args)
    assert r.exit_code == 1, r.stdout + r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"{path}:1:") and "error[SIM009]" in lines[0], lines


# -- scenario errors come sorted by line and column (issue 13, item 21) ---------------------------


def test_parse_errors_are_sorted_by_line() -> None:
    # the duration is read first (the presence checks need it), yet it is reported in its place
    text = "period: -1\nrobt: 1\nduration: -5\n"
    assert [(d.code, d.span.line) for d in diagnostics_of(text)] == [("SIM004", 1), ("SIM002", 2), ("SIM004", 3)]


def test_unknown_task_errors_are_sorted_by_line() -> None:
    text = "workers:\n  - id: w\n    intentions: [{at: 1, claim: gear9}]\ntasks: {gear8: {position: [0, 0, 0]}}\n"
    assert [(d.code, d.span.line) for d in diagnostics_of(text)] == [("SIM005", 3), ("SIM005", 4)]


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("period: 1.0e-300\n", "duration / period is about 3e+302 root ticks, more than 1000000"),
        ("period: 0.00001\n", "duration / period is about 3e+07 root ticks, more than 1000000"),
        ("noise: '" + "x" * 5000 + "'\n", "noise must be a finite number, got 'xxxx"),
        ("seed: '" + "9" * 5000 + "'\n", "seed must be an integer, got '9999"),
    ],
)
def test_messages_say_numbers_compactly(text: str, words: str) -> None:
    """A period of 1e-300 printed a 300-digit tick count; a long value was echoed whole."""
    (d,) = diagnostics_of(text)
    assert words in d.message and len(d.message) < 200, d.message
