"""Output files and path options through the command line (issue 13): never a hang, never an input overwritten.

An output (``-o``) is a regular file only: a FIFO or a device is refused (``OUT002``) instead of
waiting for ever for a reader or writing into the device; an output that is one of the command's
inputs is refused (``OUT003``) and left as it was; an output that cannot be written is ``OUT001``.
Each is one located line and exit 1. An empty path option is a usage error (exit 2), not a silent
no-op. A valid document without a tree validates with a ``BLD001`` warning.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from tests.cli.test_paths import HELLO, HELLO_SCRIPT, REPO, costbt, error_lines

EXPERIMENT = REPO / "trees" / "paper" / "experiment.xml"
COOPERATIVE = REPO / "trees" / "paper" / "cooperative.scenario.yaml"


def _fifo(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    os.mkfifo(path)
    return path


@pytest.mark.parametrize(
    ("args", "target"),
    [
        (["convert", "{hello}", "--to", "yaml", "-o", "{fo}/out.yaml"], "{fo}/out.yaml"),
        (["compile", "{hello}", "-o", "{fo}"], "{fo}/hello.graph.json"),
        (["compile", "{hello}", "-o", "{fo}", "--emit", "svg"], "{fo}/hello.svg"),
        (["diagram", "{hello}", "-o", "{fo}/d.dot"], "{fo}/d.dot"),
        (["diagram", "{hello}", "-o", "{fo}/d.svg"], "{fo}/d.svg"),
        (["schema", "--json-schema", "-o", "{fo}/s.json"], "{fo}/s.json"),
    ],
    ids=["convert", "compile-graph", "compile-svg", "diagram-dot", "diagram-svg", "schema"],
)
def test_an_output_that_is_a_fifo_is_refused_not_waited_on(tmp_path: Path, args: list[str], target: str) -> None:
    """``open(path, "w")`` waited for a reader for ever (rc 124 under timeout)."""
    fo = tmp_path / "fo"
    fifo = _fifo(Path(target.format(fo=fo)))
    r = costbt(*(a.format(hello=HELLO, fo=fo) for a in args))
    assert r.returncode == 1, r.stdout + r.stderr
    assert error_lines(r.stderr) == [
        f"{fifo}:1:1: error[OUT002]: the output is a FIFO, not a regular file; write to a file"
    ], r.stderr


def test_a_device_output_is_refused_and_a_write_failure_is_exit_1(tmp_path: Path) -> None:
    """``-o /dev/full`` was exit 3 (which means "the tree ended in FAILURE") with an unlocated line."""
    r = costbt("convert", str(HELLO), "--to", "yaml", "-o", "/dev/full")
    assert r.returncode == 1
    assert error_lines(r.stderr) == [
        "/dev/full:1:1: error[OUT002]: the output is a device, not a regular file; write to a file"
    ]
    blocker = tmp_path / "file"
    blocker.write_text("x", "utf-8")
    r = costbt("schema", "--json-schema", "-o", str(blocker / "x.json"))
    assert r.returncode == 1
    (line,) = error_lines(r.stderr)
    assert line.startswith(f"{blocker / 'x.json'}:1:1: error[OUT001]: cannot create the output's folder: "), line


def test_an_output_that_is_an_input_is_refused_and_left_as_it_was(tmp_path: Path) -> None:
    """``convert hello.xml --to xml -o hello.xml`` rewrote its input (``compile --emit xml`` refused)."""
    hello = tmp_path / "hello.xml"
    shutil.copy(HELLO, hello)
    before = hello.read_bytes()
    linked = tmp_path / "linked.xml"
    os.link(hello, linked)
    for out in (hello, linked):
        r = costbt("convert", str(hello), "--to", "yaml", "-o", str(out))
        assert r.returncode == 1
        assert error_lines(r.stderr) == [
            f"{out}:1:1: error[OUT003]: the output would overwrite '{hello}', an input of this command; write elsewhere"
        ]
    sub = tmp_path / "sub.xml"
    sub.write_text('<root BTCPP_format="4">\n  <BehaviorTree ID="Sub"><AlwaysSuccess/></BehaviorTree>\n</root>\n')
    main = tmp_path / "main.xml"
    main.write_text(
        '<root BTCPP_format="4" main_tree_to_execute="M">\n  <include path="sub.xml"/>\n'
        '  <BehaviorTree ID="M"><SubTree ID="Sub"/></BehaviorTree>\n</root>\n'
    )
    sub_before = sub.read_bytes()
    r = costbt("convert", str(main), "--to", "xml", "-o", str(sub))
    assert r.returncode == 1 and "error[OUT003]" in r.stderr and f"'{sub}'" in r.stderr, r.stderr
    r = costbt("compile", str(hello), "-o", str(tmp_path), "--emit", "xml")
    assert r.returncode == 1
    assert error_lines(r.stderr) == [
        f"{hello}:1:1: error[OUT003]: the output would overwrite '{hello}', an input of this command; write elsewhere"
    ]
    assert hello.read_bytes() == before and sub.read_bytes() == sub_before


def test_an_ordinary_output_is_still_written(tmp_path: Path) -> None:
    out = tmp_path / "deep" / "hello.yaml"
    r = costbt("convert", str(HELLO), "--to", "yaml", "-o", str(out))
    assert r.returncode == 0, r.stderr
    first = out.read_text("utf-8")
    assert "trees:" in first
    out.write_text(first + "# a longer old content, cut when replaced\n" * 20, "utf-8")
    assert costbt("convert", str(HELLO), "--to", "yaml", "-o", str(out)).returncode == 0
    assert out.read_text("utf-8") == first


def test_a_sweep_csv_that_is_a_fifo_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    fifo = _fifo(out / "sweep.csv")
    r = costbt("sweep", str(EXPERIMENT), "--scenario", str(COOPERATIVE), "--grid", "eta=1", "-j", "1", "-o", str(out))
    assert r.returncode == 1, r.stdout + r.stderr
    assert error_lines(r.stderr) == [
        f"{fifo}:1:1: error[OUT002]: the output is a FIFO, not a regular file; write to a file"
    ]
    assert "wrote" not in r.stdout


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["run", "{hello}", "--script", "{script}", "--plots", ""], "--plots needs a folder name"),
        (["run", "{hello}", "--script", ""], "--script needs a file name"),
        (["run", "{hello}", "--backend", "sim", "--scenario", ""], "--scenario needs a file name"),
        (["sweep", "{hello}", "--grid", "eta=1", "-o", ""], "-o/--out needs a folder name"),
        (["sweep", "{hello}", "--grid", "eta=1", "-o", "x", "--scenario", ""], "--scenario needs a file name"),
        (["plot", "t.jsonl", "-o", ""], "-o/--out needs a folder name"),
        (["plot", "t.jsonl", "-o", "x", "--tree", ""], "--tree needs a file name"),
        (["convert", "{hello}", "--to", "yaml", "-o", ""], "-o/--output needs a file name"),
        (["schema", "--xsd", "-o", ""], "-o/--output needs a file name"),
        (["compile", "{hello}", "-o", ""], "-o/--output needs a directory name"),
        (["diagram", "{hello}", "-o", ""], "-o/--output needs a file name"),
        (["diagram", "{hello}", "--trace", "", "--at", "1"], "--trace needs a file name"),
    ],
    ids=lambda v: "-".join(v[:1] + [a for a in v[1:] if a.startswith("-")]) if isinstance(v, list) else "",
)
def test_an_empty_path_option_is_a_usage_error(tmp_path: Path, args: list[str], message: str) -> None:
    """``--plots ''`` ran and wrote no plots, silently; ``sweep -o ''`` said "wrote sweep.csv", then SWEEP008."""
    r = costbt(*(a.format(hello=HELLO, script=HELLO_SCRIPT) for a in args), cwd=tmp_path)
    assert r.returncode == 2, r.stdout + r.stderr
    assert r.stderr.strip() == f"error: {message} (got an empty one)", r.stderr
    assert r.stdout == "" and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("name", "text"),
    [
        ("root.cbt", 'root BTCPP_format="4"\n'),
        ("root.xml", '<root BTCPP_format="4"/>\n'),
        ("palette.xml", '<root BTCPP_format="4">\n  <TreeNodesModel><Action ID="Grab"/></TreeNodesModel>\n</root>\n'),
    ],
)
def test_a_document_without_a_tree_validates_with_a_warning(tmp_path: Path, name: str, text: str) -> None:
    """It validated plainly "ok", then run/compile said BLD001 and diagram "no main tree to compile"."""
    doc = tmp_path / name
    doc.write_text(text, "utf-8")
    r = costbt("validate", str(doc))
    assert r.returncode == 0, r.stderr
    assert r.stderr.splitlines() == [
        f"{doc}:1:1: warning[BLD001]: the document defines no tree: nothing to run, compile or draw "
        "(node models alone are a palette)"
    ]
    assert r.stdout == f"{doc}: ok\n"
    r = costbt("diagram", str(doc), "-o", str(tmp_path / "d.dot"))
    assert r.returncode == 1
    assert error_lines(r.stderr) == [f"{doc}:1:1: error[BLD001]: no main tree to draw: the document defines no tree"]
    assert not (tmp_path / "d.dot").exists()


def test_a_plot_file_that_is_a_fifo_is_refused_before_anything_runs(tmp_path: Path) -> None:
    """matplotlib's savefig waited on a FIFO for ever, in ``costbt plot`` and ``costbt run --plots``."""
    plots = tmp_path / "plots"
    fifo = _fifo(plots / "timeline.png")
    r = costbt("run", str(HELLO), "--script", str(HELLO_SCRIPT), "--plots", str(plots))
    assert r.returncode == 1, r.stdout + r.stderr
    assert error_lines(r.stderr) == [
        f"{fifo}:1:1: error[OUT002]: the output is a FIFO, not a regular file; write to a file"
    ]
    assert "tick(s)" not in r.stdout and not (plots / "trace.jsonl").exists()
    trace = tmp_path / "t.jsonl"
    assert costbt("run", str(HELLO), "--script", str(HELLO_SCRIPT), "--trace", str(trace)).returncode == 0
    r = costbt("plot", str(trace), "-o", str(plots))
    assert r.returncode == 1, r.stdout + r.stderr
    assert error_lines(r.stderr) == [
        f"{fifo}:1:1: error[OUT002]: the output is a FIFO, not a regular file; write to a file"
    ]
