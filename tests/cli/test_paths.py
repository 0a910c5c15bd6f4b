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
