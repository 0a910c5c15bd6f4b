"""``costbt serve`` as a user runs it: a real process (a Typer app holding the command, through ``python -c``).

Ctrl-C (SIGINT) and SIGTERM halt the tree, end the trace with ``halt_tree`` … ``end`` and exit 0;
user mistakes are one line and exit 1 or 2, never a traceback.
"""

from __future__ import annotations

import json
import os
import re
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import IO

import httpx
import pytest

from tests.gui.conftest import EXPERIMENT, REPO, SCENARIO, lan_address

#: The command inside a Typer app of the test's own (cli/app.py registers it for users).
PROGRAM = (
    "import typer; from costbt_dsl.cli.serve import serve; "
    "app = typer.Typer(add_completion=False, pretty_exceptions_enable=False); app.command()(serve); app()"
)
URL = re.compile(r"worker page:\s+(http://\S+)")


class ServeProcess:
    """``costbt serve`` in a subprocess; stdout is read line by line until the worker page's URL."""

    def __init__(self, *args: str) -> None:
        env = {**os.environ, "PYTHONUNBUFFERED": "1"}
        self.proc = subprocess.Popen(
            [sys.executable, "-c", PROGRAM, *args],
            cwd=REPO,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
        )
        self.lines: list[str] = []

    def wait_url(self, timeout: float = 60.0) -> str:
        """The worker page's URL, once the whole announcement is printed."""
        assert self.proc.stdout is not None
        deadline = time.monotonic() + timeout
        url = None
        while time.monotonic() < deadline:
            line = self.proc.stdout.readline()
            if not line:
                raise AssertionError(f"serve ended early: {self.proc.wait()} {self.stderr()}")
            self.lines.append(line)
            m = URL.search(line)
            if m:
                url = m.group(1)
            if line.startswith("Ctrl-C halts the tree") and url is not None:
                return url
        raise AssertionError("no URL printed")

    def stderr(self) -> str:
        """What it wrote to stderr (once it has ended)."""
        err: IO[str] | None = self.proc.stderr
        return err.read() if err is not None and self.proc.poll() is not None else ""

    def stop(self, sig: int) -> tuple[int, str, str]:
        """Send ``sig``; the exit code, the rest of stdout, stderr."""
        self.proc.send_signal(sig)
        out, err = self.proc.communicate(timeout=60)
        return self.proc.returncode, "".join(self.lines) + out, err

    def kill(self) -> None:
        """Make sure the process is gone."""
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(30)


@pytest.fixture
def serve_args(tmp_path: Path) -> list[str]:
    """The experiment and the test cell, any free port, a trace file."""
    return [
        str(EXPERIMENT),
        "--scenario",
        str(SCENARIO),
        "--port",
        "0",
        "--speed",
        "5",
        "--trace",
        str(tmp_path / "serve.jsonl"),
    ]


@pytest.fixture
def started(serve_args: list[str]) -> Iterator[tuple[ServeProcess, str]]:
    """A running ``costbt serve`` on loopback and its worker page's URL."""
    p = ServeProcess(*serve_args)
    try:
        yield p, p.wait_url()
    finally:
        p.kill()


def _trace(path: Path) -> list[dict[str, object]]:
    return [json.loads(line) for line in path.read_text("utf-8").splitlines()]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["ctrl-c", "sigterm"])
def test_a_signal_halts_the_tree_and_exits_0(started: tuple[ServeProcess, str], tmp_path: Path, sig: int) -> None:
    proc, url = started
    assert url.startswith("http://127.0.0.1:") and "token=" not in url
    base = url.rstrip("/")
    with httpx.Client(base_url=base, timeout=10) as c:
        deadline = time.monotonic() + 30
        while c.get("/api/state").json()["robot"]["task"] is None:
            assert time.monotonic() < deadline, "the robot never started a task"
            time.sleep(0.1)
        assert c.post("/api/presence", json={"worker": "worker", "present": True}).status_code == 202
        assert c.post("/api/claim", json={"worker": "worker", "task": "stator"}).status_code == 202
        # an open event stream must not hold the shutdown up
        with c.stream("GET", "/api/events") as stream:
            lines = stream.iter_lines()
            assert next(lines).startswith("retry:")
            code, out, err = proc.stop(sig)
    assert code == 0, (out, err)
    assert "Traceback" not in err
    assert re.search(r"stopped: the tree was halted after \d+ tick\(s\)", out)
    events = _trace(tmp_path / "serve.jsonl")
    assert events[0]["event"] == "start" and events[0]["backend"] == "sim"
    names = [e["event"] for e in events]
    assert names[-1] == "end"
    last_halt = len(names) - 1 - names[::-1].index("halt_tree")
    after = events[last_halt + 1 : -1]
    assert {e["event"] for e in after} <= {"halt", "status", "task", "blackboard"} and after[-1][
        "event"
    ] == "blackboard"
    assert [e for e in after if e["event"] == "halt"], "the robot's running action was halted"
    assert all(e["phase"] == "abandon" and e["agent"] == "robot" for e in after if e["event"] == "task")
    assert any(e["event"] == "task" and e.get("agent") == "worker" and e.get("task") == "stator" for e in events)


def test_a_run_that_ended_by_itself_says_so_when_the_server_stops(tmp_path: Path) -> None:
    """The run ran out of time before the signal: the last line says the run had ended, not that Ctrl-C halted it."""
    short = tmp_path / "short.scenario.yaml"
    short.write_text(SCENARIO.read_text("utf-8").replace("duration: 3600", "duration: 2"), "utf-8")
    p = ServeProcess(str(EXPERIMENT), "--scenario", str(short), "--port", "0", "--speed", "20")
    try:
        base = p.wait_url().rstrip("/")
        with httpx.Client(base_url=base, timeout=10) as c:
            deadline = time.monotonic() + 60
            while not c.get("/api/state").json()["over"]:
                assert time.monotonic() < deadline, "the run never ended"
                time.sleep(0.1)
        code, out, err = p.stop(signal.SIGTERM)
    finally:
        p.kill()
    assert code == 0 and "Traceback" not in err, err
    assert re.search(r"stopped: the run had ended after \d+ tick\(s\)", out), out


def test_a_lan_bind_prints_the_token_url_and_a_qr_code(tmp_path: Path) -> None:
    addr = lan_address()
    if addr is None:
        pytest.fail("this machine has no non-loopback IPv4 address (hostname -I) to bind to")
    p = ServeProcess(str(EXPERIMENT), "--scenario", str(SCENARIO), "--port", "0", "--host", addr)
    try:
        url = p.wait_url()
        assert url.startswith(f"http://{addr}:") and "?token=" in url
        token = url.split("?token=", 1)[1]
        assert len(token) >= 40
        base = url.split("/?", 1)[0]
        with httpx.Client(base_url=base, timeout=10) as c:
            assert c.get("/api/state").status_code == 401
            assert c.get("/api/state", params={"token": token}).status_code == 200
            assert c.post("/api/claim", json={"worker": "worker", "task": "rotor"}).status_code == 401
        code, out, err = p.stop(signal.SIGINT)
    finally:
        p.kill()
    assert code == 0, err
    assert "scan it on the phone" in out
    assert "█" in out or "▀" in out or "▄" in out, out  # the QR code, drawn with block characters


def _busy_port() -> Iterator[int]:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    s.listen(1)
    try:
        yield int(s.getsockname()[1])
    finally:
        s.close()


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", PROGRAM, *args], cwd=REPO, capture_output=True, text=True, timeout=120, check=False
    )


def test_a_busy_port_is_one_line_and_exit_2() -> None:
    for port in _busy_port():
        r = _run(str(EXPERIMENT), "--scenario", str(SCENARIO), "--port", str(port))
        assert r.returncode == 2, r.stderr
        assert r.stderr.strip().count("\n") == 0 and f"cannot listen on 127.0.0.1:{port}" in r.stderr


def test_user_mistakes_are_located_lines_never_tracebacks(tmp_path: Path) -> None:
    bad = tmp_path / "bad.scenario.yaml"
    bad.write_text("period: 0.1\nworkers:\n  - id: human\n    speed: -1\n", "utf-8")
    r = _run(str(EXPERIMENT), "--scenario", str(bad), "--port", "0")
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert f"{bad}:4:12: error[SIM004]" in r.stderr, r.stderr

    r = _run(str(EXPERIMENT), "--backend", "dry-run", "--port", "0")
    assert r.returncode == 2 and "costbt serve drives sim or ros2" in r.stderr

    r = _run(str(EXPERIMENT), "--host", "no-such-host.invalid", "--scenario", str(SCENARIO))
    assert r.returncode == 2 and "cannot resolve host 'no-such-host.invalid'" in r.stderr, r.stderr

    missing = tmp_path / "missing.xml"
    r = _run(str(missing), "--port", "0")
    assert r.returncode == 1 and str(missing) in r.stderr and "Traceback" not in r.stderr


def test_help_has_an_example() -> None:
    import typer
    from typer.testing import CliRunner

    from costbt_dsl.cli.serve import serve

    app = typer.Typer(add_completion=False, rich_markup_mode=None)
    app.command()(serve)
    result = CliRunner().invoke(app, ["--help"])
    assert result.exit_code == 0
    assert "Example:" in result.output and "costbt serve trees/paper/experiment.xml" in result.output
    for option in ("--backend", "--scenario", "--host", "--port", "--speed", "--trace"):
        assert option in result.output
    # ros2 applies the whole scenario (task positions, blackboard:, landmarks), not only workers and period
    flat = " ".join(result.output.split())
    assert "only its workers" not in flat and "its workers and period" not in flat
    assert "blackboard" in flat and "landmarks" in flat


def test_an_empty_trace_or_one_naming_an_input_is_refused(tmp_path: Path) -> None:
    """``--trace ''`` wrote nothing, silently; ``--trace`` naming the scenario overwrote it."""
    scenario = tmp_path / "cell.scenario.yaml"
    scenario.write_text(SCENARIO.read_text("utf-8"), "utf-8")
    before = scenario.read_bytes()
    empty = subprocess.run(
        [sys.executable, "-c", PROGRAM, str(EXPERIMENT), "--scenario", str(scenario), "--trace", ""],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert empty.returncode == 2 and "--trace needs a file name" in empty.stderr, empty.stderr
    clash = subprocess.run(
        [sys.executable, "-c", PROGRAM, str(EXPERIMENT), "--scenario", str(scenario), "--trace", str(scenario)],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert clash.returncode == 1, clash.stdout + clash.stderr
    assert f"{scenario}:1:1: error[RUN004]" in clash.stderr and "Traceback" not in clash.stderr
    assert scenario.read_bytes() == before


def test_a_refused_scenario_leaves_the_trace_untouched(tmp_path: Path) -> None:
    """The trace was emptied (or created empty) before the scenario was checked (issue 13)."""
    bad = tmp_path / "bad.scenario.yaml"
    bad.write_text("workers: 5\n", "utf-8")
    keep = tmp_path / "keep.jsonl"
    keep.write_text("keepme\n", "utf-8")
    new = tmp_path / "new.jsonl"
    for trace in (keep, new):
        r = _run(str(EXPERIMENT), "--scenario", str(bad), "--port", "0", "--trace", str(trace))
        assert r.returncode == 1 and f"{bad}:1:10: error[SIM003]" in r.stderr, r.stderr
    assert keep.read_text("utf-8") == "keepme\n"
    assert not new.exists()


def _run_out_of_time(sp: ServeProcess, timeout: float = 60.0) -> None:
    """Wait until the page says the run is over."""
    base = sp.wait_url().rstrip("/")
    with httpx.Client(base_url=base, timeout=10) as c:
        deadline = time.monotonic() + timeout
        while not c.get("/api/state").json()["over"]:
            assert time.monotonic() < deadline, "the run never ended"
            time.sleep(0.1)


def test_a_trace_that_cannot_be_written_is_run006_and_exit_1(tmp_path: Path) -> None:
    """/dev/full was an internal error (exit 70); the run and the server go on without the trace."""
    short = tmp_path / "short.scenario.yaml"
    short.write_text(SCENARIO.read_text("utf-8").replace("duration: 3600", "duration: 2"), "utf-8")
    p = ServeProcess(str(EXPERIMENT), "--scenario", str(short), "--port", "0", "--speed", "20", "--trace", "/dev/full")
    try:
        _run_out_of_time(p)
        code, out, err = p.stop(signal.SIGTERM)
    finally:
        p.kill()
    assert code == 1, (out, err)
    assert "Traceback" not in err and "internal error" not in err
    assert err.count("error[RUN006]") == 1 and "/dev/full:1:1: error[RUN006]: cannot write the trace" in err, err
    assert re.search(r"stopped: the run had ended after \d+ tick\(s\)", out), out
    assert "a node raised" not in out + err


def test_a_trace_reader_that_goes_away_mid_run_is_run006(tmp_path: Path) -> None:
    """A FIFO whose reader stops mid-run: the run was over, "a node raised: BrokenPipeError", exit 0."""
    fifo = tmp_path / "trace.fifo"
    os.mkfifo(fifo)
    reader = subprocess.Popen(["head", "-c", "3000", str(fifo)], stdout=subprocess.DEVNULL)
    short = tmp_path / "short.scenario.yaml"
    short.write_text(SCENARIO.read_text("utf-8").replace("duration: 3600", "duration: 20"), "utf-8")
    try:
        time.sleep(0.2)  # the reader opens the FIFO first (serve refuses a FIFO nobody reads)
        p = ServeProcess(
            str(EXPERIMENT), "--scenario", str(short), "--port", "0", "--speed", "50", "--trace", str(fifo)
        )
        try:
            _run_out_of_time(p)
            code, out, err = p.stop(signal.SIGTERM)
        finally:
            p.kill()
    finally:
        reader.kill()
        reader.wait(30)
    assert code == 1, (out, err)
    assert "Traceback" not in err and "a node raised" not in out + err, (out, err)
    assert err.count("error[RUN006]") == 1 and f"{fifo}:1:1: error[RUN006]: cannot write the trace" in err, err
    assert re.search(r"stopped: the run had ended after \d+ tick\(s\)", out), out
