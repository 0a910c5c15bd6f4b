"""Grid and seed syntax, point order, and the rules a sweep overrides."""

from __future__ import annotations

from pathlib import Path

import pytest

from costbt_dsl.diagnostics import DiagnosticError, render_concise
from costbt_dsl.ir.tasks import Weights
from costbt_dsl.loader import load
from costbt_dsl.sweep.grid import GridAxis, SweepPoint, expand, parse_grid, parse_seeds
from costbt_dsl.sweep.overrides import effective_schedule, override_weights, resolve_rules

REPO = Path(__file__).resolve().parents[2]
SIMULATION = REPO / "trees" / "paper" / "simulation.xml"
EXPERIMENT = REPO / "trees" / "paper" / "experiment.xml"


def errors(fn: object, *args: object) -> list[str]:
    with pytest.raises(DiagnosticError) as info:
        fn(*args)  # type: ignore[operator]
    return [render_concise(d) for d in info.value.diagnostics]


def test_lists_ranges_and_symbols() -> None:
    axes = parse_grid(["eta=0,0.5,1", "rho=0:1:0.25", "ξ = 0.1:0.3:0.1"])
    assert axes == (
        GridAxis("eta", (0.0, 0.5, 1.0)),
        GridAxis("rho", (0.0, 0.25, 0.5, 0.75, 1.0)),
        GridAxis("xi", (0.1, 0.2, 0.3)),
    )


def test_points_are_the_product_in_order_seeds_fastest() -> None:
    points = expand(parse_grid(["eta=0,1", "xi=0.5"]), parse_seeds("3:4"))
    assert points == [
        SweepPoint(0, (("eta", 0.0), ("xi", 0.5)), 3),
        SweepPoint(1, (("eta", 0.0), ("xi", 0.5)), 4),
        SweepPoint(2, (("eta", 1.0), ("xi", 0.5)), 3),
        SweepPoint(3, (("eta", 1.0), ("xi", 0.5)), 4),
    ]
    assert points[1].label() == "eta=0 xi=0.5 seed=4"
    assert parse_seeds("0, 2,5") == (0, 2, 5)


GRID_CASES: list[tuple[list[str], list[str]]] = [
    (["eta"], ["--grid:1:1: error[SWEEP001]: expected NAME=V1,V2,… or NAME=START:STOP:STEP, got 'eta'"]),
    (["eta=0,x,1"], ["--grid:1:7: error[SWEEP001]: value 'x' is not a number"]),
    (["eta=0", "rho=0:1:0"], ["--grid:2:9: error[SWEEP001]: step must be > 0, got 0"]),
    (["rho=1:0:0.5"], ["--grid:1:7: error[SWEEP001]: stop 0 is below start 1"]),
    (["rho=0:1"], ["--grid:1:5: error[SWEEP001]: a range is START:STOP:STEP, got '0:1'"]),
    (["xi=0.5,-1"], ["--grid:1:8: error[SWEEP001]: weights must be >= 0, got -1"]),
    (["xi=1,1"], ["--grid:1:4: error[SWEEP001]: 'xi' lists a value twice"]),
    (["xi="], ["--grid:1:4: error[SWEEP001]: no values for 'xi'"]),
    (["xi=inf"], ["--grid:1:4: error[SWEEP001]: value 'inf' is not a finite number"]),
    (["eta=0", "eta=1"], ["--grid:2:1: error[SWEEP001]: weight 'eta' is swept twice"]),
    # issue 13, item 17: weights are capped at 1e6 (as COST032), counts and numbers said compactly
    (["eta=1e308"], ["--grid:1:5: error[SWEEP001]: a weight is at most 1e+06, got 1e+308"]),
    (["rho=0:1e308:1e300"], ["--grid:1:7: error[SWEEP001]: a weight is at most 1e+06, got 1e+308"]),
    (["eta=0:1:1e-300"], ["--grid:1:5: error[SWEEP001]: the range has about 1e+300 values (at most 100000)"]),
    (["eta=-1e308:1:1"], ["--grid:1:5: error[SWEEP001]: weights must be >= 0, got -1e+308"]),
    (["eta=" + "x" * 5000], ["--grid:1:5: error[SWEEP001]: value '" + "x" * 39 + "…' is not a number"]),
    (
        ["rh=0,1"],
        ["--grid:1:1: error[SWEEP002]: unknown weight 'rh' (weights: eta, rho, xi, upsilon); did you mean 'rho'?"],
    ),
    (
        ["eta=a", "kappa=1"],
        [
            "--grid:1:5: error[SWEEP001]: value 'a' is not a number",
            "--grid:2:1: error[SWEEP002]: unknown weight 'kappa' (weights: eta, rho, xi, upsilon)",
        ],
    ),
]
SEED_CASES: list[tuple[str, list[str]]] = [
    ("0,a", ["--seeds:1:3: error[SWEEP005]: seed 'a' is not an integer >= 0"]),
    ("5:2", ["--seeds:1:3: error[SWEEP005]: last seed 2 is below the first 5"]),
    ("1:2:3", ["--seeds:1:1: error[SWEEP005]: a seed range is FIRST:LAST, got '1:2:3'"]),
    ("1,1", ["--seeds:1:1: error[SWEEP005]: a seed is listed twice"]),
    (
        "9" * 5000,
        ["--seeds:1:1: error[SWEEP005]: seed '" + "9" * 39 + "…' is above 9223372036854775807"],
    ),
    (
        "9223372036854775808",
        ["--seeds:1:1: error[SWEEP005]: seed '9223372036854775808' is above 9223372036854775807"],
    ),
    ("²", ["--seeds:1:1: error[SWEEP005]: seed '²' is not an integer >= 0"]),
    ("0:99999999999", ["--seeds:1:1: error[SWEEP005]: the seed range has more than 100000 seeds"]),
]


@pytest.mark.parametrize(("options", "expected"), GRID_CASES)
def test_grid_mistakes_are_located_on_the_option(options: list[str], expected: list[str]) -> None:
    assert errors(parse_grid, options) == expected


@pytest.mark.parametrize(("text", "expected"), SEED_CASES)
def test_seed_mistakes_are_located(text: str, expected: list[str]) -> None:
    assert errors(parse_seeds, text) == expected


def test_too_many_points_is_refused() -> None:
    axes = parse_grid(["eta=0:1:0.01", "rho=0:1:0.01", "xi=0:1:0.1"])
    assert errors(expand, axes, (0,)) == ["--grid:1:1: error[SWEEP001]: the grid has 112211 points (at most 100000)"]


# --- rules


def test_without_rule_every_conditional_rule_is_overridden() -> None:
    doc = load(str(SIMULATION)).document
    assert doc is not None
    original = effective_schedule(doc)
    assert original is not None and len(original.rules) >= 2 and all(r.when for r in original.rules)
    every = tuple(range(len(original.rules)))
    assert resolve_rules(doc, []) == every
    changed = effective_schedule(override_weights(doc, every, (("eta", 0.2), ("xi", 0.9))))
    assert changed is not None
    assert [r.weights for r in changed.rules] == [
        Weights(0.2, r.weights.rho, 0.9, r.weights.upsilon) for r in original.rules
    ]
    assert [r.when for r in changed.rules] == [r.when for r in original.rules]
    assert changed.default == original.default  # the robot-alone default keeps its own


def test_rules_by_name_and_the_default() -> None:
    doc = load(str(EXPERIMENT)).document
    assert doc is not None
    assert resolve_rules(doc, ["worker in the cell"]) == (0,)
    assert resolve_rules(doc, ["default"]) == (1,) == resolve_rules(doc, ["robot alone"])
    changed = effective_schedule(override_weights(doc, (1,), (("rho", 0.3),)))
    assert changed is not None and changed.default.weights.rho == 0.3 and changed.rules[0].weights.rho == 0.49


RULE_CASES = [
    (
        ["worker in the cel", "nope"],
        [
            "--rule:1:1: error[SWEEP003]: no rule named 'worker in the cel' in the weight schedule "
            "(rules: 'worker in the cell', 'robot alone')",
            "--rule:2:1: error[SWEEP003]: no rule named 'nope' in the weight schedule "
            "(rules: 'worker in the cell', 'robot alone')",
        ],
    )
]


@pytest.mark.parametrize(("names", "expected"), RULE_CASES)
def test_an_unknown_rule_is_located_on_the_option(names: list[str], expected: list[str]) -> None:
    doc = load(str(EXPERIMENT)).document
    assert errors(resolve_rules, doc, names) == expected


def test_a_document_without_a_schedule(tmp_path: Path) -> None:
    path = tmp_path / "plain.xml"
    path.write_text('<root BTCPP_format="4">\n<BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree>\n</root>\n')
    doc = load(str(path)).document
    expected = [f"{path}:1:1: error[SWEEP004]: the document has no weight schedule to sweep"]
    assert errors(resolve_rules, doc, []) == expected
    assert errors(override_weights, doc, (0,), ()) == expected
