"""Size and shape bombs, as a user meets them on the command line (issue 13, items 18 and 21).

Each input here is small to write but was slow or endless to process: a SubTree fan that expands
to 4^30 instances, one element with 200,000 attributes, a plot of 200 tasks, a 300,000-statement
Script, an unbounded ``--ticks``. They must now end with exit 1 and one located error, or finish
in time linear in their size. No test measures wall-clock time: the quadratic versions took many
minutes at these sizes, so the subprocess timeout (far above what the linear code needs) is the
failure signal.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
#: Far above what the linear code needs at the sizes below (seconds), far below what the quadratic took (minutes).
TIMEOUT = 120


def costbt(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    """Run ``python -m costbt_dsl ARGS`` from this checkout; a run past TIMEOUT fails the test."""
    path = os.pathsep.join([str(REPO), str(REPO / "backends"), os.environ.get("PYTHONPATH", "")])
    env = {**os.environ, "PYTHONPATH": path, "COSTBT_AUTOLOAD_NODES": "0"}
    r = subprocess.run(
        [sys.executable, "-m", "costbt_dsl", *args],
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        env=env,
        cwd=cwd,
    )
    assert "Traceback" not in r.stderr and "internal error" not in r.stderr, r.stderr[-2000:]
    return r


def error_lines(stderr: str) -> list[str]:
    """The lines of ``stderr`` that are diagnostics."""
    return [line for line in stderr.splitlines() if ": error[" in line]


def fan(tmp_path: Path, levels: int) -> str:
    """``levels`` trees, each but the last calling the next four times (4^(levels-1) leaf instances)."""
    trees = []
    for i in range(levels - 1):
        calls = "".join(f'<SubTree ID="T{i + 1}" name="c{j}"/>' for j in range(4))
        trees.append(f'<BehaviorTree ID="T{i}"><Sequence>{calls}</Sequence></BehaviorTree>')
    trees.append(f'<BehaviorTree ID="T{levels - 1}"><AlwaysSuccess/></BehaviorTree>')
    path = tmp_path / "fan.xml"
    path.write_text('<root BTCPP_format="4" main_tree_to_execute="T0">\n' + "\n".join(trees) + "\n</root>\n")
    return str(path)


def test_a_subtree_fan_of_4_to_the_30_instances_is_refused_by_validate_run_and_compile(tmp_path: Path) -> None:
    path = fan(tmp_path, 31)
    for args in (["validate", path], ["run", path], ["compile", path, "-o", str(tmp_path / "out")]):
        r = costbt(*args)
        assert r.returncode == 1, (args, r.stdout, r.stderr)
        (line,) = error_lines(r.stderr)
        # T22 is the innermost tree past the limit (174,761 instances); its third call of T23 crosses it.
        assert line.startswith(f"{path}:24:92: error[SUB309]: tree 'T22' expands to more than 100,000"), line
    assert not (tmp_path / "out").exists()


def test_a_fan_within_the_limit_still_runs(tmp_path: Path) -> None:
    r = costbt("run", fan(tmp_path, 7), "--ticks", "1")  # 4^6 = 4,096 leaf instances, 5,461 nodes in all
    assert r.returncode == 0 and r.stdout.startswith("SUCCESS"), r.stderr


N_ATTRIBUTES = 200_000
ATTRIBUTES = " ".join(f'a{i}="{i}"' for i in range(N_ATTRIBUTES))


def test_one_element_with_200000_modelled_ports_is_checked_in_linear_time(tmp_path: Path) -> None:
    attrs = ATTRIBUTES
    ports = "".join(f'<input_port name="a{i}"/>' for i in range(N_ATTRIBUTES))
    modelled = tmp_path / "modelled.xml"
    modelled.write_text(
        f'<root BTCPP_format="4"><BehaviorTree ID="T"><Foo {attrs}/></BehaviorTree>'
        f'<TreeNodesModel><Action ID="Foo">{ports}</Action></TreeNodesModel></root>'
    )
    r = costbt("validate", str(modelled))
    assert r.returncode == 0 and "ok" in r.stdout, r.stderr[-2000:]


def test_one_element_with_200000_attributes_is_read_in_linear_time(tmp_path: Path) -> None:
    # AlwaysSuccess has no ports: each attribute is one located PORT201 (the port lookup is trivial here,
    # so what this measures is reading the attributes out of the XML).
    bare = tmp_path / "bare.xml"
    bare.write_text(f'<root BTCPP_format="4"><BehaviorTree ID="T"><AlwaysSuccess {ATTRIBUTES}/></BehaviorTree></root>')
    r = costbt("validate", str(bare))
    lines = error_lines(r.stderr)
    assert r.returncode == 1 and len(lines) == N_ATTRIBUTES
    assert (
        lines[-1].startswith(f"{bare}:1:")
        and "error[PORT201]: AlwaysSuccess has no port named 'a199999'" in (lines[-1])
    )


def many_tasks_trace(n: int) -> str:
    """A legal sim-like trace of ``n`` tasks: costs of the remaining tasks each tick, the robot doing one a tick."""
    dump = json.dumps
    lines = [dump({"event": "start", "version": 1, "tree": "Many", "backend": "sim", "tick_mode": "once"})]
    tasks = [f"t{i:03d}" for i in range(n)]
    for tick in range(1, n + 2):
        time = float(tick - 1)
        lines.append(dump({"event": "tick", "tick": tick, "time": time}))
        remaining = tasks[tick - 1 :]
        if remaining:
            terms = {k: {t: round(0.1 + 0.001 * i, 6) for i, t in enumerate(remaining)} for k in "HRET"}
            weights = {"eta": 0.0, "rho": 1.0, "xi": 0.0, "upsilon": 0.0}
            costs = dict(terms["R"])
            lines.append(
                dump({"event": "costs", "tick": tick, "time": time, "weights": weights, "costs": costs, "terms": terms})
            )
            for phase in ("start", "done"):
                event = {
                    "event": "task",
                    "tick": tick,
                    "time": time,
                    "task": remaining[0],
                    "agent": "robot",
                    "phase": phase,
                }
                lines.append(dump(event))
        position = [float(tick % 7), 0.0, 0.0]
        lines.append(
            dump(
                {"event": "agent", "tick": tick, "time": time, "agent": "robot", "position": position, "carrying": None}
            )
        )
    lines.append(dump({"event": "end", "ticks": n + 1, "status": "SUCCESS"}))
    return "\n".join(lines) + "\n"


def test_a_200_task_trace_is_plotted_with_fixed_size_figures(tmp_path: Path) -> None:
    trace = tmp_path / "many.jsonl"
    trace.write_text(many_tasks_trace(200))
    r = costbt("plot", str(trace), "-o", str(tmp_path / "plots"))
    assert r.returncode == 0, r.stderr[-2000:]
    for name in ("costs", "terms", "timeline", "cell"):
        assert f"wrote {tmp_path / 'plots' / name}.png" in r.stdout


def test_a_300000_statement_script_is_refused_with_one_located_error(tmp_path: Path) -> None:
    code = "; ".join(f"x{i % 10} := {i}" for i in range(300_000))
    path = tmp_path / "long.xml"
    path.write_text(
        f'<root BTCPP_format="4">\n<BehaviorTree ID="T">\n  <Script code="{code}"/>\n</BehaviorTree>\n</root>\n'
    )
    for command in ("validate", "run"):
        r = costbt(command, str(path))
        assert r.returncode == 1, r.stderr[-2000:]
        (line,) = error_lines(r.stderr)
        assert line.startswith(
            f"{path}:3:17: error[SCR404]: script error in Script code: the script is 4,088,888 characters"
        )
