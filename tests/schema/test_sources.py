"""What both generators share: the literal patterns agree with BT.CPP's conversion, names are sorted out."""

from __future__ import annotations

import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from lxml import etree

from costbt_dsl.frontends import parse_xml_string
from costbt_dsl.ir.catalogue import Catalogue, NodeSpec, PortSpec
from costbt_dsl.ir.document import POST_CONDITIONS, PRE_CONDITIONS
from costbt_dsl.runtime.convert import ConversionError, convert
from costbt_dsl.schema.sources import (
    LITERAL_PATTERNS,
    REFERENCE_PATTERN,
    SCRIPT_DOCS,
    declared_ports,
    document_catalogue,
    node_specs,
    port_doc,
)
from costbt_dsl.schema.xsd import btcpp_xsd, xml_schema
from costbt_dsl.validate.ports import CONVERTED_TYPES, is_raw_reference

_PIECES = ["0", "1", "7", "42", "-", "+", ".", "e", "E", "x", "X", "f", "a", " ", "\t", "{", "}", "k", "inf", "nan"]
_PIECES += ["infinity", "INF", "NaN", "true", "false", "True", "FALSE", "SUCCESS", "FAILURE", "IDLE", "running"]


def _converts(text: str, port_type: str) -> bool:
    try:
        convert(text, port_type)
    except ConversionError:
        return False
    return True


def test_the_patterns_cover_exactly_the_converted_types() -> None:
    assert set(LITERAL_PATTERNS) == set(CONVERTED_TYPES)
    assert list(SCRIPT_DOCS) == list(PRE_CONDITIONS + POST_CONDITIONS)


@settings(max_examples=400, deadline=None)
@given(st.lists(st.sampled_from(_PIECES), max_size=5).map("".join), st.sampled_from(sorted(LITERAL_PATTERNS)))
def test_a_literal_matches_its_pattern_exactly_when_bt_cpp_converts_it(text: str, port_type: str) -> None:
    literal = re.fullmatch(LITERAL_PATTERNS[port_type], text) is not None
    assert literal == _converts(text, port_type), (text, port_type)
    assert (re.fullmatch(REFERENCE_PATTERN, text) is not None) == is_raw_reference(text), text


@pytest.mark.parametrize(
    ("port_type", "texts"),
    [
        ("int", ["3", " -12 ", "0x1F", "+0X0"]),
        ("unsigned", ["0", "+5", "-0", "0x10"]),
        ("double", ["1", "-1.5e3", ".5", "2.", "inf", "-Infinity", "nan"]),
        ("bool", ["true", "False", "0", " 1 "]),
        ("NodeStatus", ["SUCCESS", " SKIPPED", "IDLE"]),
    ],
)
def test_the_same_literals_pass_the_xsd_as_the_validator(port_type: str, texts: list[str]) -> None:
    """The XSD reads the patterns with libxml2's regular expressions: the same texts pass, and only they."""
    spec = NodeSpec("Typed", "action", (PortSpec("p", "input", port_type, None),), origin="custom")
    schema = xml_schema(_btcpp_with(spec))
    for text in [*texts, "{key}", "three", " {key}", "{}", ""]:
        tree = etree.fromstring(f'<root><BehaviorTree><Typed p="{text}"/></BehaviorTree></root>')
        expected = is_raw_reference(text) or _converts(text, port_type)
        assert schema.validate(tree) == expected, (port_type, text)


def _btcpp_with(spec: NodeSpec) -> etree._Element:
    return btcpp_xsd(Catalogue.builtin().with_specs([spec]))


def test_declared_ports_leave_out_what_no_attribute_can_set() -> None:
    ports = tuple(PortSpec(n, "input") for n in ("ok", "name", "ID", "_skipIf", "1bad", "a.b", "ok"))
    spec = NodeSpec("X", "action", ports)
    assert [p.name for p in declared_ports(spec)] == ["ok"]
    assert port_doc(PortSpec("n", "input", "int", None, "how many", "int")) == "input port (int); required. how many"
    assert port_doc(PortSpec("b", "output", "bool", "true")) == "output port (bool); default 'true'"


def test_a_documents_catalogue_adds_its_models_but_never_structure_names() -> None:
    doc, _ = parse_xml_string(
        '<root BTCPP_format="4"><BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree><TreeNodesModel>'
        '<Action ID="Go"/><Action ID="include"/><SubTree ID="T"/><Action ID="Sequence"/></TreeNodesModel></root>'
    )
    assert doc is not None
    catalogue = document_catalogue(doc)
    ids = [s.id for s in node_specs(catalogue)]
    assert "Go" in ids and "include" in catalogue and "include" not in ids and "SubTree" not in ids
    assert ids == sorted(ids) and catalogue["Sequence"].origin == "builtin"
    assert document_catalogue(None).keys() == document_catalogue(doc).keys() - {"Go", "include"}
