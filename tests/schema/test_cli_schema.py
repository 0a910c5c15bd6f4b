"""``costbt schema`` as a user runs it: one flag, stdout or -o, a document's models, one-line errors."""

from __future__ import annotations

import json
from pathlib import Path

import typer
from lxml import etree
from typer.testing import CliRunner

from costbt_dsl.cli.schema import schema
from costbt_dsl.schema.committed import generic_schemas
from costbt_dsl.schema.xsd_costbt import COSTBT_XSD_FILE

REPO = Path(__file__).resolve().parents[2]
EXPERIMENT = str(REPO / "trees" / "paper" / "experiment.xml")

app = typer.Typer(add_completion=False, pretty_exceptions_enable=False, rich_markup_mode=None)
app.command("schema")(schema)
app.command("other", hidden=True)(lambda: None)  # two commands, so "schema" is a subcommand as in costbt
runner = CliRunner()

_MODELS = """<root BTCPP_format="4"><BehaviorTree ID="T"><MoveTo target="box"/></BehaviorTree>
<TreeNodesModel><Action ID="MoveTo"><input_port name="target"/></Action></TreeNodesModel></root>
"""


def invoke(*args: str) -> tuple[int, str, str]:
    r = runner.invoke(app, ["schema", *args])
    assert "Traceback" not in r.stdout + r.stderr, r.stdout + r.stderr
    return r.exit_code, r.stdout, r.stderr


def test_help_has_an_example() -> None:
    code, out, _ = invoke("--help")
    assert code == 0 and "Example" in out and "costbt schema --json-schema" in out


def test_generic_schemas_on_stdout_are_the_committed_ones() -> None:
    code, out, err = invoke("--json-schema")
    assert (code, err) == (0, "") and out == generic_schemas()["costbt-document.schema.json"]
    code, out, err = invoke("--xsd")
    assert (code, err) == (0, "") and out == generic_schemas()["btcpp-v4.xsd"]


def test_a_documents_schemas_include_its_models(tmp_path: Path) -> None:
    source = tmp_path / "models.xml"
    source.write_text(_MODELS, encoding="utf-8")
    code, out, _ = invoke("--json-schema", str(source))
    assert code == 0
    nodes = json.loads(out)["definitions"]["node"]["properties"]
    assert list(nodes["MoveTo"]["properties"]).count("target") == 1
    target = tmp_path / "deep" / "models.xsd"
    code, out, err = invoke("--xsd", str(source), "-o", str(target))
    assert (code, out, err) == (0, "", "")
    companion = target.parent / COSTBT_XSD_FILE
    assert companion.read_text(encoding="utf-8") == generic_schemas()[COSTBT_XSD_FILE]
    validator = etree.XMLSchema(etree.parse(str(target)))  # the import is found beside it, on disk
    assert validator.validate(etree.parse(str(source)))
    assert not validator.validate(etree.fromstring(_MODELS.replace('target="box"', 'tagret="box"').encode()))
    assert validator.validate(etree.parse(EXPERIMENT))


def test_flags_are_one_of_two(tmp_path: Path) -> None:
    for args in ((), ("--xsd", "--json-schema")):
        code, out, err = invoke(*args)
        assert code == 2 and out == "" and len(err.splitlines()) == 1 and err.startswith("error:"), err
    code, _, err = invoke("--xsd", "-o", str(tmp_path / COSTBT_XSD_FILE))
    assert code == 2 and len(err.splitlines()) == 1


def test_bad_input_is_one_located_line_and_exit_1(tmp_path: Path) -> None:
    code, out, err = invoke("--json-schema", str(tmp_path / "missing.xml"))
    assert code == 1 and out == "" and len(err.splitlines()) == 1 and "missing.xml:1:1: error[SRC001]" in err
    bad = tmp_path / "bad.yaml"
    bad.write_text("trees: [\n", encoding="utf-8")
    code, out, err = invoke("--xsd", str(bad))
    assert code == 1 and out == "" and err.startswith(f"{bad}:") and "error[YAML001]" in err


def test_an_unwritable_output_exits_1(tmp_path: Path) -> None:
    """Exit 3 means "the tree ended in FAILURE": a write failure is one located OUT001 line and exit 1."""
    blocker = tmp_path / "file"
    blocker.write_text("x", encoding="utf-8")
    code, _, err = invoke("--json-schema", "-o", str(blocker / "x.json"))
    assert code == 1 and err.startswith(f"{blocker / 'x.json'}:1:1: error[OUT001]: cannot")
