"""``costbt serve --backend ros2`` over REAL DDS against the robot process (``python -m costbt_backends.ros2.robot``).

Each test gets its own ``ROS_DOMAIN_ID`` and the loopback-only, process-tagged ``CYCLONEDDS_URI``
of tests/ros2 (their ``domain`` fixture, imported), and starts the robot process on it with the
page's cell (tests/gui/serve.scenario.yaml: no scripted intentions) where the worker is in the
cell from the start, since on ros2 presence is the robot's to say. A claim from the page must be
published on ``/costbt/human/intention``, come back through the backend's world reader as the
trace's ``task`` claim, leave the plan, and reach the robot's simulated worker, who does the task;
stopping must halt the tree and cancel the robot's goal.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
import yaml

from costbt_backends.ros2 import Ros2Backend
from costbt_backends.ros2.session import UNKNOWN_DONER, intention_events
from costbt_backends.ros2.world import WorldSnapshot
from costbt_dsl.backend import RunRequest
from costbt_dsl.gui.app import ServeConfig, create_app
from costbt_dsl.gui.events import TraceFanout
from costbt_dsl.gui.live_state import LiveState
from costbt_dsl.gui.ros2_live import DEFAULT_WORKERS, PRESENCE_READ_ONLY, Ros2LiveSession
from costbt_dsl.gui.session_protocol import IntentionError
from costbt_dsl.gui.sessions import SessionOptions, open_session
from costbt_dsl.loader import Loaded, load
from costbt_dsl.runtime.runner import RunOptions
from tests.gui.conftest import EXPERIMENT, REPO, SCENARIO, TOKEN, TestClient
from tests.gui.test_serve_cli import ServeProcess, _run
from tests.ros2.conftest import domain  # noqa: F401 - the fixture: a private loopback DDS domain per test

#: Virtual seconds per wall second of the robot's cell, and its wall seconds per step.
SPEED = 2.0
ROBOT_PERIOD = 0.02
#: The robot's action leaves in trees/paper/experiment.xml.
ACTIONS = {"MoveTo", "Pick", "Place", "PickAndPlace"}
#: Upper bound (wall s) for anything these tests wait for; never asserted as a timing.
WAIT = 60.0
AUTH = {"X-Costbt-Token": TOKEN}


def _scenario(tmp_path: Path) -> Path:
    """tests/gui/serve.scenario.yaml with the worker in the cell from the start and a 0.02 s period."""
    data = yaml.safe_load(SCENARIO.read_text("utf-8"))
    data["period"] = ROBOT_PERIOD
    for worker in data["workers"]:
        assert "intentions" not in worker and "policy" not in worker
        worker["presence"] = [[0.0, None]]
    path = tmp_path / "ros2-serve.scenario.yaml"
    path.write_text(yaml.safe_dump(data), "utf-8")
    return path


class RobotProcess:
    """The robot process on the test's domain; its stdout (one line per task event) read on a thread."""

    def __init__(self, scenario: Path) -> None:
        self.proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "costbt_backends.ros2.robot",
                "--tree",
                str(EXPERIMENT),
                "--scenario",
                str(scenario),
                "--speed",
                str(SPEED),
                "--period",
                str(ROBOT_PERIOD),
            ],
            cwd=REPO,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        assert self.proc.stdout is not None
        ready = self.proc.stdout.readline()
        assert ready.startswith("robot ready on domain"), ready + self._stderr()
        self.lines: list[str] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            self.lines.append(line.strip())

    def _stderr(self) -> str:
        if self.proc.poll() is None:
            return ""
        return self.proc.stderr.read() if self.proc.stderr is not None else ""

    def events(self) -> list[tuple[str, str, str]]:
        """``(phase, agent, task)`` of every task event the robot's cell printed so far."""
        out = []
        for line in list(self.lines):
            _time, phase, agent, task = line.split()
            out.append((phase, agent, task))
        return out

    def stop(self) -> tuple[int, str]:
        """SIGTERM; the exit code and stderr."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        _out, err = self.proc.communicate(timeout=WAIT)
        self._reader.join(WAIT)
        return self.proc.returncode, err


@pytest.fixture
def scenario(tmp_path: Path) -> Path:
    """The page's cell with the worker present."""
    return _scenario(tmp_path)


@pytest.fixture
def robot(domain: int, scenario: Path) -> Iterator[RobotProcess]:  # noqa: F811 - the imported fixture
    """The robot process serving the cell on the test's domain; must exit 0 on SIGTERM."""
    proc = RobotProcess(scenario)
    try:
        yield proc
    finally:
        code, err = proc.stop()
    assert code == 0, err


def _loaded() -> Loaded:
    backend = Ros2Backend()
    loaded = load(str(EXPERIMENT), known_leaves=backend.leaf_names(RunRequest(RunOptions())))
    assert loaded.ok, loaded.diagnostics
    return loaded


def _trace(path: Path) -> list[dict[str, Any]]:
    """The trace's complete lines (a line still being written is left for the next read)."""
    text = path.read_text("utf-8")
    return [json.loads(line) for line in text[: text.rfind("\n") + 1].splitlines() if line.strip()]


def _wait(what: str, holds: Callable[[], bool]) -> None:
    deadline = time.monotonic() + WAIT
    while not holds():
        assert time.monotonic() < deadline, f"waited in vain for {what}"
        time.sleep(0.02)


def _claim_index(events: list[dict[str, Any]], task: str, agent: str, last: bool = False) -> int | None:
    found = None
    for i, e in enumerate(events):
        if e.get("event") == "task" and e.get("phase") == "claim" and e.get("task") == task and e.get("agent") == agent:
            if not last:
                return i
            found = i
    return found


def _plans_after(events: list[dict[str, Any]], i: int) -> list[list[str]]:
    return [list(e["order"]) for e in events[i + 1 :] if e.get("event") == "plan"]


def _robot_on_a_goal(events: list[dict[str, Any]]) -> bool:
    """At the last tick of ``events`` one of the robot's action leaves was RUNNING (its goal active)."""
    last = max((i for i, e in enumerate(events) if e.get("event") == "tick"), default=None)
    if last is None:
        return False
    return any(
        e.get("event") == "leaf" and e.get("id") in ACTIONS and e.get("status") == "RUNNING" for e in events[last:]
    )


def _a_task_to_claim(state: LiveState) -> str | None:
    """A task of the current plan the robot is not on (the plan's last), once the plan has two."""
    snap = state.snapshot(history=False)
    plan = snap["plan"]
    return plan[-1] if len(plan) >= 2 else None


# -- the world's changes as trace events (no DDS) ---------------------------------------------------


def test_intention_events_claim_abandon_done() -> None:
    before = WorldSnapshot(task_claims={"rotor": "worker", "gear1": "ann"}, tasks_done=("gear2",))
    after = WorldSnapshot(task_claims={"stator": "bob", "rotor": "worker"}, tasks_done=("gear2", "gear1", "x"))
    assert intention_events(before, after) == [
        {"task": "stator", "agent": "bob", "phase": "claim"},
        {"task": "gear1", "agent": "ann", "phase": "done"},
        {"task": "x", "agent": UNKNOWN_DONER, "phase": "done"},
    ]
    released = WorldSnapshot(task_claims={}, tasks_done=("gear2",))
    assert intention_events(before, released) == [
        {"task": "rotor", "agent": "worker", "phase": "abandon"},
        {"task": "gear1", "agent": "ann", "phase": "abandon"},
    ]
    moved = WorldSnapshot(task_claims={"rotor": "bob", "gear1": "ann"}, tasks_done=("gear2",))
    assert intention_events(before, moved) == [{"task": "rotor", "agent": "bob", "phase": "claim"}]
    assert intention_events(after, after) == []


# -- the app with the ros2 session, through Starlette's TestClient ----------------------------------


def test_a_claim_from_the_page_is_published_heard_planned_around_and_done_by_the_robots_worker(
    tmp_path: Path, robot: RobotProcess, scenario: Path
) -> None:
    loaded = _loaded()
    assert loaded.document is not None and loaded.main_tree is not None
    trace_path = tmp_path / "trace.jsonl"
    with open(trace_path, "w", encoding="utf-8") as tee:
        state = LiveState([t.id for t in loaded.document.task_list()], (), loaded.main_tree, "ros2")
        fanout = TraceFanout(state, tee)
        session = open_session("ros2", loaded, SessionOptions(scenario=str(scenario)), fanout)
        assert isinstance(session, Ros2LiveSession)
        assert session.info.backend == "ros2" and session.info.workers == ("worker",)
        assert session.info.tasks == ("gear1", "gear2", "rotor", "stator")
        state.workers = session.info.workers
        state.presence_settable = session.info.presence_settable
        app = create_app(session, fanout, None, ServeConfig(token=TOKEN, claim_rate=100.0, claim_burst=100))
        with TestClient(app, base_url="http://127.0.0.1:8000", client=("127.0.0.1", 51000)) as client:
            _wait("a plan of two tasks or more", lambda: _a_task_to_claim(state) is not None)
            task = _a_task_to_claim(state)
            assert task is not None
            resp = client.post("/api/claim", json={"worker": "worker", "task": task}, headers=AUTH)
            assert resp.status_code == 202, resp.text
            assert client.post("/api/claim", json={"worker": "worker", "task": task}).json()["error"] == (
                "already-claimed"
            )
            # a claim can be given back on ros2 too: a RELEASE the robot's worker acts on (abandon), then claimed again
            assert client.get("/api/state").json()["releasable"] is True
            _wait("the claim in the trace", lambda: _claim_index(_trace(trace_path), task, "worker") is not None)
            release = client.post("/api/release", json={"worker": "worker", "task": task}, headers=AUTH)
            assert release.status_code == 202, release.text
            _wait(
                "the release in the trace",
                lambda: any(
                    e["event"] == "task" and e["task"] == task and e["agent"] == "worker" and e["phase"] == "abandon"
                    for e in _trace(trace_path)
                ),
            )
            _wait("the claim gone", lambda: task not in client.get("/api/state").json()["claims"])
            _wait("the robot's worker to give it back", lambda: ("abandon", "worker", task) in robot.events())
            resp = client.post("/api/claim", json={"worker": "worker", "task": task}, headers=AUTH)
            assert resp.status_code == 202, resp.text
            phases = [e["phase"] for e in _trace(trace_path) if e["event"] == "task" and e["task"] == task]
            assert phases[: phases.index("abandon")].count("claim") == 1, phases  # heard twice: one claim event
            # the backend's own world reader heard the published claim: the trace's claim, then plans without it
            _wait("the claim in the trace", lambda: _claim_index(_trace(trace_path), task, "worker") is not None)
            _wait(
                "a plan after the claim",
                lambda: _plans_after(_trace(trace_path), _claim_index(_trace(trace_path), task, "worker") or 0) != [],
            )
            # the robot process heard it too: its worker takes the task and finishes it
            _wait("the robot's worker to finish the task", lambda: ("done", "worker", task) in robot.events())
            _wait("the done task in the trace", lambda: task in state.snapshot(history=False)["done"])
            assert state.snapshot(history=False)["claims"][task] == "worker"
            _wait("the robot on a goal", lambda: _robot_on_a_goal(_trace(trace_path)))
        # leaving the client stops the app: the tree is halted between two ticks and its goals canceled
        assert not session.running
    events = _trace(trace_path)
    i = _claim_index(events, task, "worker", last=True)  # the claim made again after giving it back
    assert i is not None
    claim = events[i]
    assert claim["event"] == "task" and claim["tick"] >= 1
    assert all(task not in plan for plan in _plans_after(events, i))
    assert any(task in e["order"] for e in events[:i] if e.get("event") == "plan")
    done = [e for e in events if e.get("event") == "task" and e.get("phase") == "done"]
    assert [(e["task"], e["agent"]) for e in done] == [(task, "worker")]
    names = [e["event"] for e in events]
    assert names[0] == "start" and events[0]["backend"] == "ros2"
    assert names[-1] == "end"
    halt_at = names.index("halt_tree")
    assert names[halt_at:][-2:] == ["blackboard", "end"]
    assert "tick" not in names[halt_at:]
    # the robot still had tasks (its three take it far longer than the worker's one): its goal was
    # canceled, the server acknowledged, and the robot's cell dropped the task
    assert state.root == "RUNNING" and _robot_on_a_goal(events[:halt_at])
    goals = [e for e in events[halt_at:] if e["event"] == "goal"]
    assert [g["outcome"] for g in goals] == ["canceled"], goals
    halted = [e["path"] for e in events[halt_at:] if e["event"] == "halt"]
    assert goals[0]["node"] in halted
    _wait("the robot to drop its task", lambda: any(e[:2] == ("abandon", "robot") for e in robot.events()))
    robot_events = robot.events()
    assert ("claim", "worker", task) in robot_events
    assert not [e for e in robot_events if e[1] == "worker" and e[2] != task]


def test_presence_is_the_robots_to_say_and_unknown_ids_are_refused(tmp_path: Path, robot: RobotProcess) -> None:
    loaded = _loaded()
    with open(tmp_path / "trace.jsonl", "w", encoding="utf-8") as tee:
        assert loaded.main_tree is not None
        fanout = TraceFanout(LiveState(["gear1", "gear2", "rotor", "stator"], (), loaded.main_tree, "ros2"), tee)
        session = open_session("ros2", loaded, SessionOptions(), fanout)
        try:
            assert session.info.workers == DEFAULT_WORKERS
            with pytest.raises(IntentionError, match="robot's sensors"):
                session.set_present("worker", True)
            with pytest.raises(IntentionError, match="unknown worker 'bob'"):
                session.set_present("bob", True)
            with pytest.raises(IntentionError, match="unknown task 'lid'"):
                session.claim("worker", "lid")
            assert "robot's sensors" in PRESENCE_READ_ONLY
            assert session.step()  # one tick by hand: the world as the robot's sensors say
        finally:
            session.stop()
    events = _trace(tmp_path / "trace.jsonl")
    board = [e for e in events if e["event"] == "blackboard"][0]["values"]
    assert board["human_present"] is True  # the scenario's worker is in from the start
    assert [e["event"] for e in events][-1] == "end"


# -- the command as a user runs it ----------------------------------------------------------------


def test_costbt_serve_backend_ros2_claim_then_ctrl_c(tmp_path: Path, robot: RobotProcess, scenario: Path) -> None:
    trace = tmp_path / "serve.jsonl"
    proc = ServeProcess(
        str(EXPERIMENT), "--backend", "ros2", "--scenario", str(scenario), "--port", "0", "--trace", str(trace)
    )
    try:
        url = proc.wait_url()
        assert "on ros2; workers: worker" in "".join(proc.lines)
        with httpx.Client(base_url=url.rstrip("/"), timeout=10) as c:
            task: str | None = None

            def pick() -> bool:
                nonlocal task
                plan = c.get("/api/state").json()["plan"]
                task = plan[-1] if len(plan) >= 2 else None
                return task is not None

            _wait("a plan of two tasks or more", pick)
            assert task is not None
            resp = c.post("/api/claim", json={"worker": "worker", "task": task})
            assert resp.status_code == 202, resp.text
            _wait("the claim in the state", lambda: c.get("/api/state").json()["claims"].get(task) == "worker")
        code, out, err = proc.stop(signal.SIGINT)
    finally:
        proc.kill()
    assert code == 0, err
    assert "Traceback" not in err
    events = _trace(trace)
    ended = any(e["event"] == "root" and e["status"] in ("SUCCESS", "FAILURE") for e in events)
    assert ("stopped: the run had ended after" if ended else "stopped: the tree was halted after") in out
    i = _claim_index(events, task, "worker")
    assert i is not None
    names = [e["event"] for e in events]
    assert "halt_tree" in names[i:] and names[-1] == "end"


def test_ros2_user_mistakes_are_located_lines(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    bad = tmp_path / "bad.scenario.yaml"
    bad.write_text("period: 0.1\nworkers:\n  - id: human\n    speed: -1\n", "utf-8")
    r = _run(str(EXPERIMENT), "--backend", "ros2", "--scenario", str(bad), "--port", "0")
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert r.stderr.splitlines() == [f"{bad}:4:12: error[SIM004]: worker 'human' speed must be > 0, got -1"], r.stderr

    monkeypatch.setenv("ROS_DOMAIN_ID", "lab")
    r = _run(str(EXPERIMENT), "--backend", "ros2", "--port", "0")
    assert (r.returncode, r.stderr.splitlines()) == (
        1,
        ["$ROS_DOMAIN_ID:1:1: error[ROS101]: ROS_DOMAIN_ID='lab' is not an integer"],
    )
