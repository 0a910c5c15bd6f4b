"""``costbt convert`` as a user runs it: XML ⇄ YAML, stdout or -o, located errors and exit 1, help."""

from __future__ import annotations

import os
from pathlib import Path

import typer
from typer.testing import CliRunner

from costbt_dsl.cli.convert import convert
from costbt_dsl.frontends import load_document
from costbt_dsl.frontends.writers.compare import ir_difference

REPO = Path(__file__).resolve().parents[2]
EXPERIMENT = str(REPO / "trees" / "paper" / "experiment.xml")

app = typer.Typer(add_completion=False, pretty_exceptions_enable=False, rich_markup_mode=None)
app.command("convert")(convert)
app.command("other", hidden=True)(lambda: None)  # two commands, so "convert" is a subcommand as in costbt
runner = CliRunner()


def invoke(*args: str) -> tuple[int, str, str]:
    r = runner.invoke(app, list(args))
    assert "Traceback" not in r.stdout + r.stderr, r.stdout + r.stderr
    return r.exit_code, r.stdout, r.stderr


def test_help_has_an_example() -> None:
    code, out, _ = invoke("convert", "--help")
    assert code == 0 and "Example" in out and "costbt convert" in out


def test_xml_to_yaml_on_stdout_and_back(tmp_path: Path) -> None:
    code, out, err = invoke("convert", EXPERIMENT, "--to", "yaml")
    assert code == 0 and err == "" and out.startswith('comments: ["\\n  The experiment of Fusaro et al.')
    assert "\nBTCPP_format: '4'\n" in out
    yaml_path = tmp_path / "experiment.yaml"
    yaml_path.write_text(out, encoding="utf-8")
    xml_path = tmp_path / "experiment.xml"
    code, out, _ = invoke("convert", str(yaml_path), "--to", "xml", "-o", str(xml_path))
    assert code == 0 and out == ""
    original, _ = load_document(EXPERIMENT)
    again, diagnostics = load_document(str(xml_path))
    assert diagnostics == [] and again is not None
    assert ir_difference(original, again, ignore={"path", "source_syntax"}) is None


def test_output_folder_is_made(tmp_path: Path) -> None:
    out = tmp_path / "new" / "dir" / "t.yaml"
    code, _, _ = invoke("convert", EXPERIMENT, "--to", "yaml", "--output", str(out))
    assert code == 0 and out.is_file()


def test_invalid_yaml_gives_located_errors_and_exit_1(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("trees:\n  - ID: T\n    rooot: {A: }\n", encoding="utf-8")
    code, out, err = invoke("convert", str(bad), "--to", "xml")
    assert code == 1 and out == ""
    assert f"{bad}:3:5: error[YAML003]: unknown key 'rooot'" in err


def test_invalid_xml_gives_located_errors_and_exit_1(tmp_path: Path) -> None:
    bad = tmp_path / "bad.xml"
    bad.write_text('<root BTCPP_format="4">\n<BehaviorTree ID="T"/>\n</root>\n', encoding="utf-8")
    code, out, err = invoke("convert", str(bad), "--to", "yaml")
    assert code == 1 and out == "" and f"{bad}:2:1: error[XML031]" in err


def test_missing_file_and_bad_target(tmp_path: Path) -> None:
    code, _, err = invoke("convert", str(tmp_path / "nope.xml"), "--to", "yaml")
    assert code == 1 and "error[SRC001]" in err
    code, _, _ = invoke("convert", EXPERIMENT, "--to", "json")
    assert code == 2


def test_warnings_are_printed_and_conversion_goes_on(tmp_path: Path) -> None:
    v3 = tmp_path / "v3.xml"
    v3.write_text('<root><BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree></root>\n', encoding="utf-8")
    code, out, err = invoke("convert", str(v3), "--to", "yaml")
    assert code == 0 and "warning[XML007]" in err and "AlwaysSuccess" in out
    assert os.path.basename(str(v3)) in err


def test_xml_to_cbt_and_back(tmp_path: Path) -> None:
    code, out, err = invoke("convert", EXPERIMENT, "--to", "cbt")
    assert code == 0 and err == "" and out.startswith("/*\n  The experiment of Fusaro et al.")
    assert '*/\nroot BTCPP_format="4" main_tree_to_execute="Boxing"\n' in out
    cbt_path = tmp_path / "experiment.cbt"
    cbt_path.write_text(out, encoding="utf-8")
    for target in ("xml", "yaml", "cbt"):
        out_path = tmp_path / f"again.{target}"
        code, out, _ = invoke("convert", str(cbt_path), "--to", target, "-o", str(out_path))
        assert code == 0 and out == ""
        original, _ = load_document(EXPERIMENT)
        again, diagnostics = load_document(str(out_path))
        assert diagnostics == [] and again is not None
        assert ir_difference(original, again, ignore={"path", "source_syntax"}) is None, target
    assert (tmp_path / "again.cbt").read_text(encoding="utf-8") == cbt_path.read_text(encoding="utf-8")


def test_invalid_cbt_gives_located_errors_and_exit_1(tmp_path: Path) -> None:
    bad = tmp_path / "bad.cbt"
    bad.write_text('tree T {\n  Sequence {\n    MoveTo goal="x"\n', encoding="utf-8")
    code, out, err = invoke("convert", str(bad), "--to", "xml")
    assert code == 1 and out == ""
    assert f"{bad}:3:20: error[CBT002]: expected `}}` to close the children of Sequence opened at 2:12" in err
    assert len(err.strip().splitlines()) == 1
