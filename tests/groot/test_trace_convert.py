"""``costbt trace import`` and ``costbt trace export`` over the paper's experiment (real runs, subprocesses)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from btlog_reader import read_log

REPO = Path(__file__).resolve().parents[2]
COSTBT = str(Path(sys.executable).parent / "costbt")
EXPERIMENT = REPO / "trees" / "paper" / "experiment.xml"
SCENARIO = REPO / "trees" / "paper" / "cooperative.scenario.yaml"


def _costbt(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([COSTBT, *args], capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The paper's experiment on the sim, with its trace and its .btlog."""
    out = tmp_path_factory.mktemp("run")
    trace, btlog = out / "run.jsonl", out / "run.btlog"
    args = ["--backend", "sim", "--scenario", str(SCENARIO), "--trace", str(trace), "--btlog", str(btlog)]
    done = _costbt("run", str(EXPERIMENT), *args)
    assert done.returncode == 0, done.stderr
    return trace, btlog


def _statuses(path: Path) -> list[tuple[float, str, str, str]]:
    events = [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines()]
    return [(e["time"], e["path"], e["from"], e["to"]) for e in events if e["event"] == "status"]


def test_import_gives_the_runs_statuses_and_times(run: tuple[Path, Path], tmp_path: Path) -> None:
    trace, btlog = run
    imported = tmp_path / "imported.jsonl"
    done = _costbt("trace", "import", str(btlog), "-o", str(imported))
    assert done.returncode == 0, done.stderr
    assert _statuses(imported) == _statuses(trace)
    events = [json.loads(line) for line in imported.read_text(encoding="utf-8").splitlines()]
    assert events[0] == {"event": "start", "version": 1, "tree": "Boxing", "backend": "btlog", "tick_mode": "once"}
    assert events[-1]["event"] == "end" and events[-1]["status"] == "SUCCESS"
    # the imported trace is drawn like a run's
    svg = tmp_path / "d.svg"
    drawn = _costbt("diagram", str(EXPERIMENT), "--trace", str(imported), "--at", "3", "-o", str(svg))
    assert drawn.returncode == 0, drawn.stderr
    assert svg.stat().st_size > 0


def test_export_gives_the_runs_log(run: tuple[Path, Path], tmp_path: Path) -> None:
    trace, btlog = run
    exported = tmp_path / "exported.btlog"
    done = _costbt("trace", "export", str(trace), "--tree", str(EXPERIMENT), "--backend", "sim", "-o", str(exported))
    assert done.returncode == 0, done.stderr
    a, b = read_log(exported.read_bytes()), read_log(btlog.read_bytes())
    assert (a.xml, a.records) == (b.xml, b.records)  # only t0 differs (the trace has no wall clock)


def test_import_refuses_what_is_not_a_btlog(tmp_path: Path) -> None:
    bad = tmp_path / "bad.btlog"
    bad.write_bytes(b"BTCPP4-FileLogger2\x02" + b"\0" * 20)
    done = _costbt("trace", "import", str(bad), "-o", str(tmp_path / "x.jsonl"))
    assert done.returncode == 1
    assert done.stderr.strip().splitlines() == [
        f"{bad}:1:1: error[LOG002]: format version 2, not 1 (BT.CPP 4.3 to 4.10)"
    ]
    short = tmp_path / "short.btlog"
    short.write_bytes(b"BTCPP4-FileLogger2\x01\xff\x00\x00\x00<root/>")
    done = _costbt("trace", "import", str(short), "-o", str(tmp_path / "x.jsonl"))
    assert done.returncode == 1 and "error[LOG002]" in done.stderr and "Traceback" not in done.stderr


def test_a_cut_record_is_ignored(run: tuple[Path, Path], tmp_path: Path) -> None:
    _trace, btlog = run
    cut = tmp_path / "cut.btlog"
    cut.write_bytes(btlog.read_bytes()[:-4])  # a crash in the middle of the last record
    imported = tmp_path / "cut.jsonl"
    done = _costbt("trace", "import", str(cut), "-o", str(imported))
    assert done.returncode == 0, done.stderr
    assert "a cut record of 5 bytes" in done.stdout
    assert len(_statuses(imported)) == len(read_log(btlog.read_bytes()).records) - 1


def test_export_refuses_a_trace_of_another_tree(run: tuple[Path, Path], tmp_path: Path) -> None:
    trace, _ = run
    other = tmp_path / "other.xml"
    other.write_text('<root BTCPP_format="4"><BehaviorTree ID="Other"><AlwaysSuccess/></BehaviorTree></root>\n')
    done = _costbt("trace", "export", str(trace), "--tree", str(other), "-o", str(tmp_path / "o.btlog"))
    assert done.returncode == 1 and "error[LOG004]" in done.stderr and "'Boxing'" in done.stderr
