"""``costbt compile`` and ``costbt diagram`` as a user runs them: outputs, exit codes, located errors."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest
import typer
from lxml import etree
from typer.testing import CliRunner

from costbt_dsl.cli.compile import compile_cmd
from costbt_dsl.cli.diagram import diagram
from costbt_dsl.frontends.writers.compare import ir_difference
from costbt_dsl.loader import load
from costbt_dsl.render.layout import COLLAPSE_THRESHOLD

REPO = Path(__file__).resolve().parents[2]
HELLO = str(REPO / "trees" / "hello.xml")
EXPERIMENT = str(REPO / "trees" / "paper" / "experiment.xml")
TRACE = str(REPO / "tests" / "golden" / "experiment.trace.jsonl")
SCHEMA = json.loads((REPO / "schemas" / "graph.schema.json").read_text())
needs_dot = pytest.mark.skipif(shutil.which("dot") is None, reason="graphviz's dot is not installed")

app = typer.Typer(add_completion=False, pretty_exceptions_enable=False, rich_markup_mode=None)
app.command("compile")(compile_cmd)
app.command("diagram")(diagram)
runner = CliRunner()


def invoke(*args: str) -> tuple[int, str, str]:
    r = runner.invoke(app, list(args))
    assert "Traceback" not in r.stdout + r.stderr, r.stdout + r.stderr
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    return r.exit_code, r.stdout, r.stderr


BAD = (
    '<root BTCPP_format="4" main_tree_to_execute="T">\n'
    '  <BehaviorTree ID="T">\n'
    "    <Sequence>\n"
    "      <NoSuchNode/>\n"
    "    </Sequence>\n"
    "  </BehaviorTree>\n"
    "</root>\n"
)


@pytest.mark.parametrize("command", ["compile", "diagram"])
def test_help_has_an_example(command: str) -> None:
    code, out, _ = invoke(command, "--help")
    assert code == 0 and "Example:" in out and f"costbt {command}" in out


def test_compile_writes_the_graph_by_default(tmp_path: Path) -> None:
    code, out, err = invoke("compile", HELLO, "-o", str(tmp_path))
    assert code == 0, err
    target = tmp_path / "hello.graph.json"
    assert out.strip() == str(target)
    data = json.loads(target.read_text())
    jsonschema.validate(data, SCHEMA)
    assert data["graph"]["main_tree"] == "Fetch" and len(data["nodes"]) == 11


def test_compile_emits_everything_asked(tmp_path: Path) -> None:
    emits = "graph,dot,mermaid,nodes" + (",svg,png" if shutil.which("dot") else "")
    code, out, err = invoke("compile", EXPERIMENT, "-o", str(tmp_path / "new"), "--emit", emits)
    assert code == 0, err
    written = out.split()
    suffixes = {"graph": ".graph.json", "dot": ".dot", "mermaid": ".mmd", "nodes": ".nodes.xml"}
    suffixes |= {"svg": ".svg", "png": ".png"}
    assert written == [str(tmp_path / "new" / ("experiment" + suffixes[e])) for e in emits.split(",")]
    assert (tmp_path / "new" / "experiment.dot").read_text() == (REPO / "tests/golden/experiment.dot").read_text()
    assert (tmp_path / "new" / "experiment.mmd").read_text() == (REPO / "tests/golden/experiment.mmd").read_text()
    palette = etree.fromstring((tmp_path / "new" / "experiment.nodes.xml").read_bytes())
    model = palette.find("TreeNodesModel")
    assert model is not None
    ids = {el.get("ID"): el.tag for el in model}
    assert ids["IsHumanDoing"] == "Condition" and ids["MoveTo"] == "Action"
    assert ids["SequenceCosts"] == "Control" and ids["PickAndPlace"] == "SubTree"
    assert "Sequence" not in ids  # built-ins are not part of the document's palette


@pytest.mark.parametrize(("emit", "named"), [("gif", "'gif'"), ("", "at least one"), ("graph,pdf", "'pdf'")])
def test_compile_unknown_emit_is_a_usage_error(tmp_path: Path, emit: str, named: str) -> None:
    code, _, err = invoke("compile", HELLO, "-o", str(tmp_path), "--emit", emit)
    assert code == 2 and err.count("\n") == 1 and "--emit" in err and named in err, err
    assert not list(tmp_path.iterdir())


def test_compile_emits_xml_yaml_and_cbt_that_load_to_the_same_document(tmp_path: Path) -> None:
    code, out, err = invoke("compile", EXPERIMENT, "-o", str(tmp_path), "--emit", "xml,yaml,cbt")
    assert code == 0, err
    names = ("experiment.xml", "experiment.yaml", "experiment.cbt")
    assert out.split() == [str(tmp_path / n) for n in names]
    original = load(EXPERIMENT).document
    for name in names:
        copy = load(str(tmp_path / name))
        assert copy.ok and copy.document is not None and original is not None
        assert ir_difference(original, copy.document, ignore={"source_syntax", "path"}) is None, name


def test_compile_emits_an_xsd_the_source_validates_against(tmp_path: Path) -> None:
    code, out, err = invoke("compile", EXPERIMENT, "-o", str(tmp_path), "--emit", "xsd")
    assert code == 0, err
    assert out.split() == [str(tmp_path / "experiment.xsd"), str(tmp_path / "costbt-xml-1.xsd")]
    schema = etree.XMLSchema(etree.parse(str(tmp_path / "experiment.xsd")))
    assert schema.validate(etree.parse(EXPERIMENT)), schema.error_log
    broken = etree.parse(EXPERIMENT)
    broken.getroot().find("BehaviorTree").append(etree.Element("MoveTo", bogus="1"))
    assert not schema.validate(broken)


def test_compile_never_overwrites_its_input(tmp_path: Path) -> None:
    src = tmp_path / "hello.xml"
    src.write_text(Path(HELLO).read_text())
    code, out, err = invoke("compile", str(src), "-o", str(tmp_path), "--emit", "xml")
    assert code == 1 and err.count("\n") == 1 and out == ""
    assert err.startswith(f"{src}:1:1: error[OUT003]: the output would overwrite '{src}', an input")
    assert src.read_text() == Path(HELLO).read_text()


def test_diagram_of_the_graph_file_equals_the_diagram_of_the_source(tmp_path: Path) -> None:
    assert invoke("compile", EXPERIMENT, "-o", str(tmp_path))[0] == 0
    for style in ("textbook", "groot", "pytrees"):
        from_source = invoke("diagram", EXPERIMENT, "--style", style, "--ports")
        from_graph = invoke("diagram", str(tmp_path / "experiment.graph.json"), "--style", style, "--ports")
        assert from_source == from_graph and from_source[0] == 0


def test_diagram_trace_overlay(tmp_path: Path) -> None:
    out = tmp_path / "at7.mmd"
    code, _, err = invoke(
        "diagram", EXPERIMENT, "--style", "groot", "--ports", "--trace", TRACE, "--at", "7", "-o", str(out)
    )
    assert code == 0, err
    assert out.read_text() == (REPO / "tests/golden/experiment.groot.tick7.mmd").read_text()


@pytest.mark.parametrize(
    ("args", "code", "needle"),
    [
        (["--trace", TRACE, "--at", "21"], 1, f"{TRACE}:"),
        (["--trace", TRACE], 2, "--trace and --at go together"),
        (["--at", "3"], 2, "--trace and --at go together"),
        (["--collapse", "--expand"], 2, "exclude each other"),
        (["--style", "fancy"], 2, "unknown style 'fancy'"),
    ],
)
def test_diagram_errors_are_one_line(args: list[str], code: int, needle: str) -> None:
    got, out, err = invoke("diagram", EXPERIMENT, *args)
    assert (got, out, err.count("\n")) == (code, "", 1) and needle in err, err


def test_help_states_the_collapse_threshold() -> None:
    code, out, _ = invoke("diagram", "--help")
    assert code == 0 and f"more than {COLLAPSE_THRESHOLD} nodes" in " ".join(out.split())


def test_trace_of_another_tree_is_one_located_line(tmp_path: Path) -> None:
    code, _, err = invoke("diagram", HELLO, "--trace", TRACE, "--at", "1")
    assert code == 1 and err == f"{TRACE}:1:1: error[OVL004]: the trace is of tree 'Boxing', not of 'Fetch'\n"


def test_no_dot_on_the_path_is_one_line_in_a_real_process(tmp_path: Path) -> None:
    env = {**os.environ, "PATH": "/nonexistent", "PYTHONPATH": str(REPO)}
    for command in (
        ["diagram", HELLO, "-o", str(tmp_path / "x.png")],
        ["compile", HELLO, "-o", str(tmp_path), "--emit", "svg"],
    ):
        proc = subprocess.run([sys.executable, "-m", "costbt_dsl", *command], capture_output=True, text=True, env=env)
        assert proc.returncode == 1 and proc.stderr.count("\n") == 1, proc.stderr
        assert "graphviz's `dot` program, which is not installed" in proc.stderr and "Traceback" not in proc.stderr


@pytest.mark.parametrize("command", ["compile", "diagram"])
def test_bad_input_exits_1_with_located_diagnostics(tmp_path: Path, command: str) -> None:
    src = tmp_path / "bad.xml"
    src.write_text(BAD)
    code, out, err = invoke(command, str(src), "-o", str(tmp_path / ("out" if command == "compile" else "x.svg")))
    assert code == 1
    assert f"{src}:4:7: error[" in err and "NoSuchNode" in err
    assert out == "" and not (tmp_path / "out").exists() and not (tmp_path / "x.svg").exists()


def test_allow_unknown_accepts_unknown_ids(tmp_path: Path) -> None:
    src = tmp_path / "bad.xml"
    src.write_text(BAD)
    code, _, err = invoke("compile", str(src), "-o", str(tmp_path), "--allow-unknown")
    assert code == 0 and "warning[" in err
    data = json.loads((tmp_path / "bad.graph.json").read_text())
    assert [n["type"] for n in data["nodes"]] == ["Sequence", "NoSuchNode"]


def test_missing_file_exits_1(tmp_path: Path) -> None:
    code, _, err = invoke("diagram", str(tmp_path / "none.xml"))
    assert code == 1 and "error[" in err


def test_diagram_defaults_to_dot_on_stdout() -> None:
    code, out, _ = invoke("diagram", EXPERIMENT)
    assert code == 0 and out == (REPO / "tests/golden/experiment.dot").read_text()


@pytest.mark.parametrize("suffix", [".dot", ".mmd"])
def test_diagram_text_outputs_and_collapse(tmp_path: Path, suffix: str) -> None:
    out = tmp_path / f"exp{suffix}"
    code, stdout, err = invoke("diagram", EXPERIMENT, "-o", str(out), "--collapse", "--style", "textbook")
    assert code == 0, err
    assert stdout.strip() == str(out)
    assert out.read_text() == (REPO / f"tests/golden/experiment.collapsed{suffix}").read_text()


@needs_dot
@pytest.mark.parametrize("suffix", [".svg", ".png", ".pdf"])
def test_diagram_renders_through_dot(tmp_path: Path, suffix: str) -> None:
    out = tmp_path / f"hello{suffix}"
    code, _, err = invoke("diagram", HELLO, "-o", str(out))
    assert code == 0, err
    assert out.stat().st_size > 0
    if suffix == ".svg":
        assert "R→" in out.read_text()


def test_diagram_without_dot_is_one_clear_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(shutil, "which", lambda _name: None)
    code, _, err = invoke("diagram", HELLO, "-o", str(tmp_path / "x.svg"))
    assert code == 1 and err.count("\n") == 1 and "graphviz" in err
    code, _, err = invoke("compile", HELLO, "-o", str(tmp_path), "--emit", "svg")
    assert code == 1 and err.count("\n") == 1 and "graphviz" in err


def test_diagram_unknown_suffix_or_style_is_a_usage_error(tmp_path: Path) -> None:
    code, _, err = invoke("diagram", HELLO, "-o", str(tmp_path / "x.gif"))
    assert code == 2 and "x.gif" in err
    code, _, err = invoke("diagram", HELLO, "--style", "fancy")
    assert code == 2 and err == "error: unknown style 'fancy': choose one of textbook, groot, pytrees\n"
