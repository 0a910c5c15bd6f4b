"""The paper's trees in trees/paper/ run under their dry-run scripts as the paper describes."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from costbt_dsl.cli.app import app

REPO = Path(__file__).resolve().parents[1]
PAPER = REPO / "trees" / "paper"


def run_trace(tmp_path: Path, name: str) -> list[dict]:
    trace = tmp_path / f"{name}.jsonl"
    r = CliRunner().invoke(
        app,
        ["run", str(PAPER / f"{name}.xml"), "--script", str(PAPER / f"{name}.script.yaml"), "--trace", str(trace)],
    )
    assert r.exit_code == 0, r.stdout + r.stderr
    return [json.loads(line) for line in trace.read_text().splitlines()]


def by_tick(events: list[dict], kind: str) -> dict[int, dict]:
    return {e["tick"]: e for e in events if e["event"] == kind}


def test_experiment_weights_switch_on_the_tick_the_worker_is_detected(tmp_path: Path) -> None:
    events = run_trace(tmp_path, "experiment")
    costs = by_tick(events, "costs")
    assert costs[4]["weights"] == {"eta": 0.0, "rho": 1.0, "xi": 0.0, "upsilon": 0.0}
    assert costs[5]["weights"] == {"eta": 0.51, "rho": 0.49, "xi": 0.6, "upsilon": 0.0}


def test_experiment_plan_reorders_when_the_worker_enters_and_claims(tmp_path: Path) -> None:
    events = run_trace(tmp_path, "experiment")
    plans = by_tick(events, "plan")
    # alone: the closest part first (rho = 1), as in the paper's second experiment
    assert plans[1]["order"] == ["gear2", "rotor", "stator", "gear1"]
    # the worker is detected while gear2 is carried (still running): the stator becomes the cheapest
    assert plans[5]["order"][0] == "stator"
    # the worker claims the rotor on the phone: it leaves the robot's plan
    assert "rotor" in plans[7]["order"] and "rotor" not in plans[8]["order"]
    placed = [e["path"].split("/")[0] for e in events if e["event"] == "leaf" and e["id"] == "Place"]
    assert placed == ["pp_gear2", "pp_stator"]  # the worker did the rotor and gear1
    assert events[-1] == {"event": "end", "ticks": 20, "status": "SUCCESS"}


def test_experiment_costs_match_the_readme_example_order(tmp_path: Path) -> None:
    events = run_trace(tmp_path, "experiment")
    c = by_tick(events, "costs")[5]["costs"]
    assert sorted(c, key=c.get) == ["stator", "gear1", "rotor", "gear2"]


def test_simulation_mixed_weights_leave_the_laser_last(tmp_path: Path) -> None:
    events = run_trace(tmp_path, "simulation")
    plans = [e["order"] for e in events if e["event"] == "plan"]
    assert plans[0] == ["press", "box1", "box2", "laser"]  # Fig. 6d: the laser cutter planned last
    assert all(p[-1] == "laser" for p in plans if "laser" in p)
    assert by_tick(events, "costs")[1]["weights"] == {"eta": 0.51, "rho": 0.49, "xi": 0.6, "upsilon": 0.35}


@pytest.mark.parametrize("setting", [1, 2, 3, 4])
def test_simulation_every_weight_setting_runs_to_success(tmp_path: Path, setting: int) -> None:
    script = (PAPER / "simulation.script.yaml").read_text().replace("weight_setting: 4", f"weight_setting: {setting}")
    path = tmp_path / "s.yaml"
    path.write_text(script)
    trace = tmp_path / "t.jsonl"
    r = CliRunner().invoke(app, ["run", str(PAPER / "simulation.xml"), "--script", str(path), "--trace", str(trace)])
    assert r.exit_code == 0, r.stdout + r.stderr
    events = [json.loads(line) for line in trace.read_text().splitlines()]
    weights = next(e["weights"] for e in events if e["event"] == "costs")
    expected = {1: (0, 0, 0, 1), 2: (0, 0, 1, 0), 3: (0.51, 0.49, 0, 0), 4: (0.51, 0.49, 0.6, 0.35)}[setting]
    assert tuple(weights.values()) == expected
    # each setting plans the four tasks in its own order (the sim's plans at t = 0, examples/README.md)
    first_plans = {
        1: ["box1", "laser", "press", "box2"],
        2: ["box1", "box2", "press", "laser"],
        3: ["press", "box2", "laser", "box1"],
        4: ["press", "box1", "box2", "laser"],
    }
    assert next(e["order"] for e in events if e["event"] == "plan") == first_plans[setting]
