"""ROS leaves declared in a document: XML, YAML and the DSL read them to one IR, located, comments kept."""

from __future__ import annotations

from pathlib import Path

import pytest

from costbt_dsl.diagnostics import Diagnostic
from costbt_dsl.frontends import _cbt_raw, parse_cbt_string, parse_xml_string, parse_yaml_string
from costbt_dsl.frontends._cbt_lark import lark_parser
from costbt_dsl.frontends.cbt_frontend import read_raw
from costbt_dsl.frontends.writers import write_cbt, write_xml, write_yaml
from costbt_dsl.frontends.writers.compare import ir_difference
from costbt_dsl.ir.document import Document
from costbt_dsl.ir.ros import RosLeaf

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "ros2" / "declared_leaves"
IGNORED = {"source_syntax", "path"}

XML = """<root BTCPP_format="4" xmlns:costbt="https://costbt.dev/xml/1">
<BehaviorTree ID="T"><Nav x="1"/></BehaviorTree>
<costbt:RosInterfaces path="ifaces;more" distro="humble"/>
<costbt:RosNodes>
  <!-- the navigator -->
  <costbt:Action ID="Nav" action_name="nav" type="nav2_msgs/action/Navigate" result_timeout="60" server_timeout="5">
    <costbt:Input port="x" field="pose.pose.position.x"/>
    <!-- where -->
    <costbt:Input port="frame" field="pose.header.frame_id" default="map"/>
    <costbt:Feedback port="left" field="distance_remaining"/>
  </costbt:Action>
</costbt:RosNodes>
</root>
"""

YAML = """BTCPP_format: "4"
trees:
- ID: T
  root:
    Nav: {x: '1'}
ros_interfaces: {path: [ifaces, more], distro: humble}
ros_nodes:
- comments: [' the navigator ']
  ID: Nav
  kind: action
  action_name: nav
  type: nav2_msgs/action/Navigate
  result_timeout: 60
  server_timeout: 5
  ports:
  - {input: x, field: pose.pose.position.x}
  - {comments: [' where '], input: frame, field: pose.header.frame_id, default: map}
  - {feedback: left, field: distance_remaining}
"""

CBT = """root BTCPP_format="4"
tree T { Nav x="1" }
ros interfaces { path = ["ifaces", "more"]  distro = humble }
// the navigator
ros action Nav "nav" nav2_msgs/action/Navigate {
  result_timeout = 60
  server_timeout = 5
  in x = pose.pose.position.x
  // where
  in frame = pose.header.frame_id default "map"
  feedback left = distance_remaining
}
"""


def _read(syntax: str, text: str) -> tuple[Document | None, list[Diagnostic]]:
    reader = {"xml": parse_xml_string, "yaml": parse_yaml_string, "cbt": parse_cbt_string}[syntax]
    return reader(text, path=f"doc.{syntax}")


def _leaf(syntax: str, text: str) -> RosLeaf:
    doc, diagnostics = _read(syntax, text)
    assert doc is not None and diagnostics == [], diagnostics
    return doc.ros_leaves[0]


def test_the_three_syntaxes_give_one_ir() -> None:
    xml, _ = _read("xml", XML)
    yaml, _ = _read("yaml", YAML)
    cbt, _ = _read("cbt", CBT)
    assert xml is not None and yaml is not None and cbt is not None
    assert ir_difference(xml.ros_leaves, yaml.ros_leaves) is None
    assert ir_difference(xml.ros_leaves, cbt.ros_leaves) is None
    assert ir_difference(xml.ros_settings, cbt.ros_settings) is None
    assert ir_difference(xml.ros_settings, yaml.ros_settings) is None
    leaf = xml.ros_leaves[0]
    assert (leaf.id, leaf.kind, leaf.ros_name, leaf.type) == ("Nav", "action", "nav", leaf.type)
    assert leaf.options == (("result_timeout", "60"), ("server_timeout", "5"))  # source order, raw text
    assert [(p.port, p.role, p.default) for p in leaf.ports] == [
        ("x", "input", None),
        ("frame", "input", "map"),
        ("left", "feedback", None),
    ]
    assert xml.ros_settings is not None and xml.ros_settings.interfaces == ("ifaces", "more")


def test_the_example_files_hold_one_document() -> None:
    docs = []
    for suffix, reader in ((".xml", parse_xml_string), (".yaml", parse_yaml_string), (".cbt", parse_cbt_string)):
        path = EXAMPLE.with_suffix(suffix)
        doc, diagnostics = reader(path.read_text(encoding="utf-8"), path=str(path), base_dir=str(path.parent))
        assert doc is not None and diagnostics == [], (suffix, diagnostics)
        docs.append(doc)
    assert [leaf.kind for leaf in docs[0].ros_leaves] == ["action", "service", "publisher", "subscriber"]
    assert ir_difference(docs[0], docs[1], IGNORED) is None
    assert ir_difference(docs[0], docs[2], IGNORED) is None


@pytest.mark.parametrize(
    ("syntax", "text", "where"),
    [
        ("xml", XML, {"id": (6, 18), "ros_name": (6, 27), "type": (6, 45), "result_timeout": (6, 78)}),
        ("yaml", YAML, {"id": (9, 3), "ros_name": (11, 3), "type": (12, 3), "result_timeout": (13, 3)}),
        ("cbt", CBT, {"id": (5, 12), "ros_name": (5, 16), "type": (5, 22), "result_timeout": (6, 3)}),
    ],
)
def test_every_value_is_located(syntax: str, text: str, where: dict[str, tuple[int, int]]) -> None:
    leaf = _leaf(syntax, text)
    for name, (line, column) in where.items():
        span = leaf.field_span(name)
        assert span is not None and (span.line, span.column) == (line, column), (name, span)
    frame = leaf.ports[1]
    field = frame.field_span("field")
    assert field is not None and field.line == {"xml": 9, "yaml": 17, "cbt": 10}[syntax]
    assert [n for n, _ in leaf.field_spans] == ["id", "ros_name", "type", "result_timeout", "server_timeout"]
    assert [n for n, _ in frame.field_spans] == ["port", "field", "default"]


@pytest.mark.parametrize(("syntax", "text"), [("xml", XML), ("yaml", YAML), ("cbt", CBT)])
def test_comments_are_kept(syntax: str, text: str) -> None:
    leaf = _leaf(syntax, text)
    assert leaf.comments_before == (" the navigator ",)
    assert [p.comments_before for p in leaf.ports] == [(), (" where ",), ()]


@pytest.mark.parametrize(("syntax", "text"), [("xml", XML), ("yaml", YAML), ("cbt", CBT)])
def test_every_writer_gives_the_same_ir_back(syntax: str, text: str) -> None:
    doc, _ = _read(syntax, text)
    assert doc is not None
    for write, reader in (
        (write_xml, parse_xml_string),
        (write_yaml, parse_yaml_string),
        (write_cbt, parse_cbt_string),
    ):
        again, diagnostics = reader(write(doc), path=doc.path)
        assert again is not None and diagnostics == [], diagnostics
        assert ir_difference(doc.ros_leaves, again.ros_leaves) is None
        assert ir_difference(doc.ros_settings, again.ros_settings) is None
        assert write(again) == write(doc)  # the writers are stable


# -- what the front ends refuse ---------------------------------------------------------------------------------

_HEAD = '<root BTCPP_format="4" xmlns:costbt="https://costbt.dev/xml/1">\n<costbt:RosNodes>\n'


@pytest.mark.parametrize(
    ("syntax", "text", "code", "line", "column"),
    [
        ("xml", _HEAD + '<costbt:Action ID="N" type="p/A"/>\n</costbt:RosNodes></root>', "TASK003", 3, 1),
        ("xml", _HEAD + '<costbt:Service service_name="s" type="p/A"/>\n</costbt:RosNodes></root>', "TASK003", 3, 1),
        (
            "xml",
            _HEAD + '<costbt:Action ID="N" action_name="a" type="p/A"><costbt:Goal port="x" field="y"/>'
            "</costbt:Action>\n</costbt:RosNodes></root>",
            "TASK002",
            3,
            50,
        ),
        (
            "xml",
            _HEAD + '<costbt:Action ID="N" action_name="a" type="p/A"><costbt:Input port="x"/>'
            "</costbt:Action>\n</costbt:RosNodes></root>",
            "TASK003",
            3,
            50,
        ),
        (
            "xml",
            _HEAD + '<costbt:Action ID="N" action_name="a" type="p/A"><costbt:Input port="x" field="y" size="3"/>'
            "</costbt:Action>\n</costbt:RosNodes></root>",
            "TASK004",
            3,
            83,
        ),
        ("xml", _HEAD + "<Action/>\n</costbt:RosNodes></root>", "TASK002", 3, 1),
        (
            "xml",
            '<root BTCPP_format="4" xmlns:costbt="https://costbt.dev/xml/1">\n'
            '<costbt:RosInterfaces path="a"/>\n<costbt:RosInterfaces path="b"/>\n</root>',
            "TASK002",
            3,
            1,
        ),
        ("yaml", "trees: []\nros_nodes:\n- {ID: N, kind: action, type: p/A}\n", "YAML004", 3, 3),
        ("yaml", "trees: []\nros_nodes:\n- {ID: N, kind: action, action_name: a, type: [p]}\n", "YAML002", 3, 47),
        (
            "yaml",
            "trees: []\nros_nodes:\n"
            "- {ID: N, kind: action, action_name: a, type: p/A, ports: [{input: x, output: y}]}\n",
            "YAML003",
            3,
            60,
        ),
        (
            "yaml",
            "trees: []\nros_nodes:\n- {ID: N, kind: action, action_name: a, type: p/A, ports: [{input: x}]}\n",
            "YAML004",
            3,
            60,
        ),
        ("yaml", "trees: []\nros_interfaces: {path: [a], paths: [b]}\n", "YAML003", 2, 29),
        ("cbt", 'ros action N "a" p/A {\n  timeout = 1\n  timeout = 2\n}\n', "CBT006", 3, 3),
        ("cbt", 'ros action N "a" p/A { result_timeout = [1] }\n', "CBT005", 1, 41),
        ("cbt", "ros settings { distro = humble }\n", "CBT007", 1, 5),
        ("cbt", "ros interfaces { distros = humble }\n", "CBT004", 1, 18),
        ("cbt", "ros interfaces { }\nros interfaces { }\n", "CBT006", 2, 1),
        ("cbt", 'ros action N "a" {}\n', "CBT001", 1, 18),
        ("cbt", 'ros action N "a" p/A { in x pose }\n', "CBT001", 1, 29),
    ],
)
def test_front_end_problems_are_located(syntax: str, text: str, code: str, line: int, column: int) -> None:
    _, diagnostics = _read(syntax, text)
    found = [(d.code, d.span.line, d.span.column) for d in diagnostics]
    assert (code, line, column) in found, [f"{d.code} {d.span.line}:{d.span.column} {d.message}" for d in diagnostics]


# -- the DSL's two readers ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text",
    [
        CBT,
        'ros publisher Say "/chatter" "std_msgs/msg/String" {}',
        'ros action A "a" p/A { in = 5  in x = y  out z = "w[0].v" default "d"  qos = default }',
        'ros subscriber S "~/s" p/msg/S {\n  /* a */ out p = data // b\n  max_age = 0.5\n}',
        'ros interfaces { path = "one" }\nros interfaces { path = [] distro = "jazzy" }',
        'tree ros { ros }\nros client C "c" p/C { feedback f = g }',
    ],
)
def test_the_fast_reader_reads_what_lark_reads(text: str) -> None:
    assert read_raw(text, fast=True) == read_raw(text, fast=False)


def test_the_grammar_and_the_fast_reader_share_the_ros_type_pattern() -> None:
    terminals = {t.name: t.pattern.value for t in lark_parser().terminals}
    assert terminals["ROS_TYPE"] == _cbt_raw.ROS_TYPE


def test_ros_is_a_keyword_only_at_the_top() -> None:
    doc, diagnostics = parse_cbt_string('root BTCPP_format="4"\ntree ros { ros name="r" }\n')
    assert doc is not None and diagnostics == [] and doc.trees[0].root is not None
    assert doc.trees[0].id == "ros" and doc.trees[0].root.id == "ros" and doc.ros_leaves == ()


def test_a_document_without_declarations_is_unchanged() -> None:
    doc, _ = parse_xml_string('<root BTCPP_format="4"><BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree></root>')
    assert doc is not None and doc.ros_leaves == () and doc.ros_settings is None
    assert "costbt" not in write_xml(doc) and "ros" not in write_cbt(doc) and "ros_" not in write_yaml(doc)
