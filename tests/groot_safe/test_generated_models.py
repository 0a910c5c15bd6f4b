"""The ``<TreeNodesModel>`` entries costbt writes: its own node types, declared ROS leaves, never a built-in.

Checked on the written text with lxml and the independent BT.CPP list of :mod:`btcpp_terms`, so that a
file costbt writes loads in BT.CPP terms: every node ID is a BT.CPP 4.10 built-in or declared in the file.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from btcpp_terms import BTCPP_BUILTINS, models_of, parse, undeclared_ids

from costbt_dsl.diagnostics import has_errors
from costbt_dsl.frontends import load_document, parse_xml_string, parse_yaml_string
from costbt_dsl.frontends.writers import write_xml
from costbt_dsl.frontends.writers.compare import ir_difference
from costbt_dsl.ir.document import Document

REPO = Path(__file__).resolve().parents[2]
COST_PORTS = [
    ("input_port", "tasks", "std::string", None),
    ("input_port", "costs", "BT::Any", "{task_costs}"),
    ("input_port", "replan", "bool", "false"),
    ("input_port", "hysteresis", "double", "0"),
]
ALL_THREE = """<root BTCPP_format="4" main_tree_to_execute="T">
  <BehaviorTree ID="T">
    <Sequence>
      <SequenceCosts tasks="a;b"><AlwaysSuccess/><AlwaysSuccess/></SequenceCosts>
      <FallbackCosts tasks="a;b"><AlwaysFailure/><AlwaysSuccess/></FallbackCosts>
      <KeepRunningUntilSuccess><AlwaysSuccess/></KeepRunningUntilSuccess>
      <Inverter><AlwaysFailure/></Inverter>
    </Sequence>
  </BehaviorTree>
</root>
"""


def read_xml(text: str) -> Document:
    doc, diagnostics = parse_xml_string(text, path="t.xml", base_dir="/nonexistent")
    assert doc is not None and not has_errors(diagnostics), diagnostics
    return doc


def ports_of(model: object) -> list[tuple[str, str, str | None, str | None]]:
    return [(p.tag, p.get("name"), p.get("type"), p.get("default")) for p in model]  # type: ignore[attr-defined]


def test_each_costbt_node_type_is_declared_with_its_ports() -> None:
    written = write_xml(read_xml(ALL_THREE))
    models = models_of(parse(written))
    assert sorted(models) == ["FallbackCosts", "KeepRunningUntilSuccess", "SequenceCosts"]
    for control in ("SequenceCosts", "FallbackCosts"):
        assert models[control].tag == "Control"
        assert ports_of(models[control]) == COST_PORTS
        assert all((p.text or "").strip() for p in models[control])  # each port is described
    assert models["KeepRunningUntilSuccess"].tag == "Decorator" and len(models["KeepRunningUntilSuccess"]) == 0
    assert undeclared_ids(written) == set()


def test_only_the_types_the_trees_use_and_never_a_builtin() -> None:
    text = ALL_THREE.replace('<FallbackCosts tasks="a;b"><AlwaysFailure/><AlwaysSuccess/></FallbackCosts>', "")
    written = write_xml(read_xml(text))
    models = models_of(parse(written))
    assert sorted(models) == ["KeepRunningUntilSuccess", "SequenceCosts"]
    assert not set(models) & set(BTCPP_BUILTINS)
    plain = write_xml(
        read_xml(
            '<root BTCPP_format="4"><BehaviorTree ID="T"><Inverter><AlwaysSuccess/></Inverter></BehaviorTree></root>'
        )
    )
    assert "TreeNodesModel" not in plain  # nothing to declare: no element is added


def test_declared_ros_leaves_get_models_with_kind_and_ports() -> None:
    doc, diagnostics = load_document(str(REPO / "examples" / "ros2" / "declared_leaves.xml"))
    assert doc is not None and diagnostics == []
    written = write_xml(doc)
    models = models_of(parse(written))
    assert {k: m.tag for k, m in models.items()} == {
        "BatteryOk": "Condition",
        "NavigateToPose": "Action",
        "Reset": "Action",
        "Say": "Action",
    }
    nav = [(t, n) for t, n, _, _ in ports_of(models["NavigateToPose"])]
    assert nav == [
        ("input_port", "x"),
        ("input_port", "y"),
        ("input_port", "frame"),
        ("output_port", "error_code"),
        ("output_port", "distance_remaining"),
        ("output_port", "recoveries"),
        ("input_port", "action_name"),
    ]
    assert ports_of(models["Say"])[-1] == ("input_port", "topic_name", "std::string", "/chatter")
    assert ports_of(models["BatteryOk"])[0][:2] == ("output_port", "percentage")
    assert undeclared_ids(written) == set()


def test_reading_back_gives_no_new_models_and_the_same_document() -> None:
    for path in ("trees/paper/experiment.xml", "trees/paper/simulation.xml", "examples/ros2/declared_leaves.xml"):
        doc, _ = load_document(str(REPO / path))
        assert doc is not None
        again = read_xml(write_xml(doc))
        assert [m.id for m in again.models] == [m.id for m in doc.models], path
        assert ir_difference(doc, again, ignore={"path", "source_syntax"}) is None, path


def test_a_model_the_user_wrote_wins_and_is_not_repeated() -> None:
    own = ALL_THREE.replace(
        "</root>",
        '  <TreeNodesModel>\n    <Control ID="SequenceCosts">\n'
        '      <input_port name="tasks" type="std::string">our own words</input_port>\n'
        "    </Control>\n  </TreeNodesModel>\n</root>",
    )
    doc = read_xml(own)
    assert [m.id for m in doc.models] == ["SequenceCosts"]
    written = write_xml(doc)
    assert written.count('ID="SequenceCosts"') == 1 and "our own words" in written
    assert sorted(models_of(parse(written))) == ["FallbackCosts", "KeepRunningUntilSuccess", "SequenceCosts"]
    again = read_xml(written)
    assert ir_difference(doc, again, ignore={"path", "source_syntax"}) is None
    assert write_xml(again) == written


def test_a_user_model_equal_to_the_generated_one_reads_as_generated() -> None:
    """Writing the generated entry by hand changes nothing: it is recognised, and written once."""
    written = write_xml(read_xml(ALL_THREE))
    doc = read_xml(written)
    assert doc.models == () and not doc.has_models_element
    assert write_xml(doc) == written


@pytest.mark.parametrize(
    ("source", "expect"),
    [
        ('<root BTCPP_format="4"><BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree></root>', "4"),
        ("<root><BehaviorTree ID='T'><AlwaysSuccess/></BehaviorTree></root>", None),  # v3 stays v3
    ],
)
def test_btcpp_format_is_kept(source: str, expect: str | None) -> None:
    doc, _ = parse_xml_string(source)
    assert doc is not None
    root = parse(write_xml(doc))
    assert root.get("BTCPP_format") == expect


def test_convert_gives_a_yaml_document_without_btcpp_format_the_4_it_is() -> None:
    from costbt_dsl.frontends.writers.xml_writer import as_v4_xml

    doc, diagnostics = parse_yaml_string(
        "trees:\n- ID: T\n  root:\n    KeepRunningUntilSuccess:\n      children: [AlwaysSuccess: {}]\n"
    )
    assert doc is not None and not has_errors(diagnostics) and doc.format_version is None
    written = write_xml(as_v4_xml(doc))
    assert parse(written).get("BTCPP_format") == "4"
    again, diagnostics = parse_xml_string(written)
    assert again is not None and diagnostics == []  # not read as v3: no XML007


def test_compile_emit_xml_writes_the_same_groot_safe_xml(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from costbt_dsl.cli.app import app

    source = tmp_path / "k.yaml"
    source.write_text("trees:\n- ID: T\n  root:\n    KeepRunningUntilSuccess:\n      children: [AlwaysSuccess: {}]\n")
    result = CliRunner().invoke(app, ["compile", str(source), "-o", str(tmp_path / "out"), "--emit", "xml"])
    assert result.exit_code == 0, result.stdout + result.stderr
    written = (tmp_path / "out" / "k.xml").read_text(encoding="utf-8")
    assert parse(written).get("BTCPP_format") == "4"
    assert sorted(models_of(parse(written))) == ["KeepRunningUntilSuccess"]
