"""Every file costbt reads is a regular file: a FIFO (which blocks for ever) or a device (``/dev/zero``, read
for ever) given as a tree, script, scenario, graph.json or trace is one located error and exit 1.

Before, only an ``<include>`` was checked: ``costbt validate pipe.xml`` and the other readers hung.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from costbt_dsl.frontends.text_input import read_regular_file, read_regular_text

COSTBT = str(Path(sys.executable).parent / "costbt")
REPO = Path(__file__).resolve().parents[2]
HELLO = str(REPO / "trees" / "hello.xml")
EXPERIMENT = str(REPO / "trees" / "paper" / "experiment.xml")

#: (the FIFO's name, the command with {f} for it, the code of the one error line)
CASES = [
    ("tree.xml", ["validate", "{f}"], "SRC001"),
    ("tree.yaml", ["validate", "{f}"], "SRC001"),
    ("tree.cbt", ["validate", "{f}"], "SRC001"),
    ("tree", ["validate", "{f}"], "SRC001"),  # no extension: sniffed for XML
    ("s.script.yaml", ["run", HELLO, "--script", "{f}"], "DRY001"),
    ("c.scenario.yaml", ["run", EXPERIMENT, "--backend", "sim", "--scenario", "{f}"], "SIM001"),
    ("t.graph.json", ["run", "{f}"], "GRAPH001"),
    ("t.jsonl", ["plot", "{f}", "-o", "{dir}/plots"], "TRACE001"),
    ("o.jsonl", ["diagram", EXPERIMENT, "--trace", "{f}", "--at", "3", "-o", "{dir}/d.svg"], "OVL001"),
]


@pytest.mark.parametrize(("name", "args", "code"), CASES, ids=[f"{c[0]}-{c[1][0]}" for c in CASES])
def test_a_fifo_is_refused_not_waited_on(tmp_path: Path, name: str, args: list[str], code: str) -> None:
    fifo = tmp_path / name
    os.mkfifo(fifo)
    argv = [a.format(f=fifo, dir=tmp_path) for a in args]
    done = subprocess.run([COSTBT, *argv], capture_output=True, text=True, timeout=60)  # hung for ever before
    assert done.returncode == 1, done.stdout + done.stderr
    lines = [ln for ln in (done.stdout + done.stderr).splitlines() if "error[" in ln]
    assert lines == [f"{fifo}:1:1: error[{code}]: " + lines[0].split(f"error[{code}]: ", 1)[-1]], lines
    assert "not a regular file" in lines[0] and "Traceback" not in done.stderr


def test_devices_and_missing_files_are_refused_with_words() -> None:
    assert read_regular_file("/dev/zero") == (None, "not a regular file")
    assert read_regular_text("/dev/null") == (None, "not a regular file")
    data, problem = read_regular_file("/nonexistent/x.xml")
    assert data is None and problem == "No such file or directory"


def test_a_regular_file_is_read_and_bad_utf8_is_said(tmp_path: Path) -> None:
    good, bad = tmp_path / "a.yaml", tmp_path / "b.yaml"
    good.write_text("x: 1\n", encoding="utf-8")
    bad.write_bytes(b"x: \xff\n")
    assert read_regular_text(str(good)) == ("x: 1\n", None)
    assert read_regular_text(str(bad)) == (None, "not UTF-8 text (byte 3)")
