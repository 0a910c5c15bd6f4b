"""The paper's trees over real DDS give the sim's ``task`` events and plans (issue 13, items 8 and 9).

For each tree and scenario the sim backend runs it in process; then the robot process (its own
process and DDS participant) serves the same scenario's cell over loopback and the ros2 backend runs
the same tree, with the same ``--scenario``, against it. The ``task`` events (who claimed, started,
abandoned and finished which task, in order), the plans of the cost-ordered node, and what the
scenario puts on the blackboard (``weight_setting``, the worker's ``human_landmarks``) and the
world leaves there at the end (``tasks_done``, ``task_claims``) must be the sim's.
"""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
import yaml

from costbt_backends.ros2 import Ros2Backend
from costbt_backends.sim.backend import SimBackend
from costbt_dsl.backend import RunRequest, backend_factory
from costbt_dsl.loader import load
from costbt_dsl.runtime.runner import RunOptions, RunOutcome
from costbt_dsl.runtime.status import SUCCESS
from costbt_dsl.runtime.trace import TraceWriter

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "trees" / "paper"
SPEED = 5.0  # virtual seconds per wall second of the robot's cell
PERIOD = 0.02  # wall seconds per tick and per cell step: the scenarios' 0.1 s at SPEED
#: The blackboard entries compared at the end of the run.
KEYS = ("weight_setting", "human_landmarks", "tasks_done", "task_claims", "human_present")

CASES = [
    ("experiment.xml", "cooperative.scenario.yaml"),
    ("simulation.xml", "simulation-distance.scenario.yaml"),
    ("simulation.xml", "simulation-duration.scenario.yaml"),
    ("simulation.xml", "simulation-ergonomics.scenario.yaml"),
    ("simulation.xml", "simulation-mixed.scenario.yaml"),
]


def _trace(text: str) -> tuple[list[tuple[str, str, str]], list[list[str]], dict[str, Any], list[str]]:
    """(task events, plans, the last blackboard, error messages) of a JSON Lines trace."""
    tasks: list[tuple[str, str, str]] = []
    plans: list[list[str]] = []
    board: dict[str, Any] = {}
    errors: list[str] = []
    for line in text.splitlines():
        e = json.loads(line)
        if e["event"] == "task":
            tasks.append((e["task"], e["agent"], e["phase"]))
        elif e["event"] == "plan":
            plans.append(e["order"])
        elif e["event"] == "blackboard":
            board = e["values"]
        elif e["event"] == "error":
            errors.append(e["message"])
    return tasks, plans, {k: board.get(k) for k in KEYS}, errors


def _sim(tree: Path, scenario: Path) -> tuple[RunOutcome, str]:
    backend = SimBackend()
    factory = backend_factory(backend)
    loaded = factory.load(str(tree))
    out = io.StringIO()
    writer = TraceWriter(out, loaded.main_tree or "", "sim", "once")
    outcome = backend.run(loaded, RunRequest(RunOptions(), scenario=str(scenario), factory=factory), writer)
    writer.flush()
    return outcome, out.getvalue()


def _ros2(tree: Path, scenario: Path, domain: int) -> tuple[RunOutcome, str]:
    cmd = [sys.executable, "-m", "costbt_backends.ros2.robot", "--tree", str(tree), "--scenario", str(scenario)]
    robot = subprocess.Popen(
        [*cmd, "--speed", str(SPEED), "--period", str(PERIOD)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ),
    )
    try:
        assert robot.stdout is not None
        ready = robot.stdout.readline()
        assert ready.startswith(f"robot ready on domain {domain}"), robot.stderr.read() if robot.stderr else ready
        backend = Ros2Backend()
        loaded = load(str(tree), known_leaves=backend.leaf_names(RunRequest(RunOptions())))
        out = io.StringIO()
        writer = TraceWriter(out, loaded.main_tree or "", "ros2", "once")
        request = RunRequest(
            RunOptions(ticks=20_000, until_done=True), scenario=str(scenario), extra={"period": PERIOD}
        )
        outcome = backend.run(loaded, request, writer)
        writer.flush()
    finally:
        robot.terminate()
        _out, err = robot.communicate(timeout=30)
    assert robot.returncode == 0, err
    return outcome, out.getvalue()


@pytest.mark.parametrize(("tree", "scenario"), CASES, ids=[s.split(".")[0] for _t, s in CASES])
def test_ros2_gives_the_sims_task_events_and_plans(tree: str, scenario: str, domain: int) -> None:
    sim_outcome, sim_text = _sim(PAPER / tree, PAPER / scenario)
    ros_outcome, ros_text = _ros2(PAPER / tree, PAPER / scenario, domain)
    assert (sim_outcome.status, ros_outcome.status) == (SUCCESS, SUCCESS), _trace(ros_text)[3]
    sim_tasks, sim_plans, sim_board, _ = _trace(sim_text)
    ros_tasks, ros_plans, ros_board, _ = _trace(ros_text)
    assert [p for p in sim_tasks if p[2] == "done"], "the sim finished no task"
    # The same events, and each agent's in the same order; between agents, two events of one moment
    # may reach the tree a tick apart over DDS (the robot process runs on the wall clock).
    assert sorted(ros_tasks) == sorted(sim_tasks)
    for agent in {a for _t, a, _p in sim_tasks}:
        assert [e for e in ros_tasks if e[1] == agent] == [e for e in sim_tasks if e[1] == agent], agent
    assert ros_plans == sim_plans
    assert ros_board == sim_board


def test_ros2_takes_the_workers_landmarks_from_the_scenario(tmp_path: Path, domain: int) -> None:
    """A short worker (``stature``) changes ``human_landmarks`` and so WISHA's E: the same as in the sim."""
    data = yaml.safe_load((PAPER / "cooperative.scenario.yaml").read_text("utf-8"))
    data["workers"][0]["stature"] = 1.55
    scenario = tmp_path / "short.scenario.yaml"
    scenario.write_text(yaml.safe_dump(data), "utf-8")
    _sim_outcome, sim_text = _sim(PAPER / "experiment.xml", scenario)
    _ros_outcome, ros_text = _ros2(PAPER / "experiment.xml", scenario, domain)
    sim_board, ros_board = _trace(sim_text)[2], _trace(ros_text)[2]
    assert sim_board["human_landmarks"] is not None
    assert sim_board["human_landmarks"]["shoulder"] != pytest.approx(1.41)
    assert ros_board == sim_board
    assert _trace(ros_text)[:2] == _trace(sim_text)[:2]
