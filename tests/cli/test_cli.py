"""The command line as a user runs it: exit codes, one-line located errors, no tracebacks, help."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from lxml import etree
from typer.testing import CliRunner

from costbt_dsl.cli.app import app
from costbt_dsl.ir.catalogue import Catalogue

runner = CliRunner()
REPO = Path(__file__).resolve().parents[2]
HELLO = str(REPO / "trees" / "hello.xml")
HELLO_SCRIPT = str(REPO / "trees" / "hello.script.yaml")


def invoke(*args: str) -> tuple[int, str, str]:
    r = runner.invoke(app, list(args))
    assert "Traceback" not in r.stdout + r.stderr, r.stdout + r.stderr
    return r.exit_code, r.stdout, r.stderr


def write(tmp_path: Path, name: str, text: str) -> str:
    p = tmp_path / name
    p.write_text(text)
    return str(p)


COMMANDS = ["validate", "run", "compile", "diagram", "convert", "nodes", "backends", "schema", "serve", "plot", "sweep"]


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_has_help_with_an_example(command: str) -> None:
    code, out, _ = invoke(command, "--help")
    assert code == 0 and "Example" in out and "costbt " + command in out


def test_validate_ok() -> None:
    code, out, err = invoke("validate", HELLO)
    assert code == 0 and "ok" in out and err == ""


def test_validate_reports_located_errors_and_exits_1(tmp_path: Path) -> None:
    bad = write(
        tmp_path, "bad.xml", '<root BTCPP_format="4">\n<BehaviorTree ID="M">\n  <Sequense/>\n</BehaviorTree>\n</root>\n'
    )
    code, _, err = invoke("validate", bad)
    assert code == 1
    lines = err.strip().splitlines()
    assert lines and all(line.startswith(f"{bad}:") for line in lines)
    assert f"{bad}:3:3: error[" in err and "Sequense" in err


def test_validate_json_format(tmp_path: Path) -> None:
    bad = write(tmp_path, "bad.xml", "<root><BehaviorTree ID='M'><Nope/></BehaviorTree></root>")
    code, out, _ = invoke("validate", bad, "--format", "json")
    data = json.loads(out)
    assert code == 1 and any(d["severity"] == "error" for d in data)
    assert all({"code", "message", "span"} <= set(d) for d in data)


def test_validate_missing_file_is_a_diagnostic(tmp_path: Path) -> None:
    code, _, err = invoke("validate", str(tmp_path / "nope.xml"))
    assert code == 1 and "nope.xml" in err and "error[" in err


def test_run_hello_writes_trace(tmp_path: Path) -> None:
    trace = tmp_path / "t.jsonl"
    code, out, _ = invoke("run", HELLO, "--script", HELLO_SCRIPT, "--trace", str(trace))
    assert code == 0 and out.startswith("SUCCESS after")
    events = [json.loads(line) for line in trace.read_text().splitlines()]
    assert events[0]["event"] == "start" and events[0]["version"] == 1 and events[0]["tree"] == "Fetch"
    assert events[-1]["event"] == "end" and events[-1]["status"] == "SUCCESS"
    grasps = [e["status"] for e in events if e["event"] == "leaf" and e["node"] == "Grasp"]
    assert grasps == ["FAILURE", "FAILURE", "SUCCESS"]
    final_bb = [e for e in events if e["event"] == "blackboard"][-1]["values"]
    assert final_bb["attempts"] == 2


FAILING = '<root BTCPP_format="4"><BehaviorTree ID="M"><Sequence><A/><B/></Sequence></BehaviorTree></root>'


def test_run_failure_exits_3(tmp_path: Path) -> None:
    tree = write(tmp_path, "f.xml", FAILING)
    script = write(tmp_path, "f.yaml", "leaves: {A: [SUCCESS], B: [FAILURE]}\n")
    code, out, _ = invoke("run", tree, "--script", script)
    assert code == 3 and out.startswith("FAILURE after 1")


def test_unscripted_unknown_leaf_is_an_error_unless_allowed(tmp_path: Path) -> None:
    tree = write(tmp_path, "f.xml", FAILING)
    script = write(tmp_path, "f.yaml", "leaves: {A: [SUCCESS]}\n")
    code, _, err = invoke("run", tree, "--script", script)
    assert code == 1 and "'B'" in err
    code, _, err = invoke("run", tree, "--script", script, "--allow-unknown")
    assert code == 0 and "warning[" in err


def test_run_raising_node_exits_4(tmp_path: Path) -> None:
    tree = write(
        tmp_path,
        "r.xml",
        '<root BTCPP_format="4"><BehaviorTree ID="M">\n<Sequence>\n<Script code="y = nope"/>\n</Sequence>'
        "</BehaviorTree></root>",
    )
    code, out, err = invoke("run", tree)
    assert code == 4 and f"{tree}:3:1: error[RUN001]" in err and "halted" in out


def test_run_bad_script_exits_1(tmp_path: Path) -> None:
    script = write(tmp_path, "s.yaml", "leaves:\n  Grasp: [MAYBE]\n")
    code, _, err = invoke("run", HELLO, "--script", script)
    assert code == 1 and f"{script}:2:" in err and "error[DRY003]" in err


def test_run_unknown_backend_is_usage_error() -> None:
    code, _, err = invoke("run", HELLO, "--backend", "warp-drive")
    assert code == 2 and "dry-run" in err


def test_run_ticks_and_tick_mode_flags(tmp_path: Path) -> None:
    tree = write(
        tmp_path,
        "s.xml",
        '<root BTCPP_format="4"><BehaviorTree ID="M"><SequenceWithMemory><AlwaysSuccess/><AlwaysSuccess/>'
        "</SequenceWithMemory></BehaviorTree></root>",
    )
    code, out, _ = invoke("run", tree, "--ticks", "1", "--tick-mode", "exactly-once")
    assert code == 0 and out.startswith("RUNNING after 1")  # the wake-up yield is visible
    code, out, _ = invoke("run", tree, "--ticks", "1", "--tick-mode", "once")
    assert out.startswith("SUCCESS after 1")


def test_usage_error_exits_2() -> None:
    code, _, _ = invoke("run", HELLO, "--ticks", "zero")
    assert code == 2


def test_nodes_formats() -> None:
    code, out, _ = invoke("nodes")
    assert code == 0 and "SequenceWithMemory" in out and "SequenceCosts" in out
    code, out, _ = invoke("nodes", "--format", "xml")
    root = etree.fromstring(out.encode())
    ids = {el.get("ID") for el in root.find("TreeNodesModel")}
    assert ids == set(Catalogue.builtin())
    code, out, _ = invoke("nodes", "--format", "json")
    assert {n["id"] for n in json.loads(out)} == set(Catalogue.builtin())


def test_backends_lists_dry_run() -> None:
    code, out, _ = invoke("backends")
    assert code == 0 and any(line.startswith("dry-run") and " ok " in line for line in out.splitlines())


def test_console_script_and_module_entry_point() -> None:
    exe = Path(sys.executable).parent / "costbt"
    r = subprocess.run([str(exe), "validate", HELLO], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    r = subprocess.run(
        [sys.executable, "-m", "costbt_dsl", "nodes", "--format", "json"], capture_output=True, text=True
    )
    assert r.returncode == 0 and json.loads(r.stdout)


COST_DOC = """<root BTCPP_format="4" xmlns:costbt="https://costbt.dev/xml/1">
<BehaviorTree ID="M">
  <SequenceCosts tasks="a;c"><AlwaysSuccess/><AlwaysSuccess/></SequenceCosts>
</BehaviorTree>
<costbt:Tasks>
  <costbt:Task id="a" position="0;0;0" weight="-2" duration="10"/>
  <costbt:Task id="b" position="0;0;0" duration="10"/>
</costbt:Tasks>
<costbt:WeightSchedule>
  <costbt:Rule when="human_present &amp;&amp;" eta="0.51" rho="0.49"/>
  <costbt:Default rho="-1"/>
</costbt:WeightSchedule>
</root>
"""


def test_bad_cost_documents_get_located_diagnostics(tmp_path: Path) -> None:
    path = write(tmp_path, "cost.xml", COST_DOC)
    code, _, err = invoke("validate", path)
    assert code == 1
    found = [line.split(": ", 2)[:2] for line in err.strip().splitlines()]
    assert [(loc.split(":", 1)[1], kind) for loc, kind in found] == [
        ("3:18", "error[COST040]"),  # unknown task 'c' in the tasks port
        ("6:40", "error[COST004]"),  # a negative weight in kg
        ("7:3", "error[TASK003]"),  # a task without its weight
        ("10:32", "error[COST030]"),  # the rule's condition does not parse (column inside the script)
        ("11:3", "warning[COST033]"),  # eta + rho != 1 (the paper's constraint (6))
        ("11:19", "error[COST032]"),  # a negative weight
    ]
    assert all(line.startswith(path + ":") for line in err.strip().splitlines())
