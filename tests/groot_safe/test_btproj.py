"""``costbt convert --to btproj``: a Groot2 project that includes the trees and lists the palette."""

from __future__ import annotations

from pathlib import Path

import typer
from btcpp_terms import BTCPP_BUILTINS, models_of, parse, undeclared_ids, used_ids
from lxml import etree
from typer.testing import CliRunner

from costbt_dsl.cli.convert import convert
from costbt_dsl.frontends import load_document
from costbt_dsl.frontends.writers.compare import ir_difference

REPO = Path(__file__).resolve().parents[2]
EXPERIMENT = REPO / "trees" / "paper" / "experiment"
ROS_EXAMPLE = REPO / "examples" / "ros2" / "declared_leaves.xml"
COSTBT_TYPES = {"SequenceCosts", "FallbackCosts", "KeepRunningUntilSuccess"}

app = typer.Typer(add_completion=False, pretty_exceptions_enable=False, rich_markup_mode=None)
app.command("convert")(convert)
app.command("other", hidden=True)(lambda: None)
runner = CliRunner()


def project(source: Path, out: Path) -> etree._Element:
    result = runner.invoke(app, ["convert", str(source), "--to", "btproj", "-o", str(out)])
    assert result.exit_code == 0, result.stdout + result.stderr
    return etree.parse(str(out)).getroot()


def included(root: etree._Element, out: Path) -> list[Path]:
    return [(out.parent / inc.get("path")).resolve() for inc in root.findall("include")]


def test_an_xml_document_is_included_where_it_is(tmp_path: Path) -> None:
    out = tmp_path / "groot" / "experiment.btproj"
    root = project(EXPERIMENT.with_suffix(".xml"), out)
    assert root.tag == "root" and root.get("BTCPP_format") == "4" and root.get("project_name") == "experiment"
    assert included(root, out) == [EXPERIMENT.with_suffix(".xml").resolve()]
    assert root.findall("BehaviorTree") == []  # the trees are in the included file
    palette = models_of(root)
    assert not set(palette) & set(BTCPP_BUILTINS)  # built-ins are not repeated
    assert set(palette) == COSTBT_TYPES | {"IsHumanDoing", "MoveTo", "Pick", "Place", "PickAndPlace"}
    assert palette["SequenceCosts"].tag == "Control" and palette["PickAndPlace"].tag == "SubTree"
    assert [p.get("name") for p in palette["SequenceCosts"]] == ["tasks", "costs", "replan", "hysteresis"]


def test_a_yaml_document_gets_an_xml_copy_beside_the_project(tmp_path: Path) -> None:
    out = tmp_path / "cell.btproj"
    root = project(EXPERIMENT.with_suffix(".yaml"), out)
    [trees] = included(root, out)
    assert trees == (tmp_path / "cell.xml").resolve() and trees.is_file()
    text = trees.read_text(encoding="utf-8")
    assert undeclared_ids(text) == set()
    original, _ = load_document(str(EXPERIMENT.with_suffix(".xml")))
    copy, diagnostics = load_document(str(trees))
    assert diagnostics == [] and ir_difference(original, copy, ignore={"path", "source_syntax"}) is None
    # every node the included trees use is a built-in or in the project's palette
    assert used_ids(parse(text)) - set(BTCPP_BUILTINS) <= set(models_of(root))


def test_declared_ros_leaves_are_in_the_palette(tmp_path: Path) -> None:
    out = tmp_path / "ros.btproj"
    palette = models_of(project(ROS_EXAMPLE, out))
    assert {k: v.tag for k, v in palette.items() if k not in COSTBT_TYPES} == {
        "BatteryOk": "Condition",
        "NavigateToPose": "Action",
        "Reset": "Action",
        "Say": "Action",
    }


def test_btproj_needs_an_output_file() -> None:
    result = runner.invoke(app, ["convert", str(ROS_EXAMPLE), "--to", "btproj"])
    assert result.exit_code == 2 and "--to btproj needs -o" in result.stderr
