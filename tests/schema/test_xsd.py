"""The XSD of BT.CPP v4 XML: every tree and validating corpus file passes its own schema; broken files fail."""

from __future__ import annotations

import os

import pytest
from lxml import etree
from schema_files import TREES, corpus_files, validating

from costbt_dsl.frontends import parse_xml_file, parse_xml_string
from costbt_dsl.ir.catalogue import Catalogue
from costbt_dsl.schema.xsd import EDITOR_ATTRIBUTES, btcpp_xsd, document_xsd, render_xsd, xml_schema
from costbt_dsl.schema.xsd_costbt import XS_NS, costbt_xsd

GENERIC = xml_schema()
_XS = {"xs": XS_NS}
_HEAD = '<root BTCPP_format="4" xmlns:costbt="https://costbt.dev/xml/1">'
_MODELS = """<TreeNodesModel>
  <Action ID="MoveTo"><input_port name="target" default="home">where to go</input_port></Action>
  <Decorator ID="Twice"/>
</TreeNodesModel>"""


def _own(path: str) -> etree.XMLSchema:
    doc, diagnostics = parse_xml_file(path)
    assert doc is not None, diagnostics
    return xml_schema(document_xsd(doc))


def _problems(schema: etree.XMLSchema, tree: etree._Element | etree._ElementTree) -> list[str]:
    schema.validate(tree)
    return [f"{e.line}: {e.message}" for e in schema.error_log]


@pytest.mark.parametrize("path", TREES, ids=os.path.basename)
def test_every_tree_validates(path: str) -> None:
    tree = etree.parse(path)
    assert _problems(GENERIC, tree) == []
    assert _problems(_own(path), tree) == []


def test_every_validating_corpus_file_validates_against_its_own_schema() -> None:
    files = validating(corpus_files())
    assert len(files) >= 65
    for path in files:
        tree = etree.parse(path)
        assert _problems(_own(path), tree) == [], path
        assert _problems(GENERIC, tree) == [], path


def test_every_node_type_is_declared_with_its_ports() -> None:
    schema = btcpp_xsd()
    elements = {el.get("name"): el for el in schema.findall("xs:element", _XS)}
    for spec in Catalogue.builtin().values():
        assert spec.id in elements, spec.id
        declared = {a.get("name") for a in elements[spec.id].iterfind(".//xs:attribute", _XS)}
        assert {p.name for p in spec.ports} <= declared, spec.id
    groups = schema.findall("xs:attributeGroup", _XS)
    assert set(EDITOR_ATTRIBUTES) <= {a.get("name") for g in groups for a in g.iterfind("xs:attribute", _XS)}


def _tree(body: str, extra: str = "") -> str:
    return f'{_HEAD}<BehaviorTree ID="T">{body}</BehaviorTree>{extra}</root>'


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (_tree('<Repeat num_cycle="2"><AlwaysSuccess/></Repeat>'), "attribute 'num_cycle' is not allowed"),
        (_tree('<Custom><Sequence><Delay delay="1"><AlwaysSuccess/></Delay></Sequence></Custom>'), "'delay'"),
        (_tree("<AlwaysSuccess/><AlwaysFailure/>"), "'AlwaysFailure': This element is not expected"),
        (_tree('<Repeat num_cycles="three"><AlwaysSuccess/></Repeat>'), "attribute 'num_cycles'"),
        (_tree('<Repeat num_cycles=" {n}"><AlwaysSuccess/></Repeat>'), "attribute 'num_cycles'"),
        (_tree('<RunOnce then_skip="yes"><AlwaysSuccess/></RunOnce>'), "attribute 'then_skip'"),
        (_tree(""), "Missing child element"),
        (_tree("<Inverter/>"), "Missing child element"),
        (_tree("<Inverter><AlwaysSuccess/><AlwaysSuccess/></Inverter>"), "not expected"),
        (_tree("<AlwaysSuccess><AlwaysFailure/></AlwaysSuccess>"), "not expected"),
        (_tree('<AlwaysSuccess ID="AlwaysSuccess"/>'), "attribute 'ID' is not allowed"),
        (_tree("<Action/>"), "attribute 'ID' is required"),
        (_tree("<AlwaysSuccess/>", "<include/>"), "attribute 'path' is required"),
        (_tree("<AlwaysSuccess/>", "<Palette/>"), "'Palette': This element is not expected"),
        (_tree("<AlwaysSuccess/>", "<TreeNodesModel><Action/></TreeNodesModel>"), "attribute 'ID' is required"),
        (
            _tree("<AlwaysSuccess/>", '<TreeNodesModel><Action ID="A"><port name="x"/></Action></TreeNodesModel>'),
            "port",
        ),
        (
            _tree(
                "<AlwaysSuccess/>",
                '<costbt:Tasks><costbt:Task id="a" position="1;2" weight="1" duration="2"/></costbt:Tasks>',
            ),
            "position",
        ),
        (
            _tree(
                "<AlwaysSuccess/>", '<costbt:Tasks><costbt:Task id="a" position="1;2;3" duration="2"/></costbt:Tasks>'
            ),
            "attribute 'weight' is required",
        ),
        (
            _tree(
                "<AlwaysSuccess/>",
                '<costbt:Tasks><costbt:Task id="a" position="1;2;3" weight="1" duration="0"/></costbt:Tasks>',
            ),
            "duration",
        ),
        (_tree("<AlwaysSuccess/>", '<costbt:CostModel ergonomics="rula"/>'), "ergonomics"),
        (_tree("<AlwaysSuccess/>", '<costbt:CostModel terms="H;X"/>'), "terms"),
        (_tree("<AlwaysSuccess/>", '<costbt:CostModel terms="H" epsilon="0.1" colour="red"/>'), "'colour'"),
        (
            _tree("<AlwaysSuccess/>", '<costbt:WeightSchedule><costbt:Rule eta="1"/></costbt:WeightSchedule>'),
            "attribute 'when' is required",
        ),
        (
            _tree(
                "<AlwaysSuccess/>", '<costbt:WeightSchedule><costbt:Rule when="a" xi="NaN"/></costbt:WeightSchedule>'
            ),
            "xi",
        ),
        (
            _tree(
                "<AlwaysSuccess/>", "<costbt:WeightSchedule><costbt:Default/><costbt:Default/></costbt:WeightSchedule>"
            ),
            "not expected",
        ),
    ],
)
def test_broken_files_fail(text: str, message: str) -> None:
    tree = etree.fromstring(text)
    problems = _problems(GENERIC, tree)
    assert any(message in p for p in problems), problems
    doc, _ = parse_xml_string(text)
    assert doc is not None
    assert any(message in p for p in _problems(xml_schema(document_xsd(doc)), tree))


def test_problems_are_located() -> None:
    text = _tree("\n<Sequence>\n<AlwaysSuccess/>\n<Repeat num_cycle='1'><AlwaysSuccess/></Repeat>\n</Sequence>\n")
    assert _problems(GENERIC, etree.fromstring(text)) == [
        "4: Element 'Repeat', attribute 'num_cycle': The attribute 'num_cycle' is not allowed."
    ]


def test_a_documents_schema_declares_its_models_and_nothing_else_changes() -> None:
    good = _tree('<Twice><MoveTo target="box" _skipIf="done"/></Twice>', _MODELS)
    doc, _ = parse_xml_string(good)
    assert doc is not None
    own = xml_schema(document_xsd(doc))
    assert _problems(own, etree.fromstring(good)) == []
    wrong_port = _tree('<Twice><MoveTo tagret="box"/></Twice>', _MODELS)
    assert any("'tagret' is not allowed" in p for p in _problems(own, etree.fromstring(wrong_port)))
    assert _problems(GENERIC, etree.fromstring(wrong_port)) == []  # without the models: free ports
    two_children = _tree("<Twice><MoveTo/><MoveTo/></Twice>", _MODELS)
    assert any("not expected" in p for p in _problems(own, etree.fromstring(two_children)))
    element = document_xsd(doc).find("xs:element[@name='MoveTo']", _XS)
    assert element is not None
    assert "where to go" in "".join(element.itertext())


def test_costbt_elements_and_foreign_extensions() -> None:
    """Known costbt elements are checked strictly; other namespaces (and misspelt costbt names) pass lax."""
    ok = _tree(
        "<AlwaysSuccess/>",
        '<costbt:Tasks><costbt:Task id="a" position="0.6;0.2;0.9" weight="1.2" duration="12" '
        'mean_duration="robot:14;human:10" horizontal="close" twist="false" agents="robot;human"/></costbt:Tasks>'
        '<costbt:CostModel terms="H;R;E;T" epsilon="0.001" ergonomics="wisha" duration_agent="robot"/>'
        '<costbt:WeightSchedule><costbt:Rule name="n" when="human_present" eta="0.51" rho="0.49"/>'
        '<costbt:Default rho="1"/></costbt:WeightSchedule><x:Extra xmlns:x="urn:x" y="1"/><costbt:Typo/>',
    )
    assert _problems(GENERIC, etree.fromstring(ok)) == []


def test_output_is_deterministic() -> None:
    assert render_xsd(btcpp_xsd()) == render_xsd(btcpp_xsd())
    assert render_xsd(costbt_xsd()).startswith("<?xml version='1.0' encoding='UTF-8'?>\n<xs:schema")
