"""Ctrl-C and SIGTERM stop a run cleanly on every backend: the tree is halted (what runs is told to stop),
the trace ends ``halt_tree`` … ``blackboard``, ``end``, one line says so on stderr, the exit is 130 or 143.

Each test starts the real ``costbt`` command, waits until the run is under way (its trace has ticks),
sends the real signal and reads what the process left behind.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from costbt_dsl import Factory, NodeStatus, StatefulActionNode
from costbt_dsl.runtime.interrupt import Interrupted, exit_code, stop_signals
from costbt_dsl.runtime.runner import RunOptions, run
from costbt_dsl.runtime.trace import TraceWriter

COSTBT = str(Path(sys.executable).parent / "costbt")

FOREVER = """\
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <KeepRunningUntilFailure><Sleep msec="1000"/></KeepRunningUntilFailure>
  </BehaviorTree>
</root>
"""

#: A user's node that runs until halted; its halt writes a file (a robot told to stop), slowly.
HALT_NODES = """\
import os, time
from costbt_dsl import NodeStatus, StatefulActionNode


class Hold(StatefulActionNode):
    \"\"\"Runs until halted; the halt takes HALT_SECONDS and writes HALT_FILE.\"\"\"

    def on_start(self):
        return NodeStatus.RUNNING

    def on_running(self):
        return NodeStatus.RUNNING

    def on_halted(self):
        time.sleep(float(os.environ.get("HALT_SECONDS", "0")))
        with open(os.environ["HALT_FILE"], "a") as f:
            f.write("halted\\n")


def register(factory):
    factory.register(Hold)
"""

HOLD = """\
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence><Sleep msec="10"/><Hold/></Sequence>
  </BehaviorTree>
</root>
"""


def _start(args: list[str], trace: Path, env: dict[str, str] | None = None) -> subprocess.Popen[str]:
    """Start ``costbt run …`` and wait until its trace shows a root tick under way."""
    import os

    proc = subprocess.Popen(
        [COSTBT, "run", *args, "--trace", str(trace)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, **(env or {})},
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if trace.exists() and '"event":"tick","tick":3' in trace.read_text(encoding="utf-8"):
            return proc
        if proc.poll() is not None:
            out, err = proc.communicate()
            pytest.fail(f"the run ended before it was interrupted (rc {proc.returncode}): {out}{err}")
        time.sleep(0.02)
    proc.kill()
    pytest.fail("the run never started ticking")


def _events(trace: Path) -> list[dict[str, object]]:
    return [json.loads(line) for line in trace.read_text(encoding="utf-8").splitlines()]


def _assert_clean_stop(proc: subprocess.Popen[str], trace: Path, sig: signal.Signals) -> list[dict[str, object]]:
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + sig, (proc.returncode, out, err)
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith(f"costbt: interrupted by {sig.name} at tick "), err
    assert lines[0].endswith("every running node was halted")
    events = _events(trace)
    names = [e["event"] for e in events]
    assert names[-1] == "end" and names[-2] == "blackboard", names[-6:]
    last_halt_tree = len(names) - 1 - names[::-1].index("halt_tree")
    assert "halt" in names[last_halt_tree:], names[last_halt_tree:]
    end = events[-1]
    assert end["status"] == "RUNNING"  # the last root status: the tree was running when stopped
    ticked = max(int(e["tick"]) for e in events if e["event"] == "tick")  # type: ignore[call-overload]
    assert end["ticks"] == ticked
    assert f"at tick {ticked};" in lines[0]
    return events


@pytest.mark.parametrize(
    ("backend", "sig"),
    [("dry-run", signal.SIGINT), ("dry-run", signal.SIGTERM), ("sim", signal.SIGINT), ("sim", signal.SIGTERM)],
)
def test_a_signal_halts_the_tree_and_ends_the_trace(tmp_path: Path, backend: str, sig: signal.Signals) -> None:
    tree = tmp_path / "forever.xml"
    tree.write_text(FOREVER, encoding="utf-8")
    trace = tmp_path / "run.jsonl"
    proc = _start([str(tree), "--backend", backend, "--ticks", "1000000"], trace)
    proc.send_signal(sig)
    events = _assert_clean_stop(proc, trace, sig)
    halted = {e["node"] for e in events if e["event"] == "halt"}
    assert "KeepRunningUntilFailure" in halted  # (its Sleep too, unless it had just finished one)


def _start_hold(tmp_path: Path, halt_seconds: str = "0") -> tuple[subprocess.Popen[str], Path, Path]:
    """``costbt run`` of the HOLD tree with the user's Hold node, under way; the process, trace and marker."""
    (tmp_path / "hold_nodes.py").write_text(HALT_NODES, encoding="utf-8")
    tree = tmp_path / "hold.xml"
    tree.write_text(HOLD, encoding="utf-8")
    trace, marker = tmp_path / "run.jsonl", tmp_path / "halted.txt"
    proc = _start(
        [str(tree), "--nodes", str(tmp_path / "hold_nodes.py"), "--ticks", "1000000"],
        trace,
        {"HALT_FILE": str(marker), "HALT_SECONDS": halt_seconds},
    )
    return proc, trace, marker


def test_a_users_running_node_is_halted_before_the_process_exits(tmp_path: Path) -> None:
    proc, trace, marker = _start_hold(tmp_path)
    proc.send_signal(signal.SIGTERM)
    _assert_clean_stop(proc, trace, signal.SIGTERM)
    assert marker.read_text(encoding="utf-8") == "halted\n"


def test_a_second_signal_does_not_cut_the_halt_short(tmp_path: Path) -> None:
    proc, trace, marker = _start_hold(tmp_path, halt_seconds="1.5")
    proc.send_signal(signal.SIGINT)
    time.sleep(0.5)  # the halt is under way (it takes 1.5 s): a second Ctrl-C arrives
    proc.send_signal(signal.SIGINT)
    _assert_clean_stop(proc, trace, signal.SIGINT)
    assert marker.read_text(encoding="utf-8") == "halted\n"


def test_ctrl_c_while_the_command_starts_is_one_line_not_a_traceback(tmp_path: Path) -> None:
    tree = tmp_path / "forever.xml"
    tree.write_text(FOREVER, encoding="utf-8")
    proc = subprocess.Popen(
        [COSTBT, "run", str(tree), "--ticks", "1000000"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    time.sleep(0.25)  # the interpreter is up and importing costbt's commands
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, (out, err)
    assert "Traceback" not in err
    assert err.startswith("costbt: interrupted by SIGINT"), err


def test_run_turns_a_keyboard_interrupt_into_a_halted_outcome() -> None:
    """The library's run loop: an interrupt inside a tick halts the tree, writes halt_tree … end."""
    import io

    factory = Factory()
    halts: list[str] = []
    ticks: list[int] = []

    class Hold(StatefulActionNode):
        """Runs until halted."""

        def on_start(self) -> int:
            return NodeStatus.RUNNING

        def on_running(self) -> int:
            ticks.append(1)
            if len(ticks) == 3:  # the fourth root tick call: the signal lands inside the tick
                raise Interrupted(signal.SIGTERM)
            return NodeStatus.RUNNING

        def on_halted(self) -> None:
            halts.append("halted")

    factory.register(Hold)
    buf = io.StringIO()
    writer = TraceWriter(buf, "M", "dry-run", "once")
    tree = factory.create_tree_from_text(
        '<root BTCPP_format="4"><BehaviorTree ID="M"><Sequence><Hold/></Sequence></BehaviorTree></root>',
        "xml",
        observers=[writer],
    )
    outcome = run(tree.engine, RunOptions(ticks=10), writer)
    assert outcome.interrupted == signal.SIGTERM and outcome.error is None
    assert outcome.ticks == 4 and halts == ["halted"]
    names = [json.loads(line)["event"] for line in buf.getvalue().splitlines()]
    tail = names[names.index("halt_tree") :]
    assert tail[-2:] == ["blackboard", "end"] and tail.count("halt") == 2, tail  # Hold, then its Sequence


def test_interrupted_pickles_with_its_signal_for_worker_processes() -> None:
    import pickle

    again = pickle.loads(pickle.dumps(Interrupted(signal.SIGTERM)))
    assert isinstance(again, KeyboardInterrupt) and again.signum == signal.SIGTERM and str(again) == "SIGTERM"
    assert exit_code(signal.SIGINT) == 130 and exit_code(signal.SIGTERM) == 143


def test_stop_signals_restores_the_previous_handlers() -> None:
    before = signal.getsignal(signal.SIGTERM)
    with stop_signals():
        assert signal.getsignal(signal.SIGTERM) is not before
    assert signal.getsignal(signal.SIGTERM) is before


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_sweep_stops_on_a_signal_to_its_process_group(tmp_path: Path, sig: signal.Signals) -> None:
    """As a terminal's Ctrl-C (or systemd's stop) reaches every process: the workers and the command."""
    import os

    repo = Path(__file__).resolve().parents[2]
    proc = subprocess.Popen(
        [
            COSTBT,
            "sweep",
            str(repo / "trees" / "paper" / "experiment.xml"),
            "--backend",
            "sim",
            "--scenario",
            str(repo / "trees" / "paper" / "cooperative.scenario.yaml"),
            "--grid",
            "rho=0:1:0.005",
            "-j",
            "2",
            "-o",
            str(tmp_path / "sweep"),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    time.sleep(4)  # the workers are running points (201 points take far longer)
    assert proc.poll() is None, proc.communicate()
    os.killpg(proc.pid, sig)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + sig, (out, err)
    assert "Traceback" not in err
    assert err.strip().splitlines()[-1] == f"costbt: interrupted by {sig.name}", err


def test_a_run_that_ends_with_the_tree_running_halts_it_before_end(tmp_path: Path) -> None:
    """``--ticks`` ran out while a node runs: it is halted (as a shutdown halts it), then ``end``."""
    (tmp_path / "hold_nodes.py").write_text(HALT_NODES, encoding="utf-8")
    tree = tmp_path / "hold.xml"
    tree.write_text(HOLD, encoding="utf-8")
    trace, marker = tmp_path / "run.jsonl", tmp_path / "halted.txt"
    import os

    done = subprocess.run(
        [COSTBT, "run", str(tree), "--nodes", str(tmp_path / "hold_nodes.py"), "--ticks", "5", "--trace", str(trace)],
        capture_output=True,
        text=True,
        env={**os.environ, "HALT_FILE": str(marker)},
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "RUNNING after 5 tick(s)"
    assert marker.read_text(encoding="utf-8") == "halted\n"
    names = [e["event"] for e in _events(trace)]
    assert names[-1] == "end" and names[-2] == "blackboard"
    tail = names[names.index("halt_tree") :]
    assert tail.count("halt") == 2 and "tick" not in tail, tail  # Hold and its Sequence, after the 5th tick
    assert _events(trace)[-1] == {"event": "end", "ticks": 5, "status": "RUNNING"}


#: A node that raises while a slow-halting one runs beside it (under a Parallel).
RAISING_NODES = HALT_NODES.replace(
    "def register(factory):",
    '''class Boom(StatefulActionNode):
    """Raises on its third tick."""

    def on_start(self):
        self.n = 0
        return NodeStatus.RUNNING

    def on_running(self):
        self.n += 1
        if self.n == 3:
            raise RuntimeError("the gripper jammed")
        return NodeStatus.RUNNING

    def on_halted(self):
        pass


def register(factory):
    factory.register(Boom)''',
)

PARALLEL = """\
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Parallel success_count="2" failure_count="1"><Hold/><Sequence><Sleep msec="300"/><Boom/></Sequence></Parallel>
  </BehaviorTree>
</root>
"""


def test_a_signal_during_the_halt_after_an_error_does_not_cut_it_short(tmp_path: Path) -> None:
    """The halt after a node raised is held as the halt after a signal is: the error is reported, ``end`` written."""
    import os

    (tmp_path / "nodes.py").write_text(
        RAISING_NODES.replace("def register(factory):\n    factory.register(Hold)\n\n\n", "", 1), encoding="utf-8"
    )
    tree = tmp_path / "p.xml"
    tree.write_text(PARALLEL, encoding="utf-8")
    trace, marker = tmp_path / "run.jsonl", tmp_path / "halted.txt"
    proc = subprocess.Popen(
        [COSTBT, "run", str(tree), "--nodes", str(tmp_path / "nodes.py"), "--trace", str(trace)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "HALT_FILE": str(marker), "HALT_SECONDS": "2"},
    )
    deadline = time.monotonic() + 60
    while not (trace.exists() and '"event":"error"' in trace.read_text(encoding="utf-8")):
        assert time.monotonic() < deadline and proc.poll() is None, "the node never raised"
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)  # the halt (2 s in Hold.on_halted) is under way
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 4, (out, err)  # a node raised: its error decides the exit
    assert "error[RUN001]" in err and "the gripper jammed" in err and "Traceback" not in err
    assert marker.read_text(encoding="utf-8") == "halted\n"
    assert _events(trace)[-1]["event"] == "end"


def test_two_runs_may_both_trace_to_dev_null(tmp_path: Path) -> None:
    """A device is not locked (only regular trace files are): /dev/null serves any number of runs."""
    tree = tmp_path / "forever.xml"
    tree.write_text(FOREVER, encoding="utf-8")
    first = subprocess.Popen([COSTBT, "run", str(tree), "--ticks", "1000000", "--trace", "/dev/null"])
    try:
        time.sleep(1.5)
        second = subprocess.run(
            [COSTBT, "run", str(tree), "--ticks", "5", "--trace", "/dev/null"],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert second.returncode == 0, second.stderr
    finally:
        first.kill()
        first.wait(30)
