"""The sim backend end to end: determinism, the trace's task and agent events, the robot leaving a task
to the worker, leaves failing when the world says so, the programmatic session, and the cell alone."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import threading
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from costbt_backends.sim import SimBackend
from costbt_backends.sim.cell import CANCELLED, FAILED, RUNNING, SUCCEEDED, Cell, CellError
from costbt_backends.sim.scenario import parse_scenario_text
from costbt_backends.sim.session import Pacing, SimSession
from costbt_dsl.cli.app import app
from costbt_dsl.runtime.trace import TraceWriter

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "trees" / "paper"
Event = dict[str, Any]

ONE_TASK = """<root BTCPP_format="4" main_tree_to_execute="Main" xmlns:costbt="https://costbt.dev/xml/1">
  <BehaviorTree ID="Main">
    <Sequence>
      <MoveTo target="{target}"/>
      <Pick object="rotor"/>
      <MoveTo target="box"/>
      <Place object="rotor"/>
      <IsTaskDone task="rotor"/>
    </Sequence>
  </BehaviorTree>
  <costbt:Tasks>
    <costbt:Task id="rotor" position="2.0;0.0;0.8" weight="1.5" duration="20" mean_duration="robot:25"/>
  </costbt:Tasks>
</root>
"""


def cli(args: list[str]) -> Any:
    return CliRunner().invoke(app, args)


def run_sim(tmp_path: Path, doc: Path, scenario: str, *extra: str, code: int = 0) -> list[Event]:
    sc = tmp_path / "sc.yaml"
    sc.write_text(scenario)
    trace = tmp_path / "t.jsonl"
    r = cli(["run", str(doc), "--backend", "sim", "--scenario", str(sc), "--trace", str(trace), *extra])
    assert r.exit_code == code, r.stdout + r.stderr
    return [json.loads(line) for line in trace.read_text().splitlines()]


def one_task_doc(tmp_path: Path, target: str = "rotor") -> Path:
    doc = tmp_path / "one.xml"
    doc.write_text(ONE_TASK.replace("{target}", target))
    return doc


def tasks(events: list[Event]) -> list[tuple[str, str, str]]:
    return [(e["task"], e["agent"], e["phase"]) for e in events if e["event"] == "task"]


# -- determinism ----------------------------------------------------------------------------------


def test_same_scenario_and_seed_give_byte_identical_traces(tmp_path: Path) -> None:
    scenario = (PAPER / "cooperative.scenario.yaml").read_text().replace("seed: 0", "seed: 3\nnoise: 0.2")
    sc = tmp_path / "noisy.yaml"
    sc.write_text(scenario)
    outs = []
    for i in range(2):
        trace = tmp_path / f"run{i}.jsonl"
        cmd = [sys.executable, "-m", "costbt_dsl", "run", str(PAPER / "experiment.xml"), "--backend", "sim"]
        cmd += ["--scenario", str(sc), "--trace", str(trace)]
        done = subprocess.run(cmd, capture_output=True, text=True, check=False)
        assert done.returncode == 0, done.stderr
        outs.append(trace.read_bytes())
    assert outs[0] == outs[1] and len(outs[0]) > 10_000


def test_the_seed_changes_a_noisy_run_and_the_flag_wins(tmp_path: Path) -> None:
    scenario = (PAPER / "cooperative.scenario.yaml").read_text().replace("seed: 0", "seed: 3\nnoise: 0.3")
    done = {}
    for seed in ("1", "2"):
        events = run_sim(tmp_path, PAPER / "experiment.xml", scenario, "--seed", seed)
        done[seed] = [e["time"] for e in events if e["event"] == "task" and e["phase"] == "done"]
    assert done["1"] != done["2"]
    quiet = run_sim(tmp_path, PAPER / "experiment.xml", scenario.replace("noise: 0.3", "noise: 0"), "--seed", "1")
    exact = run_sim(tmp_path, PAPER / "experiment.xml", scenario.replace("noise: 0.3", "noise: 0"), "--seed", "2")
    assert tasks(quiet) == tasks(exact)


# -- the trace --------------------------------------------------------------------------------------


def test_agent_events_report_every_agent_at_tick_1_then_only_changes(tmp_path: Path) -> None:
    events = run_sim(tmp_path, PAPER / "experiment.xml", (PAPER / "cooperative.scenario.yaml").read_text())
    agents = [e for e in events if e["event"] == "agent"]
    assert [(e["agent"], e["tick"]) for e in agents[:2]] == [("robot", 1), ("worker", 1)]
    assert agents[0]["position"] == [0.5, 1.2, 0.8] and agents[0]["carrying"] is None
    last: dict[str, tuple[Any, Any]] = {}
    for e in agents:
        state = (e["position"], e["carrying"])
        assert last.get(e["agent"]) != state  # an event only for a change
        last[e["agent"]] = state
    # the worker stands still outside the cell until t = 8 s: no events for them in between
    worker_ticks = [e["tick"] for e in agents if e["agent"] == "worker"]
    assert worker_ticks[1] > 80
    carried = {e["carrying"] for e in agents if e["agent"] == "worker"}
    assert carried == {None, "rotor", "gear1"}
    assert set(e for e in agents[-1]) == {"event", "tick", "time", "agent", "position", "carrying"}


def test_the_blackboard_mirrors_the_cell(tmp_path: Path) -> None:
    events = run_sim(tmp_path, PAPER / "experiment.xml", (PAPER / "cooperative.scenario.yaml").read_text())
    bbs = [e["values"] for e in events if e["event"] == "blackboard"]
    assert bbs[0]["robot_position"] == [0.5, 1.2, 0.8] and bbs[0]["human_present"] is False
    assert bbs[0]["task_claims"] == {"gear2": "robot"} and bbs[0]["tasks_done"] == []
    assert bbs[-1]["tasks_done"] == ["gear2", "rotor", "gear1", "stator"] and bbs[-1]["task_claims"] == {}
    present = next(b for b in bbs if b["human_present"])
    assert present["human_position"] == [-0.8, 1.0, 0.0]
    assert present["human_landmarks"] == pytest.approx({"shoulder": 1.41, "waist": 1.03, "knee": 0.48})
    claimed = next(b for b in bbs if b["task_claims"].get("rotor") == "worker")
    assert claimed["task_claims"]["stator" if "stator" in claimed["task_claims"] else "gear2"] == "robot"


def test_scenario_task_positions_override_the_document(tmp_path: Path) -> None:
    base = "robot: {start: [0, 0, 0], speed: 1.0, pick_time: 1, place_time: 1}\nbox: [0, 1, 0]\n"
    moved = base + "tasks: {rotor: {position: [-3.0, 0.0, 0.8]}}\n"
    events = run_sim(tmp_path, one_task_doc(tmp_path), moved)
    arrived = [e for e in events if e["event"] == "agent" and e["agent"] == "robot"]
    assert [-3.0, 0.0, 0.0] in [e["position"] for e in arrived]
    r = next(e for e in events if e["event"] == "costs")["terms"]["R"]
    assert r == {"rotor": 1.0}
    plain = run_sim(tmp_path, one_task_doc(tmp_path), base)
    assert [2.0, 0.0, 0.0] in [e["position"] for e in plain if e["event"] == "agent"]


def test_duration_ends_a_run_that_does_not_finish(tmp_path: Path) -> None:
    events = run_sim(tmp_path, PAPER / "experiment.xml", "period: 0.5\nduration: 4\nbox: [1, 0, 0.8]\n")
    assert events[-1] == {"event": "end", "ticks": 9, "status": "RUNNING"}
    assert [e["time"] for e in events if e["event"] == "tick"][-1] == 4.0


# -- the robot and the worker ---------------------------------------------------------------------

COOP = (PAPER / "cooperative.scenario.yaml").read_text()


def test_a_worker_who_claims_the_robots_task_makes_it_abandon(tmp_path: Path) -> None:
    scenario = COOP.replace("presence: [[8.0, null]]", "presence: [[1.0, null]]").replace(
        "- {at: 9.0, claim: rotor}", "- {at: 2.0, claim: gear2}"
    )
    events = run_sim(tmp_path, PAPER / "experiment.xml", scenario)
    seq = tasks(events)
    assert seq[:2] == [("gear2", "robot", "claim"), ("gear2", "robot", "start")]
    claim = seq.index(("gear2", "worker", "claim"))
    assert seq[claim + 1 :][:1] == [("gear2", "worker", "start")]
    assert ("gear2", "robot", "abandon") in seq and ("gear2", "worker", "done") in seq
    assert ("gear2", "robot", "done") not in seq
    abandon = next(e for e in events if e["event"] == "task" and e["phase"] == "abandon")
    halted = [e["id"] for e in events if e["event"] == "halt" and e["tick"] == abandon["tick"]]
    assert {"MoveTo", "Pick"} & set(halted)  # the robot's action is halted cleanly


def test_a_claim_while_the_robot_carries_the_object_makes_it_put_it_down(tmp_path: Path) -> None:
    scenario = COOP.replace("presence: [[8.0, null]]", "presence: [[1.0, null]]").replace(
        "- {at: 9.0, claim: rotor}", "- {at: 5.0, claim: gear2}"
    )
    events = run_sim(tmp_path, PAPER / "experiment.xml", scenario)
    at = next(i for i, e in enumerate(events) if e["event"] == "task" and e["phase"] == "abandon")
    abandon = events[at]
    assert (abandon["task"], abandon["agent"]) == ("gear2", "robot")
    robot = [(i, e) for i, e in enumerate(events) if e["event"] == "agent" and e["agent"] == "robot"]
    held = [e for i, e in robot if i < at][-1]
    assert held["carrying"] == "gear2"
    # the put-down is reported in the abandon's tick, right after it (issue 13, item 14)
    put_down = next(e for i, e in robot if i > at)
    assert put_down["tick"] == abandon["tick"] and put_down["carrying"] is None
    assert put_down["position"] == held["position"]
    worker = [e for e in events if e["event"] == "agent" and e["agent"] == "worker"]
    picked = next(i for i, e in enumerate(worker) if e["carrying"] == "gear2")
    assert worker[picked - 1]["position"][:2] == put_down["position"][:2]  # picked up where it was put down
    assert ("gear2", "worker", "done") in tasks(events)
    assert events[-1]["status"] == "SUCCESS"


def test_pick_fails_when_the_worker_took_the_object(tmp_path: Path) -> None:
    scenario = (
        "robot: {start: [-2, 0, 0], speed: 0.5}\nbox: [0, 1, 0.8]\n"
        "workers:\n  - {id: w, presence: [[0, null]], enters_at: [2.0, 0.2, 0],\n"
        "     intentions: [{at: 0.5, claim: rotor}]}\n"
    )
    events = run_sim(tmp_path, one_task_doc(tmp_path), scenario, code=3)
    picks = [e["status"] for e in events if e["event"] == "leaf" and e["id"] == "Pick"]
    assert picks == ["FAILURE"] and events[-1]["status"] == "FAILURE"
    assert tasks(events)[:3] == [("rotor", "robot", "claim"), ("rotor", "robot", "start"), ("rotor", "w", "claim")]
    pick = next(e for e in events if e["event"] == "leaf" and e["id"] == "Pick")
    carried = [e for e in events if e["event"] == "agent" and e["agent"] == "w" and e["tick"] <= pick["tick"]]
    assert carried[-1]["carrying"] == "rotor"  # the worker has it when the robot tries to pick it


def test_nearest_free_policy_takes_the_closest_free_task(tmp_path: Path) -> None:
    scenario = COOP.replace(
        "    intentions:\n      - {at: 9.0, claim: rotor}\n      - {after: rotor, claim: gear1}\n",
        "    policy: nearest-free\n",
    )
    events = run_sim(tmp_path, PAPER / "experiment.xml", scenario)
    claims = [t for t, a, p in tasks(events) if a == "worker" and p == "claim"]
    assert claims[0] == "rotor"  # the closest to where the worker enters; gear2 is the robot's
    done = {t: a for t, a, p in tasks(events) if p == "done"}
    assert set(done) == {"gear1", "gear2", "rotor", "stator"} and done["gear2"] == "robot"


def test_an_unknown_move_target_stops_the_run_with_a_located_error(tmp_path: Path) -> None:
    sc = tmp_path / "sc.yaml"
    sc.write_text("box: [0, 1, 0]\n")
    doc = one_task_doc(tmp_path, target="kitchen")
    r = cli(["run", str(doc), "--backend", "sim", "--scenario", str(sc)])
    assert r.exit_code == 4
    assert f"{doc}:4:7: error[RUN001]" in r.stderr and "unknown target 'kitchen'" in r.stderr


def test_sim_leaves_need_no_node_model_but_other_unknown_ids_are_errors(tmp_path: Path) -> None:
    # the sim leaves are registered node types with their ports declared in Python (no model needed)
    assert {"PickAndPlace", "MoveTo", "IsHumanPresent"} <= {cls.node_id for cls in SimBackend().node_types()}
    doc = tmp_path / "bad.xml"
    doc.write_text(ONE_TASK.replace('<IsTaskDone task="rotor"/>', '<Teleport task="rotor"/>'))
    r = cli(["run", str(doc), "--backend", "sim"])
    assert r.exit_code == 1 and "Teleport" in r.stderr


# -- the session ----------------------------------------------------------------------------------


def session_trace(tmp_path: Path, name: str, drive: Any) -> list[Event]:
    path = tmp_path / name
    with path.open("w") as stream:
        writer = TraceWriter(stream, "Boxing", "sim", "once")
        session = SimSession.open(
            str(PAPER / "experiment.xml"), str(PAPER / "cooperative.scenario.yaml"), observer=writer
        )
        drive(session)
        writer.on_end(session.ticks, session.status)
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_a_session_steps_like_the_cli_run(tmp_path: Path) -> None:
    events = session_trace(tmp_path, "s.jsonl", lambda s: s.run())
    trace = tmp_path / "cli.jsonl"
    r = cli(
        ["run", str(PAPER / "experiment.xml"), "--backend", "sim"]
        + ["--scenario", str(PAPER / "cooperative.scenario.yaml"), "--trace", str(trace)]
    )
    assert r.exit_code == 0
    assert [json.loads(line) for line in trace.read_text().splitlines()] == events


def test_session_claims_from_another_thread_apply_at_the_next_tick(tmp_path: Path) -> None:
    def drive(s: SimSession) -> None:
        for _ in range(20):
            s.step()

        def phone() -> None:
            s.set_present("worker", True)
            s.claim("worker", "stator")

        t = threading.Thread(target=phone)
        t.start()
        t.join()
        assert s.snapshot().claims.get("stator") is None  # queued, not applied yet
        s.step()
        snap = s.snapshot()
        assert snap.tick == 21 and snap.claims["stator"] == "worker" and snap.human_present
        assert "stator" not in snap.plan and snap.robot_task == "gear2"
        s.run()
        assert s.finished and s.snapshot().status == "SUCCESS"
        assert set(s.snapshot().done) == {"gear1", "gear2", "rotor", "stator"}

    events = session_trace(tmp_path, "s.jsonl", drive)
    claim = next(e for e in events if e["event"] == "task" and e["agent"] == "worker" and e["phase"] == "claim")
    assert (claim["task"], claim["tick"]) == ("stator", 21)


def test_session_snapshot_has_costs_and_plan() -> None:
    s = SimSession.open(str(PAPER / "experiment.xml"), str(PAPER / "autonomous.scenario.yaml"))
    assert s.snapshot().tick == 0 and s.snapshot().status == "IDLE"
    s.step()
    snap = s.snapshot()
    assert snap.plan[0] == "gear1" and snap.robot_task == "gear1" and set(snap.costs) == set(snap.plan)
    assert min(snap.costs, key=snap.costs.__getitem__) == "gear1"


# -- the cell without a tree ----------------------------------------------------------------------


def make_cell(workers: str = "") -> Cell:
    scenario = parse_scenario_text(
        "robot: {start: [0, 0, 0], speed: 1.0, pick_time: 1, place_time: 1}\nbox: [0, 2, 0]\n" + workers, "c.yaml"
    )
    return Cell(scenario, {"a": (3.0, 0.0, 1.0), "b": (0.0, -1.0, 0.5)})


def test_the_cell_serves_actions_without_a_tree() -> None:
    cell = make_cell()
    seen: list[tuple[str, str, str]] = []
    cell.sink = lambda event, **f: seen.append((f["task"], f["agent"], f["phase"]))
    act = cell.start_action("pick_and_place", "a")
    assert cell.action_status(act) == RUNNING and cell.claims == {"a": "robot"}
    for _ in range(100):
        cell.step(0.1)
    # 3 m there, 1 s pick, √13 m to the box, 1 s place
    assert cell.action_status(act) == SUCCEEDED and cell.done == ["a"] and cell.claims == {}
    assert cell.robot_position == pytest.approx([0.0, 2.0, 0.0]) and cell.object_position("a") == [0.0, 2.0, 0.0]
    assert seen == [("a", "robot", "claim"), ("a", "robot", "start"), ("a", "robot", "done")]
    move = cell.start_action("move", "b")
    cell.step(1.0)
    assert cell.action_status(move) == RUNNING and cell.robot_position == pytest.approx([0.0, 1.0, 0.0])
    cell.cancel(move)
    assert cell.action_status(move) == CANCELLED and cell.robot_task is None
    assert seen[-1] == ("b", "robot", "abandon")
    cell.step(1.0)
    assert cell.robot_position == pytest.approx([0.0, 1.0, 0.0])  # stopped where it was


def test_the_cell_refuses_what_cannot_be_done() -> None:
    cell = make_cell()
    pick = cell.start_action("pick", "b")  # not there: 1 m away
    assert cell.action_status(pick) == FAILED and "out of reach" in cell.failure(pick)
    place = cell.start_action("place", "b")
    assert cell.action_status(place) == FAILED and "does not hold" in cell.failure(place)
    with pytest.raises(CellError, match="unknown action kind"):
        cell.start_action("fly", "a")
    with pytest.raises(CellError, match="unknown target"):
        cell.start_action("move", "moon")
    with pytest.raises(CellError, match="unknown worker"):
        cell.claim("nobody", "a")
    first = cell.start_action("move", "a")
    second = cell.start_action("move", "box")
    assert cell.action_status(first) == CANCELLED and cell.action_status(second) == RUNNING
    for bad in (float("nan"), float("inf"), -0.1):  # a NaN step would make every position NaN
        with pytest.raises(CellError, match="finite|backwards"):
            cell.step(bad)
    assert cell.time == 0.0 and all(math.isfinite(v) for v in cell.robot_position)


def test_cell_presence_and_claims() -> None:
    cell = make_cell("workers:\n  - {id: w, enters_at: [3, 1, 0], presence: [[1.0, 2.5]]}\n")
    assert not cell.human_present and cell.human_position is None
    cell.step(1.0)
    assert cell.human_present and cell.human_position == [3.0, 1.0, 0.0]
    assert cell.claim("w", "a") and cell.claims == {"a": "w"}
    cell.step(0.5)  # the worker starts on the claimed task at the end of the step …
    cell.step(0.5)  # … and walks towards the object at 1 m/s
    assert cell.agent_states()[1][1] == pytest.approx([3.0, 0.5, 0.0])
    cell.step(0.6)  # leaves at 2.5 s: the task is abandoned
    assert not cell.human_present and cell.claims == {} and cell.done == []
    cell.set_present("w", True)  # from now on the schedule is ignored
    cell.step(5.0)
    assert cell.human_present


def test_session_refuses_unknown_workers_and_tasks_at_once() -> None:
    s = SimSession.open(str(PAPER / "experiment.xml"), str(PAPER / "cooperative.scenario.yaml"))
    with pytest.raises(CellError, match="unknown worker 'bob'"):
        s.set_present("bob", True)
    with pytest.raises(CellError, match="unknown task 'gear9'"):
        s.claim("worker", "gear9")
    s.step()
    assert s.error is None and s.snapshot().claims == {"gear2": "robot"}


def test_the_robot_does_not_start_a_task_a_worker_holds() -> None:
    cell = make_cell("workers:\n  - {id: w, presence: [[0, null]]}\n")
    assert cell.claim("w", "a")
    act = cell.start_action("pick_and_place", "a")
    assert cell.action_status(act) == FAILED and "held by 'w'" in cell.failure(act)
    assert cell.robot_task is None and cell.claims == {"a": "w"}


def test_a_sim_leaf_without_its_port_is_a_located_error(tmp_path: Path) -> None:
    doc = tmp_path / "noport.xml"
    doc.write_text(
        '<root BTCPP_format="4" main_tree_to_execute="Main">\n  <BehaviorTree ID="Main">\n'
        "    <Sequence>\n      <MoveTo/>\n    </Sequence>\n  </BehaviorTree>\n</root>\n"
    )
    r = cli(["run", str(doc), "--backend", "sim"])
    assert r.exit_code == 1
    # the sim leaves declare their ports in Python: the validator warns as for a <TreeNodesModel>
    warned, failed = r.stderr.strip().splitlines()
    assert warned.startswith(f"{doc}:4:7: warning[PORT202]: MoveTo is missing its required port 'target'")
    assert failed == f"{doc}:4:7: error[BLD001]: 'MoveTo' needs the port 'target'"


def test_wall_pacing_gives_the_same_run_as_virtual_pacing() -> None:
    runs = []
    pacings: tuple[Pacing, ...] = ("virtual", "wall")
    for pacing in pacings:
        s = SimSession.open(str(PAPER / "experiment.xml"), str(PAPER / "cooperative.scenario.yaml"), pacing=pacing)
        s.speedup = 1e6  # a million simulated seconds per wall second: the test does not wait
        s.run()
        runs.append(s.snapshot())
    assert runs[0] == runs[1] and runs[0].status == "SUCCESS"


def test_a_worker_who_leaves_withdraws_every_claim() -> None:
    cell = make_cell("workers:\n  - {id: w, enters_at: [3, 1, 0], presence: [[0.0, 1.0]]}\n")
    seen: list[tuple[str, str, str]] = []
    cell.sink = lambda event, **f: seen.append((f["task"], f["agent"], f["phase"]))
    assert cell.claim("w", "a") and cell.claim("w", "b")
    cell.step(0.5)
    assert cell.claims == {"a": "w", "b": "w"}
    cell.step(0.5)  # gone at 1 s: the task under way and the queued one are given up
    assert cell.claims == {} and not cell.human_present
    assert seen == [
        ("a", "w", "claim"),
        ("b", "w", "claim"),
        ("a", "w", "start"),
        ("a", "w", "abandon"),
        ("b", "w", "abandon"),
    ]
    assert cell.object_position("a") == [3.0, 0.0, 1.0]  # not reached yet: it stays where it was


def test_after_the_worker_leaves_the_cost_model_uses_the_default_landmarks_again(tmp_path: Path) -> None:
    # a short worker (other ergonomic zones than the default landmarks) in the cell from 1 s to 2 s
    scenario = (
        COOP.replace("stature: 1.75", "stature: 1.2")
        .replace("presence: [[8.0, null]]", "presence: [[1.0, 2.0]]")
        .replace("- {at: 9.0, claim: rotor}\n", "")
        .replace("- {after: rotor, claim: gear1}\n", "")
        .replace("intentions:\n", "intentions: []\n")
    )
    events = run_sim(tmp_path, PAPER / "experiment.xml", scenario, "--ticks", "41")
    e_term = {e["tick"]: e["terms"]["E"] for e in events if e["event"] == "costs"}
    before, inside, after = e_term[1], e_term[16], e_term[41]
    assert inside != before  # the worker's own landmarks while they are in the cell …
    assert after == before  # … and the defaults again once nobody is (issue 13, item 15)
    bbs = {e["tick"]: e["values"] for e in events if e["event"] == "blackboard"}
    assert bbs[16]["human_landmarks"] is not None
    assert bbs[41].get("human_landmarks") is None
