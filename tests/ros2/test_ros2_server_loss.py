"""A robot lost mid-goal is seen within the server's liveliness lease, not the participant's (issue 13, item 13).

The server process runs with a participant lease of an hour, so DDS matching alone would keep it
"there" for the whole test after it is killed; the goal's leaf must still fail with "the action
server went away", because costbt's action server offers a liveliness lease of
``qos.SERVER_LEASE`` seconds on its writers and the client requires them alive.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
from pathlib import Path

from ros2_waits import WAIT

from costbt_backends.ros2 import Ros2Backend
from costbt_backends.ros2 import qos as ros_qos
from costbt_dsl.backend import RunRequest
from costbt_dsl.loader import load
from costbt_dsl.runtime.runner import RunObserver, RunOptions
from costbt_dsl.runtime.status import FAILURE

HERE = Path(__file__).resolve().parent
#: Ticks bounding the run (at 5 ms): far longer than the lease, far shorter than the participant's.
TICKS = int(6 * WAIT / 0.005)


def _long_lease(uri: str) -> str:
    """The tests' Cyclone configuration (the ``domain`` fixture's) with a participant lease of an hour."""
    assert "<Discovery>" in uri
    return uri.replace("<Discovery>", "<Discovery><LeaseDuration>3600s</LeaseDuration>", 1)


class KillWhenRunning(RunObserver):
    """Kills the server once it says a goal runs; records the goals' outcomes."""

    def __init__(self, server: subprocess.Popen[str], running: threading.Event) -> None:
        self.server = server
        self.running = running
        self.killed = False
        self.outcomes: list[tuple[object, object]] = []

    def on_tick(self, tick: int, time: float) -> None:
        if not self.killed and self.running.is_set():
            self.server.send_signal(signal.SIGKILL)
            self.server.wait(WAIT)
            self.killed = True

    def on_event(self, event: str, **fields: object) -> None:
        if event == "goal":
            self.outcomes.append((fields.get("outcome"), fields.get("reason")))


def test_a_killed_server_fails_the_running_goal(tmp_path: Path, domain: int) -> None:
    assert ros_qos.SERVER_LEASE < WAIT
    tree = tmp_path / "one.xml"
    tree.write_text(
        '<root BTCPP_format="4" main_tree_to_execute="One">'
        '<BehaviorTree ID="One"><PickAndPlace task="gear1"/></BehaviorTree></root>'
    )
    server = subprocess.Popen(
        [sys.executable, str(HERE / "hanging_server.py")],
        stdout=subprocess.PIPE,
        text=True,
        env={**os.environ, "CYCLONEDDS_URI": _long_lease(os.environ["CYCLONEDDS_URI"])},
    )
    running = threading.Event()
    try:
        assert server.stdout is not None
        assert server.stdout.readline().strip() == "ready"

        def watch() -> None:
            assert server.stdout is not None
            for line in server.stdout:
                if line.strip() == "running":
                    running.set()

        threading.Thread(target=watch, daemon=True).start()
        observer = KillWhenRunning(server, running)
        loaded = load(str(tree), known_leaves=Ros2Backend().leaf_names(RunRequest(RunOptions())))
        request = RunRequest(RunOptions(ticks=TICKS, until_done=True, period=0.005), extra={"halt_bound": 0.2})
        outcome = Ros2Backend().run(loaded, request, observer)
    finally:
        if server.poll() is None:
            server.kill()
        server.wait(WAIT)
    assert observer.killed
    assert outcome.status == FAILURE
    assert observer.outcomes == [("failed", "/costbt/execute_task: the action server went away while the goal ran")]
