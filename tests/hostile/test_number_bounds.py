"""Numbers from files are bounded where they are read (issue 13, item 17), not only finite.

A finite but huge number (1e308) passed every "is it finite" check and then overflowed later: a
NaN cost, an overflow warning, a trace costbt could not plot, a singular matrix in the plot, a
message with hundreds of digits. Each case runs the real command and expects one located error
line (or a run-time error naming the key and the bound), never a traceback or exit 70.
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from costbt_dsl.cli.app import app

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "trees" / "paper"
_LINE = re.compile(r"^.+?:\d+:\d+: error\[(?P<code>[A-Z]+[0-9]+)\]: (?P<msg>.+)$")


def _run(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(app, list(args))
    assert "Traceback" not in result.output and "internal error" not in result.output, result.output
    return result.exit_code, result.output


def _errors(output: str) -> list[tuple[str, str]]:
    found = [_LINE.match(line) for line in output.splitlines()]
    return [(m["code"], m["msg"]) for m in found if m]


def test_a_huge_script_position_is_a_located_error(tmp_path: Path) -> None:
    """1e308 m passed the finiteness check, and the cost became NaN at tick 1 (RUN001 'is NaN')."""
    text = (PAPER / "simulation.script.yaml").read_text(encoding="utf-8")
    text = re.sub(r"robot_position: .*", "robot_position: [1.0e+308, 1.0e+308, 0.8]", text)
    script = tmp_path / "r.script.yaml"
    script.write_text(text, encoding="utf-8")
    code, out = _run("run", str(PAPER / "simulation.xml"), "--script", str(script), "--ticks", "3")
    assert code == 1, out
    ((dcode, msg),) = _errors(out)
    assert dcode == "DRY008" and "robot_position" in msg and "1e+06" in msg and "NaN" not in msg


@pytest.fixture(scope="module")
def sim_trace(tmp_path_factory: pytest.TempPathFactory) -> list[dict[str, object]]:
    """A valid sim trace of the cooperative experiment, one dict per line."""
    out = tmp_path_factory.mktemp("trace") / "t.jsonl"
    scenario = PAPER / "cooperative.scenario.yaml"
    code, text = _run(
        "run", str(PAPER / "experiment.xml"), "--backend", "sim", "--scenario", str(scenario), "--trace", str(out)
    )
    assert code == 0, text
    return [json.loads(line) for line in out.read_text(encoding="utf-8").splitlines()]


def _edited(events: list[dict[str, object]], kind: str, edit: Callable[[dict[str, Any]], None]) -> list[str]:
    """The trace's lines with ``edit`` applied to the first event of ``kind``."""
    out, done = [], False
    for event in events:
        copy = json.loads(json.dumps(event))
        if not done and copy["event"] == kind:
            edit(copy)
            done = True
        out.append(json.dumps(copy))
    assert done
    return out


def _set_costs(e: dict[str, Any]) -> None:
    first, second = list(e["costs"])[:2]
    e["costs"][first], e["costs"][second] = 1e308, -1e308


def _set_position(e: dict[str, Any]) -> None:
    e["position"] = [1e308, 1e308, 0.0]


def _set_time(e: dict[str, Any]) -> None:
    e["time"] = -1e308


@pytest.mark.parametrize(
    ("kind", "edit", "words"),
    [
        ("costs", _set_costs, "'costs' must be an object of numbers within ±1e+12, not an object whose"),
        ("agent", _set_position, "'position' must be a list of 3 numbers within ±1e+12, not a list holding 1e+308"),
        ("task", _set_time, "'time' is -1e+308; a trace's times are from 0 to 1e+12"),
    ],
)
def test_huge_numbers_in_a_trace_are_one_located_error(
    tmp_path: Path, sim_trace: list[dict[str, object]], kind: str, edit: Callable[[dict[str, Any]], None], words: str
) -> None:
    """Costs ±1e308 were a LinAlgError (exit 70), positions 1e308 bad axis limits (exit 70), a time
    of -1e308 a 310-digit makespan (exit 0)."""
    trace = tmp_path / "t.jsonl"
    trace.write_text("\n".join(_edited(sim_trace, kind, edit)) + "\n", encoding="utf-8")
    code, out = _run("plot", str(trace), "-o", str(tmp_path / "p"))
    assert code == 1, out
    ((dcode, msg),) = _errors(out)
    assert dcode == "TRACE003" and words in msg, msg
    assert max(len(line) for line in out.splitlines()) < 300


def test_huge_weights_are_refused(tmp_path: Path) -> None:
    """Weights of 1e308 validated; the run's costs overflowed (a numpy RuntimeWarning, "inf" strings in the
    trace) and costbt could not plot its own trace (TRACE003 'laser' is a string)."""
    text = (PAPER / "simulation.xml").read_text(encoding="utf-8")
    mixed = re.sub(
        r'(name="mixed"[^>]*?)eta="[^"]*" rho="[^"]*" xi="[^"]*"', r'\1eta="1e308" rho="1e308" xi="1e308"', text
    )
    assert mixed != text
    tree = tmp_path / "w.xml"
    tree.write_text(mixed, encoding="utf-8")
    code, out = _run("validate", str(tree))
    assert code == 1 and [c for c, _ in _errors(out)] == ["COST032"] * 3, out
    assert all("a weight is at most 1e+06" in m for _, m in _errors(out))


def test_the_non_finite_texts_the_trace_writer_writes_are_read(
    tmp_path: Path, sim_trace: list[dict[str, object]]
) -> None:
    """The trace writer writes a non-finite float as "inf", "-inf" or "nan" (SPEC.md §7): plot reads them
    as missing values (the task's cost is not drawn at that sample) instead of refusing its own trace."""

    def _non_finite(e: dict[str, Any]) -> None:
        first, second, third = list(e["costs"])[:3]
        e["costs"][first], e["costs"][second], e["costs"][third] = "inf", "-inf", "nan"
        e["terms"]["R"][first] = "inf"

    def _agent(e: dict[str, Any]) -> None:
        e["position"] = ["nan", 0.0, 0.0]

    lines = _edited(sim_trace, "costs", _non_finite)
    lines = _edited([json.loads(line) for line in lines], "agent", _agent)
    trace = tmp_path / "t.jsonl"
    trace.write_text("\n".join(lines) + "\n", encoding="utf-8")
    code, out = _run("plot", str(trace), "-o", str(tmp_path / "p"))
    assert code == 0, out


@pytest.mark.parametrize("period", [math.inf, 1e300, math.nan, 86_400.5, 0.0])
def test_the_ros2_period_is_bounded(period: float) -> None:
    """`--backend ros2 --period inf` reached `pause.wait(inf)`: OverflowError at tick 2 (RUN001, exit 4)."""
    from costbt_backends.ros2.backend import run_options
    from costbt_dsl.backend import RunOptions, RunRequest

    with pytest.raises(
        ValueError, match=r"the ros2 period must be a positive number of seconds, got .* \(at most 86400\)"
    ):
        run_options(RunRequest(RunOptions(), extra={"period": period}))
    assert run_options(RunRequest(RunOptions(), extra={"period": 86_400.0})).period == 86_400.0


@pytest.mark.parametrize(
    ("option", "value", "words"),
    [
        ("--speed", "nan", "--speed must be > 0 and at most 1000"),
        ("--speed", "inf", "--speed must be > 0 and at most 1000"),
        ("--speed", "-1", "--speed must be > 0 and at most 1000"),
        ("--period", "nan", "--period must be wall seconds from 0.001 to 86400"),
        ("--period", "0", "--period must be wall seconds from 0.001 to 86400"),
        ("--period", "-1", "--period must be wall seconds from 0.001 to 86400"),
        ("--period", "1e300", "--period must be wall seconds from 0.001 to 86400"),
    ],
)
def test_the_robot_process_bounds_speed_and_period(option: str, value: str, words: str) -> None:
    """--speed nan/inf raised CellError at the first step (a traceback); --period nan made stop.wait raise,
    --period 0 or below busy-looped. Now each is a usage error (exit 2) before anything starts."""
    tree, scenario = PAPER / "experiment.xml", PAPER / "cooperative.scenario.yaml"
    cmd = [sys.executable, "-m", "costbt_backends.ros2.robot", "--tree", str(tree), "--scenario", str(scenario)]
    done = subprocess.run([*cmd, option, value], capture_output=True, text=True, timeout=60, env=dict(os.environ))
    assert done.returncode == 2, done.stderr
    assert words in done.stderr and "Traceback" not in done.stderr


@pytest.mark.parametrize("period", ["inf", "1e300", "86400.5"])
def test_the_run_commands_period_is_bounded(period: str) -> None:
    """``--period inf`` reached the ros2 backend's wall-clock wait (an OverflowError at tick 2, exit 4)."""
    import subprocess
    import sys

    costbt = str(Path(sys.executable).parent / "costbt")
    hello = str(Path(__file__).resolve().parents[2] / "trees" / "hello.xml")
    done = subprocess.run(
        [costbt, "run", hello, "--backend", "ros2", "--period", period], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 2 and "--period" in done.stderr and "Traceback" not in done.stderr, done.stderr
