"""Halted ros2 leaves cancel their goals on the robot, boundedly; Ctrl-C during start-up is clean (issue 13, 11).

The lead turns SIGINT/SIGTERM into a tree halt for every backend; the ros2 part is that a halted
action leaf cancels its goal and waits, at most ``halt_bound`` s, for the robot's answer (a robot
that does not answer costs the bound, not a hang), that a run ended any way leaves no goal running,
and that a ``KeyboardInterrupt`` while the backend still waits for the robot propagates (after
leaving DDS) instead of being swallowed.
"""

from __future__ import annotations

import _thread
import os
import signal
import subprocess
import sys
import threading
from pathlib import Path
from typing import Any

import pytest
from ros2_waits import WAIT, MakeNode, wait_until

from costbt_backends.ros2 import Ros2Backend
from costbt_backends.ros2.action_client import ActionClient
from costbt_backends.ros2.action_server import ActionServer, ServerGoalHandle
from costbt_backends.ros2.interfaces import RosTypes
from costbt_backends.ros2.session import Ros2Session
from costbt_dsl.backend import RunRequest
from costbt_dsl.loader import load
from costbt_dsl.runtime.runner import RunObserver, RunOptions

HERE = Path(__file__).resolve().parent
ONE = (
    '<root BTCPP_format="4" main_tree_to_execute="One">'
    '<BehaviorTree ID="One"><PickAndPlace task="gear1"/></BehaviorTree></root>'
)


class Goals(RunObserver):
    """Records the ``goal`` events."""

    def __init__(self) -> None:
        self.goals: list[tuple[object, object]] = []

    def on_event(self, event: str, **fields: object) -> None:
        if event == "goal":
            self.goals.append((fields.get("outcome"), fields.get("reason")))


def _loaded(tmp_path: Path) -> Any:
    path = tmp_path / "one.xml"
    path.write_text(ONE)
    loaded = load(str(path), known_leaves=Ros2Backend().leaf_names(RunRequest(RunOptions())))
    assert loaded.ok, loaded.diagnostics
    return loaded


def _request(**extra: object) -> RunRequest:
    quick: dict[str, object] = {"discovery_grace": 0.05, "world_timeout": 0.05}
    return RunRequest(RunOptions(period=0.005), extra={**quick, **extra})


def test_halting_a_running_leaf_cancels_its_goal_on_the_robot(
    tmp_path: Path, make_node: MakeNode, types: RosTypes
) -> None:
    def execute(handle: ServerGoalHandle) -> None:
        handle.cancel_requested.wait(WAIT)
        handle.canceled(types.message(types.execute_task.result, success=False, message="stopped"))

    server = ActionServer(make_node("robot"), "/costbt/execute_task", types.execute_task, execute)
    observer = Goals()
    session = Ros2Session.open(_loaded(tmp_path), _request(halt_bound=WAIT), observer)
    try:
        assert wait_until(lambda: session.step() is not None and bool(server.goals()))
        assert session.halt() == []  # every goal answered the cancel within the bound
    finally:
        session.close()
    assert server.join(WAIT)
    assert [h.status.name for h in server.goals()] == ["CANCELED"]
    assert observer.goals == [("canceled", "halted")]


def test_a_robot_that_does_not_answer_the_cancel_costs_the_bound_not_a_hang(tmp_path: Path, domain: int) -> None:
    server = subprocess.Popen(
        [sys.executable, str(HERE / "hanging_server.py")], stdout=subprocess.PIPE, text=True, env=dict(os.environ)
    )
    observer = Goals()
    try:
        assert server.stdout is not None
        assert server.stdout.readline().strip() == "ready"
        session = Ros2Session.open(_loaded(tmp_path), _request(halt_bound=0.2), observer)
        try:
            session.step()
            assert server.stdout.readline().strip() == "running"
            server.send_signal(signal.SIGSTOP)  # frozen: matched, but answers nothing
            missed = session.halt()
        finally:
            session.close()
    finally:
        server.kill()
        server.wait(WAIT)
    assert len(missed) == 1
    assert observer.goals == [("cancel_unacknowledged", "halted; the cancel was not acknowledged")]


def test_ctrl_c_while_waiting_for_the_robot_propagates(
    tmp_path: Path, domain: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    """No server: the backend waits for it (here up to a minute); Ctrl-C ends the wait at once.

    The interrupt comes once the wait has begun (the real wait, observed), not after a fixed time: on a
    loaded machine a fixed 0.3 s could land before the wait (joining, building) or, once, never reach
    the main thread as KeyboardInterrupt, and the run then went on for the minute.
    """
    waiting = threading.Event()
    real_wait = ActionClient.wait_for_server

    def observed_wait(self: ActionClient, timeout: float, stop: threading.Event | None = None) -> bool:
        waiting.set()
        return real_wait(self, timeout, stop)

    monkeypatch.setattr(ActionClient, "wait_for_server", observed_wait)

    def interrupt_once_waiting() -> None:
        if waiting.wait(WAIT):
            threading.Event().wait(0.1)  # inside the wait's polling loop
            _thread.interrupt_main()

    # Ctrl-C as a plain Python program gets it. In full CI runs something earlier left SIGINT so that
    # interrupt_main did not raise (not found yet); a failure names the handler that was in force.
    found = signal.getsignal(signal.SIGINT)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        for start in (
            lambda: Ros2Backend().run(_loaded(tmp_path), _request(answer_timeout=12 * WAIT)),
            lambda: Ros2Session.open(_loaded(tmp_path), _request(answer_timeout=12 * WAIT)),
        ):
            waiting.clear()
            interrupter = threading.Thread(target=interrupt_once_waiting, daemon=True)
            interrupter.start()
            with pytest.raises(KeyboardInterrupt):
                start()
            interrupter.join(WAIT)
            assert waiting.is_set(), f"the wait never began (SIGINT's handler before the test: {found!r})"
    finally:
        signal.signal(signal.SIGINT, found if found is not None else signal.default_int_handler)


def test_ctrl_c_before_the_robot_process_steps_exits_130_without_a_traceback(domain: int) -> None:
    tree, scenario = (
        HERE.parents[1] / "trees/paper/experiment.xml",
        HERE.parents[1] / "trees/paper/cooperative.scenario.yaml",
    )
    code = (
        "import sys\n"
        "from costbt_backends.ros2 import robot\n"
        "robot.RobotProcess.__init__ = lambda *a, **k: (_ for _ in ()).throw(KeyboardInterrupt)\n"
        f"sys.exit(robot.main(['--tree', {str(tree)!r}, '--scenario', {str(scenario)!r}]))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, env=dict(os.environ)
    )
    assert (done.returncode, "Traceback" in done.stderr) == (130, False), done.stderr


@pytest.mark.parametrize("ticks", [1, 40])
def test_a_run_that_ends_with_a_goal_running_cancels_it(
    ticks: int, tmp_path: Path, make_node: MakeNode, types: RosTypes
) -> None:
    """``--ticks N`` ends the run with the leaf RUNNING, its goal answered or not yet: the robot must stop."""

    def execute(handle: ServerGoalHandle) -> None:
        handle.cancel_requested.wait(4 * WAIT)
        handle.canceled(types.message(types.execute_task.result, success=False, message="stopped"))

    server = ActionServer(make_node("robot"), "/costbt/execute_task", types.execute_task, execute)
    request = RunRequest(RunOptions(ticks=ticks, period=0.005), extra={"halt_bound": WAIT})
    Ros2Backend().run(_loaded(tmp_path), request)
    assert [h.status.name for h in server.goals()] == ["CANCELED"]
