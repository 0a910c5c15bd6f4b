"""The paper's cooperative experiment over real DDS: the robot process and the ros2 backend vs the sim.

The sim backend runs ``trees/paper/experiment.xml`` in ``cooperative.scenario.yaml``; then the robot
process (``python -m costbt_backends.ros2.robot``, its own process and DDS participant) serves the
same scenario's cell over loopback and the ros2 backend runs the same tree against it. Who finished
which task, in which order, must be the same.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from costbt_backends.ros2 import Ros2Backend
from costbt_dsl.backend import RunRequest
from costbt_dsl.loader import load
from costbt_dsl.runtime.runner import RunOptions
from costbt_dsl.runtime.status import SUCCESS

REPO = Path(__file__).resolve().parents[2]
TREE = REPO / "trees" / "paper" / "experiment.xml"
SCENARIO = REPO / "trees" / "paper" / "cooperative.scenario.yaml"
SPEED = 5.0  # virtual seconds per wall second
PERIOD = 0.02  # wall seconds per tick and per cell step: the scenario's 0.1 s at SPEED


def _sim_done_order(tmp_path: Path) -> list[tuple[str, str]]:
    trace = tmp_path / "sim.jsonl"
    cmd = [sys.executable, "-m", "costbt_dsl", "run", str(TREE), "--backend", "sim", "--scenario", str(SCENARIO)]
    done = subprocess.run([*cmd, "--trace", str(trace)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    events = [json.loads(line) for line in trace.read_text().splitlines()]
    return [(e["agent"], e["task"]) for e in events if e.get("event") == "task" and e.get("phase") == "done"]


def test_cooperative_experiment_through_the_robot_process(tmp_path: Path, domain: int) -> None:
    expected = _sim_done_order(tmp_path)
    assert expected == [("robot", "gear2"), ("worker", "rotor"), ("worker", "gear1"), ("robot", "stator")]
    robot = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "costbt_backends.ros2.robot",
            "--tree",
            str(TREE),
            "--scenario",
            str(SCENARIO),
            "--speed",
            str(SPEED),
            "--period",
            str(PERIOD),
        ],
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
        loaded = load(str(TREE), known_leaves=backend.leaf_names(RunRequest(RunOptions())))
        outcome = backend.run(loaded, RunRequest(RunOptions(ticks=6000, until_done=True, period=PERIOD)))
        assert outcome.status == SUCCESS
    finally:
        robot.terminate()
        out, err = robot.communicate(timeout=30)
    assert robot.returncode == 0, err
    lines = [line.split() for line in out.splitlines()]
    got = [(agent, task) for _t, phase, agent, task in lines if phase == "done"]
    assert got == expected


def _robot_cli(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    cmd = [sys.executable, "-m", "costbt_backends.ros2.robot", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=60, env=env or dict(os.environ))


def test_robot_process_user_errors_are_located_lines(tmp_path: Path, domain: int) -> None:
    missing = tmp_path / "missing.yaml"
    done = _robot_cli("--tree", str(TREE), "--scenario", str(missing))
    assert done.returncode == 1
    assert done.stderr.splitlines() == [
        f"{missing}:1:1: error[SIM001]: cannot read scenario: No such file or directory"
    ]
    bad_domain = {**os.environ, "ROS_DOMAIN_ID": "lab"}
    done = _robot_cli("--tree", str(TREE), "--scenario", str(SCENARIO), env=bad_domain)
    assert (done.returncode, done.stderr.splitlines()) == (
        1,
        ["$ROS_DOMAIN_ID:1:1: error[ROS101]: ROS_DOMAIN_ID='lab' is not an integer"],
    )
    done = _robot_cli("--tree", str(TREE), "--scenario", str(SCENARIO), "--speed", "0")
    assert done.returncode == 2 and "--speed must be > 0" in done.stderr
