"""Paths that are not plain files, and the trace file's safety (issue 13, item 19), through the command line.

Every case ends with exit 1 and one clear line (a located ``file:line:col: error[CODE]`` or an
``error:`` usage line), never a hang, a traceback or exit 70. A hang shows as the subprocess
timeout; the child's address space is capped so that reading ``/dev/zero`` whole fails fast.
"""

from __future__ import annotations

import json
import os
import re
import resource
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
HELLO = REPO / "trees" / "hello.xml"
HELLO_SCRIPT = REPO / "trees" / "hello.script.yaml"
TIMEOUT = 60
LOCATED = re.compile(r"(.*):(\d+):(\d+): error\[(\w+)\]")
#: The child's address-space cap: far above what costbt needs, far below a read of /dev/zero to exhaustion.
MEMORY_CAP = 3 * 1024**3


def _cap_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_CAP, MEMORY_CAP))


def costbt(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    """Run ``python -m costbt_dsl ARGS`` from this checkout (a hang fails the test at TIMEOUT)."""
    path = os.pathsep.join([str(REPO), str(REPO / "backends"), os.environ.get("PYTHONPATH", "")])
    env = {**os.environ, "PYTHONPATH": path, "COSTBT_AUTOLOAD_NODES": "0"}
    env.pop("COSTBT_DEBUG", None)
    r = subprocess.run(
        [sys.executable, "-m", "costbt_dsl", *args],
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        env=env,
        cwd=cwd,
        preexec_fn=_cap_memory,
    )
    assert "Traceback" not in r.stderr and "internal error" not in r.stderr, r.stderr[-2000:]
    assert r.returncode != 70, r.stderr
    return r


def error_lines(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if ": error[" in line]


def test_an_include_naming_a_fifo_or_a_device_is_a_located_error(tmp_path: Path) -> None:
    os.mkfifo(tmp_path / "pipe.xml")  # nobody ever writes to it: opening it for reading used to block
    main = tmp_path / "main.xml"
    main.write_text(
        '<root BTCPP_format="4">\n  <include path="pipe.xml"/>\n  <include path="/dev/zero"/>\n'
        '  <BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree>\n</root>\n'
    )
    r = costbt("validate", str(main))
    assert r.returncode == 1
    assert error_lines(r.stderr) == [
        f"{main}:2:12: error[XML021]: cannot read included file '{tmp_path / 'pipe.xml'}' (not a regular file); "
        "the path is relative to the including file",
        f"{main}:3:12: error[XML021]: cannot read included file '/dev/zero' (not a regular file); "
        "the path is relative to the including file",
    ]


def _graph_with_source(tmp_path: Path, source: str) -> Path:
    """hello.graph.json with every span naming ``source``, a bad port literal and a bad script."""
    r = costbt("compile", str(HELLO), "-o", str(tmp_path / "out"))
    assert r.returncode == 0, r.stderr
    text = json.dumps(json.loads((tmp_path / "out" / "hello.graph.json").read_text()))
    text = text.replace(json.dumps(str(HELLO))[1:-1], source)
    text = text.replace('"name": "num_attempts", "value": "3"', '"name": "num_attempts", "value": "three"')
    text = text.replace('"value": "attempts := 0"', '"value": "attempts := "')
    assert "three" in text and '"value": "attempts := "' in text
    path = tmp_path / "bad.graph.json"
    path.write_text(text)
    return path


@pytest.mark.parametrize("source", ["/dev/zero", "FIFO"])
def test_a_graph_json_whose_spans_name_a_device_or_a_fifo_reports_without_reading_it(
    source: str, tmp_path: Path
) -> None:
    if source == "FIFO":
        source = str(tmp_path / "source.fifo")
        os.mkfifo(source)
    graph = _graph_with_source(tmp_path, source)
    for fmt in ("text", "full"):
        r = costbt("run", str(graph), "--format", fmt)
        assert r.returncode == 1, r.stderr
        located = [LOCATED.match(line).groups() for line in error_lines(r.stderr)]  # type: ignore[union-attr]
        assert located == [(source, "8", "34", "SCR401"), (source, "10", "31", "PORT203")], r.stderr


# --- the trace file ------------------------------------------------------------------------------


def _hello_run(tmp_path: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return costbt("run", str(HELLO), "--script", str(HELLO_SCRIPT), *args, cwd=tmp_path)


def test_a_trace_that_is_the_tree_or_the_script_is_refused_and_they_stay_intact(tmp_path: Path) -> None:
    tree = tmp_path / "tree.xml"
    tree.write_text(HELLO.read_text())
    script = tmp_path / "script.yaml"
    script.write_text(HELLO_SCRIPT.read_text())
    (tmp_path / "link.jsonl").symlink_to(script)
    for target, named in ((tree, tree), (script, script), (tmp_path / "link.jsonl", script)):
        r = costbt("run", str(tree), "--script", str(script), "--trace", str(target))
        assert r.returncode == 1 and r.stdout == "", r.stderr
        assert r.stderr.splitlines() == [
            f"{target}:1:1: error[RUN004]: the trace would overwrite '{named}', an input of this run; "
            "write the trace elsewhere"
        ]
    assert tree.read_text() == HELLO.read_text() and script.read_text() == HELLO_SCRIPT.read_text()


def test_a_trace_that_is_an_included_file_is_refused(tmp_path: Path) -> None:
    (tmp_path / "deliver.xml").write_text(
        '<root BTCPP_format="4"><BehaviorTree ID="D"><AlwaysSuccess/></BehaviorTree></root>\n'
    )
    main = tmp_path / "main.xml"
    main.write_text(
        '<root BTCPP_format="4" main_tree_to_execute="M"><include path="deliver.xml"/>'
        '<BehaviorTree ID="M"><SubTree ID="D"/></BehaviorTree></root>\n'
    )
    r = costbt("run", str(main), "--trace", str(tmp_path / "deliver.xml"))
    assert r.returncode == 1 and "error[RUN004]" in r.stderr, r.stderr
    assert "AlwaysSuccess" in (tmp_path / "deliver.xml").read_text()


def test_an_empty_trace_name_is_a_usage_error(tmp_path: Path) -> None:
    r = _hello_run(tmp_path, "--trace", "")
    assert r.returncode == 2 and r.stderr == "error: --trace needs a file name (got an empty one)\n"
    assert list(tmp_path.iterdir()) == []


def test_a_bad_scenario_leaves_an_existing_trace_as_it_was(tmp_path: Path) -> None:
    paper = REPO / "trees" / "paper"
    scenario = tmp_path / "bad.scenario.yaml"
    # valid YAML and schema, but the worker claims a task the document does not have (checked with the tree)
    scenario.write_text((paper / "cooperative.scenario.yaml").read_text().replace("claim: gear1", "claim: gear9"))
    trace = tmp_path / "old.jsonl"
    trace.write_text('{"event":"start"}\n')
    r = costbt(
        "run", str(paper / "experiment.xml"), "--backend", "sim", "--scenario", str(scenario), "--trace", str(trace)
    )
    assert r.returncode == 1 and "error[SIM005]" in r.stderr, r.stderr
    assert trace.read_text() == '{"event":"start"}\n'
    # a refused run creates no trace either
    r = costbt(
        "run",
        str(paper / "experiment.xml"),
        "--backend",
        "sim",
        "--scenario",
        str(scenario),
        "--trace",
        "new.jsonl",
        cwd=tmp_path,
    )
    assert r.returncode == 1 and not (tmp_path / "new.jsonl").exists()


def test_a_trace_another_run_writes_is_refused(tmp_path: Path) -> None:
    import fcntl

    trace = tmp_path / "shared.jsonl"
    trace.write_text("the other run's line\n")
    with open(trace, "a") as other:  # the lock a run holds for as long as it writes
        fcntl.flock(other.fileno(), fcntl.LOCK_EX)
        r = _hello_run(tmp_path, "--trace", str(trace))
        assert r.returncode == 1 and r.stderr.splitlines() == [
            f"{trace}:1:1: error[RUN005]: another run is writing this trace (it is locked); "
            "wait for it or write elsewhere"
        ]
        assert trace.read_text() == "the other run's line\n"
    r = _hello_run(tmp_path, "--trace", str(trace))  # once the other run is done
    assert r.returncode == 0 and trace.read_text().startswith('{"event":"start"')


def test_a_full_device_is_one_error_line_and_exit_1(tmp_path: Path) -> None:
    r = _hello_run(tmp_path, "--trace", "/dev/full")  # every write fails with ENOSPC
    assert r.returncode == 1
    assert r.stderr.splitlines() == [
        "/dev/full:1:1: error[RUN006]: cannot write the trace: No space left on device; "
        "it ends after its last complete line"
    ]
    assert r.stdout == "SUCCESS after 3 tick(s)\n"  # the run itself ended cleanly


def _cap_file_size() -> None:
    """In the child: files may not grow past 64 KiB (writes beyond fail, as on a full disk), and
    SIGXFSZ, which would kill the process, is ignored so the write returns its error instead."""
    import resource
    import signal

    _cap_memory()
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (64 * 1024, 64 * 1024))


def test_a_file_that_cannot_grow_keeps_the_trace_whole_lines(tmp_path: Path) -> None:
    """The disk fills up mid-run (here: the file-size limit, which needs no root, unlike mounting a
    small tmpfs): the trace ends after its last complete line and the run says so once, exit 1."""
    trace = tmp_path / "t.jsonl"
    path = os.pathsep.join([str(REPO), str(REPO / "backends"), os.environ.get("PYTHONPATH", "")])
    r = subprocess.run(
        [sys.executable, "-m", "costbt_dsl", "run", str(HELLO), "--script", str(HELLO_SCRIPT), "--ticks", "3000"]
        + ["--trace", str(trace)],  # a few MB of trace: 64 KiB fill up
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        env={**os.environ, "PYTHONPATH": path, "COSTBT_AUTOLOAD_NODES": "0"},
        cwd=tmp_path,
        preexec_fn=_cap_file_size,
    )
    assert "Traceback" not in r.stderr and r.returncode == 1, r.stderr[-2000:]
    assert r.stderr.splitlines() == [
        f"{trace}:1:1: error[RUN006]: cannot write the trace: File too large; it ends after its last complete line"
    ]
    text = trace.read_text()
    assert text.endswith("\n") and 1000 < len(text) <= 64 * 1024
    assert all(json.loads(line)["event"] for line in text.splitlines())  # no torn line


def test_ticks_past_the_maximum_are_refused(tmp_path: Path) -> None:
    r = _hello_run(tmp_path, "--ticks", str(10**20))
    assert r.returncode == 2 and "Invalid value for '--ticks'" in r.stderr and "1000000" in r.stderr


def test_a_dry_run_script_asking_past_the_maximum_ticks_is_a_located_error(tmp_path: Path) -> None:
    script = tmp_path / "many.yaml"
    script.write_text(HELLO_SCRIPT.read_text() + "ticks: 1000000000000\n")  # (past 64 bits the YAML reader refuses it)
    r = costbt("run", str(HELLO), "--script", str(script))
    assert r.returncode == 1
    line = len(HELLO_SCRIPT.read_text().splitlines()) + 1
    assert r.stderr.splitlines() == [
        f"{script}:{line}:8: error[DRY006]: ticks is 1,000,000,000,000; a run makes at most 1,000,000 root tick calls"
    ]
