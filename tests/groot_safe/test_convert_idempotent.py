"""``costbt convert`` in every syntax pair for the paper's trees and the ROS example.

For each source (``.xml``, ``.yaml``, ``.cbt``) and each target syntax: converting the output again gives
the same bytes, the output reads back to the source's document, every source of one document gives the
same XML, and that XML loads in BT.CPP terms (:func:`btcpp_terms.undeclared_ids`).
"""

from __future__ import annotations

from pathlib import Path

import pytest
import typer
from btcpp_terms import parse, undeclared_ids
from typer.testing import CliRunner

from costbt_dsl.cli.convert import convert
from costbt_dsl.frontends import load_document
from costbt_dsl.frontends.writers.compare import ir_difference

REPO = Path(__file__).resolve().parents[2]
DOCUMENTS = ["trees/paper/experiment", "trees/paper/simulation", "examples/ros2/declared_leaves"]
SUFFIXES = {"xml": ".xml", "yaml": ".yaml", "cbt": ".cbt"}

app = typer.Typer(add_completion=False, pretty_exceptions_enable=False, rich_markup_mode=None)
app.command("convert")(convert)
app.command("other", hidden=True)(lambda: None)
runner = CliRunner()


def run_convert(source: Path, to: str, out: Path) -> str:
    result = runner.invoke(app, ["convert", str(source), "--to", to, "-o", str(out)])
    assert result.exit_code == 0, result.stdout + result.stderr
    return out.read_text(encoding="utf-8")


@pytest.mark.parametrize("name", DOCUMENTS, ids=lambda n: n.rsplit("/", 1)[1])
@pytest.mark.parametrize("source_syntax", list(SUFFIXES))
@pytest.mark.parametrize("target", list(SUFFIXES))
def test_convert_is_idempotent_and_lossless(name: str, source_syntax: str, target: str, tmp_path: Path) -> None:
    source = REPO / (name + SUFFIXES[source_syntax])
    first_path = tmp_path / ("once" + SUFFIXES[target])
    first = run_convert(source, target, first_path)
    second_path = tmp_path / ("twice" + SUFFIXES[target])
    second = run_convert(first_path, target, second_path)
    assert second == first
    original, _ = load_document(str(source))
    again, diagnostics = load_document(str(first_path))
    assert original is not None and again is not None
    assert not [d for d in diagnostics if d.is_error]
    assert ir_difference(original, again, ignore={"path", "source_syntax"}) is None


@pytest.mark.parametrize("name", DOCUMENTS, ids=lambda n: n.rsplit("/", 1)[1])
def test_every_source_gives_the_same_xml_and_it_loads_in_btcpp_terms(name: str, tmp_path: Path) -> None:
    texts = {s: run_convert(REPO / (name + suffix), "xml", tmp_path / f"{s}.xml") for s, suffix in SUFFIXES.items()}
    assert texts["yaml"] == texts["xml"] and texts["cbt"] == texts["xml"]
    assert parse(texts["xml"]).get("BTCPP_format") == "4"
    assert undeclared_ids(texts["xml"]) == set()
