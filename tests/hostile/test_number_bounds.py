"""Numbers from files are bounded where they are read (issue 13, item 17), not only finite.

A finite but huge number (1e308) passed every "is it finite" check and then overflowed later: a
NaN cost, an overflow warning, a trace costbt could not plot, a singular matrix in the plot, a
message with hundreds of digits. Each case runs the real command and expects one located error
line (or a run-time error naming the key and the bound), never a traceback or exit 70.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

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
