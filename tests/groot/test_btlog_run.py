"""``costbt run … --btlog FILE``: real runs (subprocesses), read back with the tests' own reader."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from btlog_reader import Log, read_log

REPO = Path(__file__).resolve().parents[2]
COSTBT = str(Path(sys.executable).parent / "costbt")
EXPERIMENT = REPO / "trees" / "paper" / "experiment.xml"
SCENARIO = REPO / "trees" / "paper" / "cooperative.scenario.yaml"
STATUS = {"IDLE": 0, "RUNNING": 1, "SUCCESS": 2, "FAILURE": 3, "SKIPPED": 4}

FOREVER = """<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <KeepRunningUntilFailure>
      <AlwaysSuccess name="step"/>
    </KeepRunningUntilFailure>
  </BehaviorTree>
</root>
"""


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([COSTBT, "run", *args], capture_output=True, text=True, timeout=300)


def _paths(log: Log) -> dict[int, tuple[str, str]]:
    """UID → (BT.CPP full path, node ID), from the XML: instance paths from ``_fullpath``, names from ``name``."""
    out: dict[int, tuple[str, str]] = {}
    for block in ET.fromstring(log.xml).findall("BehaviorTree"):
        prefix = block.attrib["_fullpath"] + "/" if block.attrib["_fullpath"] else ""
        for e in block.iter():
            if "_uid" not in e.attrib:
                continue
            uid = int(e.attrib["_uid"])
            if e.tag == "SubTree":
                out[uid] = (e.attrib["_fullpath"], "SubTree")
            else:
                name = e.attrib["name"]
                out[uid] = (prefix + (f"{e.tag}::{uid}" if name == e.tag else name), e.tag)
    return out


def test_the_paper_experiment_logs_every_status_change_of_its_trace(tmp_path: Path) -> None:
    trace, btlog = tmp_path / "run.jsonl", tmp_path / "logs" / "run.btlog"  # the folder is made
    done = _run(
        str(EXPERIMENT), "--backend", "sim", "--scenario", str(SCENARIO), "--trace", str(trace), "--btlog", str(btlog)
    )
    assert done.returncode == 0, done.stderr
    log = read_log(btlog.read_bytes())
    assert log.trailing == 0
    assert abs(log.t0 - time.time_ns() // 1000) < 600 * 1_000_000  # the wall clock at the run (µs since the epoch)
    events = [json.loads(line) for line in trace.read_text(encoding="utf-8").splitlines()]
    changes = [e for e in events if e["event"] == "status"]
    assert len(changes) == len(log.records) > 100
    nodes = _paths(log)
    assert {uid for _, uid, _ in log.records} <= set(nodes)
    assert sorted(nodes) == list(range(1, len(nodes) + 1))
    by_path: dict[str, int] = {}
    for event, (dt, uid, status) in zip(changes, log.records, strict=True):
        assert status == STATUS[event["to"]]
        assert dt == round(event["time"] * 1_000_000)  # the sim's virtual seconds since the first tick
        btcpp_path, ident = nodes[uid]
        # costbt's trace keeps a written name equal to the ID; BT.CPP's path then says ID::uid
        assert event["path"] in (btcpp_path, btcpp_path.removesuffix(f"::{uid}")), (event, btcpp_path)
        assert by_path.setdefault(event["path"], uid) == uid
    assert len(set(by_path.values())) == len(by_path)  # one node, one UID
    assert log.records[-1][2] == 0  # the root is reset IDLE after its SUCCESS, as BT.CPP's tick does
    assert changes[-1]["to"] == "IDLE"


def test_a_dry_run_logs_too_and_a_run_without_trace(tmp_path: Path) -> None:
    tree = tmp_path / "t.xml"
    tree.write_text(FOREVER.replace("KeepRunningUntilFailure", "Sequence"), encoding="utf-8")
    btlog = tmp_path / "r.btlog"
    done = _run(str(tree), "--btlog", str(btlog))
    assert done.returncode == 0, done.stderr
    log = read_log(btlog.read_bytes())
    # Sequence(step): step → SUCCESS, step → IDLE (reset), Sequence → SUCCESS, Sequence → IDLE
    assert [(uid, st) for _, uid, st in log.records] == [(2, 2), (2, 0), (1, 2), (1, 0)]
    assert 'name="step" _uid="2"' in log.xml


def test_a_killed_run_leaves_a_readable_log(tmp_path: Path) -> None:
    tree = tmp_path / "forever.xml"
    tree.write_text(FOREVER, encoding="utf-8")
    btlog = tmp_path / "r.btlog"
    proc = subprocess.Popen(
        [COSTBT, "run", str(tree), "--ticks", "1000000", "--btlog", str(btlog)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and (not btlog.exists() or btlog.stat().st_size < 20_000):
            assert proc.poll() is None, "the run ended before it could be killed"
            time.sleep(0.05)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    log = read_log(btlog.read_bytes())
    assert log.trailing == 0  # records are written whole, tick by tick
    pairs = [(uid, st) for _, uid, st in log.records]
    # tick 1: step SUCCESS, step IDLE (reset by its parent), the decorator RUNNING; then 2 records a tick
    assert pairs[:3] == [(2, 2), (2, 0), (1, 1)]
    rest = pairs[3:]
    assert len(rest) > 100 and len(rest) % 2 == 0
    assert rest == [(2, 2), (2, 0)] * (len(rest) // 2)
    dts = [dt for dt, _, _ in log.records]
    assert dts == sorted(dts) and dts[-1] == round((len(rest) // 2) * 0.01 * 1_000_000)  # 10 ms a tick


@pytest.mark.parametrize("kind", ["folder", "fifo"])
def test_a_folder_or_fifo_is_refused(tmp_path: Path, kind: str) -> None:
    tree = tmp_path / "t.xml"
    tree.write_text(FOREVER.replace("KeepRunningUntilFailure", "Sequence"), encoding="utf-8")
    target = tmp_path / "out.btlog"
    if kind == "folder":
        target.mkdir()
    else:
        os.mkfifo(target)
    done = _run(str(tree), "--btlog", str(target))
    assert done.returncode == 1, done.stdout + done.stderr
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and f"{target}:1:1: error[OUT002]:" in lines[0], done.stderr
    assert "Traceback" not in done.stderr


def test_usage_errors(tmp_path: Path) -> None:
    tree = tmp_path / "t.xml"
    tree.write_text(FOREVER.replace("KeepRunningUntilFailure", "Sequence"), encoding="utf-8")
    wrong = _run(str(tree), "--btlog", str(tmp_path / "run.log"))
    assert wrong.returncode == 2 and "ending in .btlog" in wrong.stderr
    same = _run(str(tree), "--btlog", str(tmp_path / "a.btlog"), "--trace", str(tmp_path / "a.btlog"))
    assert same.returncode == 2 and "same file" in same.stderr
    empty = _run(str(tree), "--btlog", "")
    assert empty.returncode == 2


def test_a_refused_run_leaves_an_existing_log_alone(tmp_path: Path) -> None:
    tree = tmp_path / "t.xml"
    tree.write_text(FOREVER.replace("KeepRunningUntilFailure", "Sequence"), encoding="utf-8")
    script = tmp_path / "bad.script.yaml"
    script.write_text("ticks: [not a number]\n", encoding="utf-8")
    btlog = tmp_path / "keep.btlog"
    btlog.write_bytes(b"old")
    done = _run(str(tree), "--script", str(script), "--btlog", str(btlog))
    assert done.returncode == 1, done.stderr
    assert btlog.read_bytes() == b"old"
    fresh = tmp_path / "fresh.btlog"
    done = _run(str(tree), "--script", str(script), "--btlog", str(fresh))
    assert done.returncode == 1 and not fresh.exists()
