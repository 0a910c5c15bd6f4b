"""The paper's experiments in the sim backend: the plans of Fig. 6 and 13, read from the JSONL trace.

Each test runs ``costbt run … --backend sim --scenario trees/paper/….scenario.yaml --trace T`` as
a user does and asserts what the paper's narrative says (Fusaro et al. 2021, §III and §IV).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from costbt_dsl.cli.app import app

REPO = Path(__file__).resolve().parents[1]
PAPER = REPO / "trees" / "paper"
Event = dict[str, Any]


def sim_trace(tmp_path: Path, tree: str, scenario: str) -> list[Event]:
    """Run the sim through the CLI and return the trace's events."""
    trace = tmp_path / f"{scenario}.jsonl"
    args = ["run", str(PAPER / f"{tree}.xml"), "--backend", "sim"]
    args += ["--scenario", str(PAPER / f"{scenario}.scenario.yaml"), "--trace", str(trace)]
    r = CliRunner().invoke(app, args)
    assert r.exit_code == 0, r.stdout + r.stderr
    events = [json.loads(line) for line in trace.read_text().splitlines()]
    assert events[-1]["event"] == "end" and events[-1]["status"] == "SUCCESS"
    return events


def plans(events: list[Event]) -> list[Event]:
    return [e for e in events if e["event"] == "plan"]


def tasks(events: list[Event], agent: str | None = None, phase: str | None = None) -> list[Event]:
    return [
        e
        for e in events
        if e["event"] == "task" and (agent is None or e["agent"] == agent) and (phase is None or e["phase"] == phase)
    ]


def first(events: list[Event], pred: Any) -> Event:
    return next(e for e in events if pred(e))


def is_subsequence(sub: list[str], seq: list[str]) -> bool:
    it = iter(seq)
    return all(x in it for x in sub)


def costs_at(events: list[Event], tick: int) -> Event:
    return first(events, lambda e: e["event"] == "costs" and e["tick"] == tick)


def worker_takes_laser(events: list[Event]) -> Event:
    return first(events, lambda e: e["event"] == "task" and e["agent"] == "worker" and e["phase"] == "claim")


# -- §III: the simulation, four weight settings ---------------------------------------------------

#: Per scenario: the robot's plan at t = 0 and the tasks the robot boxes, in order (examples/README.md).
SIMULATION_PLANS: dict[str, tuple[list[str], list[str]]] = {
    "simulation-duration": (["box1", "laser", "press", "box2"], ["box1", "press", "box2"]),
    "simulation-ergonomics": (["box1", "box2", "press", "laser"], ["box1", "box2", "press"]),
    "simulation-distance": (["press", "box2", "laser", "box1"], ["press", "box2", "box1"]),
    "simulation-mixed": (["press", "box1", "box2", "laser"], ["press", "box1", "box2"]),
}


def robot_sequence(events: list[Event]) -> list[str]:
    return [e["task"] for e in tasks(events, "robot", "done")]


def test_the_four_weight_settings_give_four_different_plans(tmp_path: Path) -> None:
    # issue 13, item 23: as in the paper's Fig. 6a-d, each weight setting makes the robot do the
    # tasks in another order; the worker always does the laser cutter
    seen: dict[str, tuple[list[str], list[str]]] = {}
    for scenario in SIMULATION_PLANS:
        events = sim_trace(tmp_path, "simulation", scenario)
        seen[scenario] = (plans(events)[0]["order"], robot_sequence(events))
        assert [e["task"] for e in tasks(events, "worker", "done")] == ["laser"]
    assert seen == SIMULATION_PLANS
    assert len({tuple(sequence) for _, sequence in seen.values()}) == 4
    assert len({tuple(first) for first, _ in seen.values()}) == 4


def test_duration_only_fastest_first_and_replanned_when_the_worker_takes_the_laser(tmp_path: Path) -> None:
    events = sim_trace(tmp_path, "simulation", "simulation-duration")
    c = costs_at(events, 1)
    assert c["weights"] == {"eta": 0.0, "rho": 0.0, "xi": 0.0, "upsilon": 1.0}
    t = c["terms"]["T"]
    fastest_first = sorted(t, key=t.get)
    assert plans(events)[0]["order"] == fastest_first
    assert fastest_first.index("laser") not in (0, 3)  # the laser is planned in the middle …
    claim = worker_takes_laser(events)
    assert claim["task"] == "laser"
    before = [p for p in plans(events) if p["tick"] < claim["tick"]][-1]
    replan = first(events, lambda e: e["event"] == "plan" and e["tick"] == claim["tick"])
    assert "laser" in before["order"] and "laser" not in replan["order"]  # … and leaves it when taken
    assert robot_sequence(events) == [x for x in fastest_first if x != "laser"]
    assert [e["task"] for e in tasks(events, "worker", "done")] == ["laser"]


def test_ergonomics_only_riskiest_for_the_worker_first(tmp_path: Path) -> None:
    events = sim_trace(tmp_path, "simulation", "simulation-ergonomics")
    c = costs_at(events, 1)
    assert c["weights"] == {"eta": 0.0, "rho": 0.0, "xi": 1.0, "upsilon": 0.0}
    e_term = c["terms"]["E"]  # 1 / lifting index: the lowest is the riskiest lift for a person
    riskiest = min(e_term, key=e_term.get)
    order = plans(events)[0]["order"]
    assert order[0] == riskiest and order == sorted(e_term, key=e_term.get)
    claim = worker_takes_laser(events)
    # the plan changes only when a task leaves it: the worker's laser, then each task the robot finished
    for p in plans(events)[1:]:
        assert is_subsequence(p["order"], order)
    assert any(p["tick"] == claim["tick"] and "laser" not in p["order"] for p in plans(events))
    assert tasks(events, "robot", "start")[0]["task"] == riskiest
    assert robot_sequence(events) == [x for x in order if x != "laser"]


def test_distance_farthest_from_the_worker_closest_to_the_robot_first(tmp_path: Path) -> None:
    events = sim_trace(tmp_path, "simulation", "simulation-distance")
    c = costs_at(events, 1)
    assert c["weights"] == {"eta": 0.51, "rho": 0.49, "xi": 0.0, "upsilon": 0.0}
    h, r = c["terms"]["H"], c["terms"]["R"]
    chosen = tasks(events, "robot", "start")[0]["task"]
    assert chosen == min(h, key=h.get)  # H = 1 / distance to the worker: the lowest is the farthest
    assert chosen == min(r, key=r.get)  # and the closest to the robot
    claim = worker_takes_laser(events)
    before = [p for p in plans(events) if p["tick"] < claim["tick"]][-1]
    at = first(events, lambda e: e["event"] == "plan" and e["tick"] == claim["tick"])
    assert "laser" in before["order"] and before["order"][-1] != "laser" and "laser" not in at["order"]
    assert any(not is_subsequence(p["order"], plans(events)[0]["order"]) for p in plans(events))  # re-ordered
    # once the press is boxed, box2 is cheaper on distances than box1 (the paper's "closest to the robot")
    pressed = first(events, lambda e: e["event"] == "task" and e["task"] == "press" and e["phase"] == "done")
    after = costs_at(events, pressed["tick"])["costs"]
    assert after["box2"] < after["box1"]
    assert robot_sequence(events) == ["press", "box2", "box1"]


def test_mixed_laser_planned_last_plan_never_updated_ends_with_box2(tmp_path: Path) -> None:
    events = sim_trace(tmp_path, "simulation", "simulation-mixed")
    assert costs_at(events, 1)["weights"] == {"eta": 0.51, "rho": 0.49, "xi": 0.6, "upsilon": 0.35}
    order = plans(events)[0]["order"]
    assert order[-1] == "laser"
    for p in plans(events):  # never re-ordered: tasks only leave the plan
        assert is_subsequence(p["order"], order), p
    robot_done = robot_sequence(events)
    assert robot_done == order[:-1] and robot_done[-1] == "box2"
    assert [e["task"] for e in tasks(events, "worker", "done")] == ["laser"]
    assert not tasks(events, "robot", "abandon")


# -- §IV: the experiments -------------------------------------------------------------------------


def test_autonomous_gear1_first_and_replanned_while_carrying(tmp_path: Path) -> None:
    events = sim_trace(tmp_path, "experiment", "autonomous")
    assert all(
        e["weights"] == {"eta": 0.0, "rho": 1.0, "xi": 0.0, "upsilon": 0.0} for e in events if e["event"] == "costs"
    )
    starts = tasks(events, "robot", "start")
    assert starts[0]["task"] == "gear1"
    first_plan = plans(events)[0]["order"]
    assert first_plan[0] == "gear1"
    # while the robot carries gear1 to the box, the plan is re-ordered …
    picked = first(events, lambda e: e["event"] == "agent" and e["agent"] == "robot" and e["carrying"] == "gear1")
    done = first(events, lambda e: e["event"] == "task" and e["task"] == "gear1" and e["phase"] == "done")
    during = [p for p in plans(events) if picked["tick"] <= p["tick"] < done["tick"]]
    assert during and any(not is_subsequence(p["order"], first_plan) for p in during)
    # … so the robot's next task is not the one planned second at the start
    assert starts[1]["task"] != first_plan[1]
    assert [e["task"] for e in tasks(events, phase="done")] == [s["task"] for s in starts]
    assert {e["agent"] for e in tasks(events)} == {"robot"}


def test_cooperative_worker_enters_and_takes_rotor_then_gear1(tmp_path: Path) -> None:
    events = sim_trace(tmp_path, "experiment", "cooperative")
    starts = tasks(events, "robot", "start")
    assert starts[0]["task"] == "gear2"  # alone: the closest part
    # the worker enters after the first pick: the weights switch on the tick they are detected
    picked = first(events, lambda e: e["event"] == "agent" and e["agent"] == "robot" and e["carrying"] == "gear2")
    present = first(events, lambda e: e["event"] == "blackboard" and e["values"]["human_present"])
    assert present["tick"] > picked["tick"]
    assert costs_at(events, present["tick"] - 1)["weights"] == {"eta": 0.0, "rho": 1.0, "xi": 0.0, "upsilon": 0.0}
    switched = costs_at(events, present["tick"])
    assert switched["weights"] == {"eta": 0.51, "rho": 0.49, "xi": 0.6, "upsilon": 0.0}
    # the stator becomes the cheapest task; of the paper's three reasons (far from the worker, near
    # the robot, the worst lift) the trace bears out only the ergonomic one: it is the worst lift,
    # but the task farthest from the robot, and gear1 is farther from the worker (issue 13, item 22)
    c = switched["costs"]
    assert min(c, key=c.get) == "stator"
    h, r, e_term = (switched["terms"][k] for k in "HRE")
    assert min(e_term, key=e_term.get) == "stator"
    assert max(r, key=r.get) == "stator"
    assert min(h, key=h.get) == "gear1"
    distances = {t: 0.51 * h[t] + 0.49 * r[t] for t in c}
    assert min(distances, key=distances.get) == "gear1"  # the distances alone would choose gear1
    plan_then = first(events, lambda e: e["event"] == "plan" and e["tick"] >= present["tick"])
    assert plan_then["order"][0] == "stator"
    # the worker takes the rotor on the phone, then gear1; the robot leaves both to them
    worker = [(e["task"], e["phase"]) for e in tasks(events, "worker")]
    assert worker == [
        ("rotor", "claim"),
        ("rotor", "start"),
        ("rotor", "done"),
        ("gear1", "claim"),
        ("gear1", "start"),
        ("gear1", "done"),
    ]
    claim_rotor = tasks(events, "worker", "claim")[0]
    assert claim_rotor["tick"] > present["tick"]
    # the robot places gear2, then the stator
    assert [e["task"] for e in tasks(events, "robot", "done")] == ["gear2", "stator"]
    assert [s["task"] for s in starts] == ["gear2", "stator"]
    assert not tasks(events, phase="abandon")
    # the robot heads for the stator while the worker boxes the rotor
    stator_start = tasks(events, "robot", "start")[1]
    rotor_done = first(events, lambda e: e["event"] == "task" and e["task"] == "rotor" and e["phase"] == "done")
    assert stator_start["tick"] < rotor_done["tick"]


@pytest.mark.parametrize("scenario", ["autonomous", "cooperative"])
def test_experiment_agents_are_reported(tmp_path: Path, scenario: str) -> None:
    events = sim_trace(tmp_path, "experiment", scenario)
    tick1 = [e for e in events if e["event"] == "agent" and e["tick"] == 1]
    expected = {"robot"} | ({"worker"} if scenario == "cooperative" else set())
    assert {e["agent"] for e in tick1} == expected
    for e in (e for e in events if e["event"] == "agent"):
        assert len(e["position"]) == 3 and all(round(v, 3) == v for v in e["position"])


# -- the examples ---------------------------------------------------------------------------------


def test_the_phone_session_example_runs_the_cooperative_experiment() -> None:
    done = subprocess.run(
        [sys.executable, str(REPO / "examples" / "phone_session.py")], capture_output=True, text=True, check=False
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1].endswith("done in order: gear2, rotor, gear1, stator")


def test_the_timeline_example_reads_a_trace(tmp_path: Path) -> None:
    sim_trace(tmp_path, "experiment", "cooperative")
    done = subprocess.run(
        [sys.executable, str(REPO / "examples" / "summarize_trace.py"), str(tmp_path / "cooperative.jsonl")],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert "    8.0 s  weights eta=0.51, rho=0.49, xi=0.6, upsilon=0" in lines
    assert "    9.0 s  worker  claim    rotor" in lines and lines[-1] == "end: SUCCESS after 245 ticks"
