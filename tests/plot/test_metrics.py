"""Run metrics from a trace: makespan, the worker's ergonomic load, travel, idle time (checked by hand)."""

from __future__ import annotations

import json
import math

import pytest
from sim_like import cooperative_lines

from costbt_dsl.cost.tables import wisha_tables
from costbt_dsl.cost.wisha import DEFAULT_LANDMARKS, Landmarks
from costbt_dsl.ir.tasks import Task
from costbt_dsl.plot.trace_model import parse_trace
from costbt_dsl.sweep.metrics import lifting_index, run_metrics

# The tasks the worker finishes in the hand-built trace, with the README's worked-example data.
GEAR1 = Task(
    "gear1", (2.0, 1.0, 1.5), 0.5, 20.0, (("robot", 24.0),), horizontal="moderate", lifts_per_minute=1, hours_per_day=2
)
ROTOR = Task(
    "rotor", (0.0, 0.9, 0.8), 1.5, 25.0, (("robot", 30.0),), horizontal="close", lifts_per_minute=1, hours_per_day=2
)
STATOR = Task(
    "stator",
    (2.0, 1.6, 0.4),
    3.5,
    25.0,
    (("robot", 28.0),),
    horizontal="far",
    twist=True,
    lifts_per_minute=1,
    hours_per_day=2,
)


def test_lifting_index_is_the_weight_over_the_adjusted_limit() -> None:
    # The tables hold the chart's pounds in kg (40 lb = 18.144 kg), hence rel=1e-3 against SPEC's rounded kg.
    tables = wisha_tables()
    # gear1: above the shoulder, moderate → 18.14 kg; 1/min for 2 h/day → 0.90.
    assert lifting_index(GEAR1, DEFAULT_LANDMARKS, tables) == pytest.approx(0.5 / (18.14 * 0.90), rel=1e-3)
    # stator: below the knee, far → 15.88 kg; twist 0.85.
    assert lifting_index(STATOR, DEFAULT_LANDMARKS, tables) == pytest.approx(3.5 / (15.88 * 0.85 * 0.90), rel=1e-3)
    # a taller worker: rotor at 0.8 m is then below the knee (31.75 kg close)
    assert lifting_index(ROTOR, Landmarks(1.6, 1.2, 0.85), tables) == pytest.approx(1.5 / (31.75 * 0.90), rel=1e-3)


def test_the_cooperative_trace_metrics() -> None:
    m = run_metrics(parse_trace(cooperative_lines()), [GEAR1, ROTOR, STATOR])
    assert m.makespan == 30.0
    assert m.robot_tasks == ("gear2", "stator") and m.worker_tasks == ("rotor", "gear1")
    assert m.ergonomic_load == pytest.approx(1.5 / (40.82 * 0.90) + 0.5 / (18.14 * 0.90), rel=1e-3)
    # robot: (0.5,1.2)→(0,1.4)→(1,0)→(2,1.6)→(1,0)
    robot = math.hypot(0.5, 0.2) + math.hypot(1.0, 1.4) + 2 * math.hypot(1.0, 1.6)
    worker = math.hypot(1.0, 0.1) + math.hypot(1.0, 0.9) + 2 * math.hypot(1.0, 1.0)
    assert m.robot_travel == pytest.approx(robot, abs=5e-3)
    assert m.worker_travel == pytest.approx(worker, abs=5e-3)
    # robot busy [1,4] [5,8] [20,30] of [0,30]; worker busy [6,12]∪[8,9]∪[13,18] of [5,30]
    assert m.robot_idle == pytest.approx(30 - 16)
    assert m.worker_idle == pytest.approx(25 - 11)


def test_without_the_document_there_is_no_ergonomic_load() -> None:
    assert run_metrics(parse_trace(cooperative_lines())).ergonomic_load is None


def test_the_workers_landmarks_come_from_the_blackboard() -> None:
    lines = list(cooperative_lines())
    last_bb = max(i for i, line in enumerate(lines) if '"blackboard"' in line)
    event = json.loads(lines[last_bb])
    event["values"]["human_landmarks"] = {"shoulder": 1.6, "waist": 1.2, "knee": 0.85}
    lines[last_bb] = json.dumps(event)
    m = run_metrics(parse_trace(lines), [GEAR1, ROTOR])
    tall = Landmarks(1.6, 1.2, 0.85)
    tables = wisha_tables()
    assert m.ergonomic_load == pytest.approx(lifting_index(ROTOR, tall, tables) + lifting_index(GEAR1, tall, tables))


def test_a_run_that_finishes_nothing_has_no_makespan_and_is_idle_throughout() -> None:
    start = '{"event":"start","version":1,"tree":"T","backend":"sim","tick_mode":"once"}'
    ticks = [json.dumps({"event": "tick", "tick": i, "time": float(i)}) for i in range(1, 6)]
    m = run_metrics(parse_trace([start, *ticks]))
    assert m.makespan is None and m.robot_idle == 5.0 and m.robot_travel == 0.0


def test_overlapping_work_counts_once() -> None:
    start = '{"event":"start","version":1,"tree":"T","backend":"sim","tick_mode":"once"}'

    def task(t: float, task: str, phase: str) -> str:
        return json.dumps({"event": "task", "tick": 1, "time": t, "task": task, "agent": "w", "phase": phase})

    events = [task(0, "a", "start"), task(1, "b", "start"), task(3, "a", "done"), task(4, "b", "done")]
    events += [task(6, "c", "start"), task(8, "c", "done")]
    m = run_metrics(parse_trace([start, *events]))
    assert m.makespan == 8.0 and m.idle["w"] == pytest.approx(8 - 4 - 2)
