"""The JSON Schema of the YAML syntax: it accepts every document the writer produces, and rejects wrong ones."""

from __future__ import annotations

import json
import os
from typing import Any

import jsonschema
import pytest
import yaml
from schema_files import TREES, corpus_files, validating

from costbt_dsl.frontends import parse_xml_file, parse_xml_string, parse_yaml_string
from costbt_dsl.frontends.writers import write_yaml
from costbt_dsl.frontends.writers.compare import ir_difference
from costbt_dsl.ir.catalogue import Catalogue
from costbt_dsl.ir.document import POST_CONDITIONS, PRE_CONDITIONS
from costbt_dsl.schema.json_schema import (
    MODELINE,
    SCHEMA_URL,
    document_json_schema,
    json_schema,
    render_json_schema,
)
from costbt_dsl.schema.sources import SCRIPT_DOCS

GENERIC = jsonschema.Draft7Validator(json_schema())

_MODELS_XML = """<root BTCPP_format="4">
  <BehaviorTree ID="T"><Sequence><MoveTo target="box"/><Gripper><AlwaysSuccess/></Gripper></Sequence></BehaviorTree>
  <TreeNodesModel>
    <Action ID="MoveTo"><input_port name="target" type="std::string" default="home">where</input_port></Action>
    <Control ID="Gripper"/>
  </TreeNodesModel>
</root>"""


def _errors(validator: jsonschema.Draft7Validator, data: Any) -> list[str]:
    return ["/".join(str(p) for p in e.absolute_path) + ": " + e.message for e in validator.iter_errors(data)]


def _converted(path: str) -> tuple[Any, jsonschema.Draft7Validator]:
    doc, diagnostics = parse_xml_file(path)
    assert doc is not None, diagnostics
    return yaml.safe_load(write_yaml(doc)), jsonschema.Draft7Validator(document_json_schema(doc))


def test_the_schemas_are_valid_draft_07() -> None:
    jsonschema.Draft7Validator.check_schema(json_schema())
    doc, _ = parse_xml_string(_MODELS_XML)
    assert doc is not None
    jsonschema.Draft7Validator.check_schema(document_json_schema(doc))
    assert json_schema()["$id"] == SCHEMA_URL and "$id" not in document_json_schema(doc)


@pytest.mark.parametrize("path", TREES, ids=os.path.basename)
def test_every_tree_converted_to_yaml_validates(path: str) -> None:
    data, own = _converted(path)
    assert _errors(GENERIC, data) == []
    assert _errors(own, data) == []


def test_every_validating_corpus_file_converted_to_yaml_validates() -> None:
    files = validating(corpus_files())
    assert len(files) >= 65  # BT.CPP 4.10 loads 65 of the 97 files; costbt a few more, with warnings
    for path in files:
        data, own = _converted(path)
        assert _errors(GENERIC, data) == [], path
        assert _errors(own, data) == [], path


def test_every_node_type_and_port_has_an_entry_for_completion() -> None:
    nodes = json_schema()["definitions"]["node"]["properties"]
    for spec in Catalogue.builtin().values():
        assert spec.id in nodes
        for port in spec.ports:
            assert port.name in nodes[spec.id]["properties"], (spec.id, port.name)
    assert nodes["Repeat"]["properties"]["num_cycles"]["description"].startswith("input port (int); required")
    assert nodes["SequenceCosts"]["properties"]["costs"]["default"] == "{task_costs}"
    assert set(SCRIPT_DOCS) == set(PRE_CONDITIONS + POST_CONDITIONS)
    assert set(SCRIPT_DOCS) <= set(nodes["AlwaysSuccess"]["properties"])


def test_a_subtree_models_ports_are_described_for_its_id() -> None:
    doc, _ = parse_xml_string(
        '<root BTCPP_format="4"><BehaviorTree ID="Main"><SubTree ID="Pick" object="gear"/></BehaviorTree>'
        '<BehaviorTree ID="Pick"><AlwaysSuccess/></BehaviorTree><TreeNodesModel><SubTree ID="Pick">'
        '<input_port name="object" default="box">what to pick</input_port></SubTree></TreeNodesModel></root>'
    )
    assert doc is not None
    schema = document_json_schema(doc)
    (condition,) = schema["definitions"]["node"]["properties"]["SubTree"]["allOf"]
    assert condition["if"]["properties"]["ID"] == {"const": "Pick"}
    assert condition["then"]["properties"]["object"]["default"] == "box"
    data = yaml.safe_load(write_yaml(doc))
    assert _errors(jsonschema.Draft7Validator(schema), data) == []
    assert "allOf" not in json_schema()["definitions"]["node"]["properties"]["SubTree"]


def test_a_documents_schema_declares_its_models() -> None:
    doc, _ = parse_xml_string(_MODELS_XML)
    assert doc is not None
    schema = document_json_schema(doc)
    move = schema["definitions"]["node"]["properties"]["MoveTo"]
    assert move["properties"]["target"]["default"] == "home"
    assert "where" in move["properties"]["target"]["description"]
    own = jsonschema.Draft7Validator(schema)
    data = yaml.safe_load(write_yaml(doc))
    assert _errors(own, data) == []
    data["trees"][0]["root"]["Sequence"]["children"][0]["MoveTo"]["tagret"] = "box"
    assert [e.split(":")[0] for e in _errors(own, data)] == ["trees/0/root/Sequence/children/0/MoveTo"]
    assert _errors(GENERIC, data) == []  # without the models, MoveTo is a node type with free ports
    data["trees"][0]["root"]["Sequence"]["children"][1] = {"Gripper": {}}
    assert any("children" in e for e in _errors(own, data))  # a control node needs its children


_TREE = "BTCPP_format: '4'\ntrees:\n- ID: T\n  root:\n"


@pytest.mark.parametrize(
    ("text", "where"),
    [
        ("models: []\n", ""),  # no trees
        ("trees: []\nmodles: []\n", ""),  # an unknown document key
        ("trees: {ID: T}\n", "trees"),  # trees is a list
        ("trees:\n- ID: T\n", "trees/0"),  # a tree needs its root
        (_TREE + "    Repeat: {num_cycle: '3', children: [{AlwaysSuccess: {}}]}\n", "trees/0/root/Repeat"),
        (_TREE + "    Sequence: {}\n", "trees/0/root/Sequence"),  # a control node without children
        (_TREE + "    Repeat: {num_cycles: three, children: [{AlwaysSuccess: }]}\n", "trees/0/root/Repeat/num_cycles"),
        (_TREE + "    Sleep: {msec: -5}\n", "trees/0/root/Sleep/msec"),  # unsigned
        (
            _TREE + "    Precondition: {if: a, else: MAYBE, children: [{AlwaysSuccess: }]}\n",
            "trees/0/root/Precondition/else",
        ),
        (
            _TREE + "    Inverter: {children: [{AlwaysSuccess: }, {AlwaysFailure: }]}\n",
            "trees/0/root/Inverter/children",
        ),
        (_TREE + "    AlwaysSuccess: {children: [{AlwaysFailure: }]}\n", "trees/0/root/AlwaysSuccess"),
        (_TREE + "    AlwaysSuccess: {}\n    AlwaysFailure: {}\n", "trees/0/root"),  # two keys
        (_TREE + "    MyAction: {goal: [1, 2]}\n", "trees/0/root/MyAction/goal"),  # attributes are scalars
        (_TREE + "    MyAction: {ID: MyAction}\n", "trees/0/root/MyAction"),  # the key is the ID
        (_TREE + "    Action: {goal: x}\n", "trees/0/root/Action"),  # the explicit form needs an ID
        (_TREE + "    Script: {code: {a: 1}}\n", "trees/0/root/Script/code"),  # a port is a scalar
        ("trees: []\ntasks:\n- {id: a, position: [1, 2], weight: 1, duration: 3}\n", "tasks/0/position"),
        ("trees: []\ntasks:\n- {id: a, position: [1, 2, 3], weight: heavy, duration: 3}\n", "tasks/0/weight"),
        ("trees: []\ntasks:\n- {id: a, position: [1, 2, 3], weight: 1}\n", "tasks/0"),  # no duration
        (
            "trees: []\ntasks:\n- {id: a, position: [1, 2, 3], weight: 1, duration: 3, agents: [cat]}\n",
            "tasks/0/agents/0",
        ),
        ("trees: []\ncost_model: {ergonomics: rula}\n", "cost_model/ergonomics"),
        ("trees: []\ncost_model: {terms: [H, X]}\n", "cost_model/terms/1"),
        ("trees: []\nschedule: {rules: [{eta: 1}]}\n", "schedule/rules/0"),  # a rule needs its condition
        ("trees: []\nschedule: {rules: [{when: a, eta: -1}]}\n", "schedule/rules/0/eta"),
        ("trees: []\nmodels:\n- {kind: service, ID: X}\n", "models/0/kind"),
        ("trees: []\nmodels:\n- {ID: X, ports: [{direction: input}]}\n", "models/0/ports/0"),
        ("trees: []\nincludes:\n- {ros_pkg: x}\n", "includes/0"),
    ],
)
def test_wrong_documents_are_rejected_where_they_are_wrong(text: str, where: str) -> None:
    errors = _errors(GENERIC, yaml.safe_load(text))
    assert errors, text
    assert where in [e.split(": ")[0] for e in errors], errors


def test_what_the_front_end_reads_as_text_is_accepted() -> None:
    text = _TREE + (
        "    Sequence:\n"
        "      name: s\n"
        "      _skipIf: done\n"
        "      _while: true\n"
        "      _description: editor text\n"
        "      children:\n"
        "      - Repeat: {num_cycles: 3, children: [{AlwaysSuccess: }]}\n"
        "      - Repeat: {num_cycles: '{n}', children: [{Sleep: {msec: ' 0x10 '}}]}\n"
        "      - RunOnce: {then_skip: False, children: [{Delay: {delay_msec: '5', children: [{AlwaysSuccess: }]}}]}\n"
        "      - SubTree: {ID: Other, _autoremap: true, goal: '{g}'}\n"
        "      - Action: {ID: Custom, speed: 1.5}\n"
        "      - SubTree: {ID: 42}\n"
        "      - CustomThing:\n"
        "      - SequenceWithMemory: {xml: {tag: SequenceStar}, children: [{AlwaysSuccess: }]}\n"
        "tasks:\n- {id: a, position: ['1', 2, 3.5], weight: '0.5', duration: 4, twist: 'false', horizontal: far}\n"
    )
    doc, diagnostics = parse_yaml_string(text)
    assert doc is not None and not [d for d in diagnostics if d.code.startswith("YAML")]
    assert _errors(GENERIC, yaml.safe_load(text)) == []


def test_the_modeline_is_a_comment_the_front_end_ignores() -> None:
    path = TREES[0]
    doc, _ = parse_xml_file(path)
    assert doc is not None
    again, diagnostics = parse_yaml_string(MODELINE + "\n" + write_yaml(doc), path=path, base_dir=os.path.dirname(path))
    assert again is not None and not [d for d in diagnostics if d.code.startswith("YAML")]
    assert ir_difference(doc, again) is None
    assert MODELINE == f"# yaml-language-server: $schema={SCHEMA_URL}"


def test_rendering_is_deterministic_sorted_json() -> None:
    text = render_json_schema(json_schema())
    assert text == render_json_schema(json_schema()) and text.endswith("}\n")
    data = json.loads(text)
    assert text == json.dumps(data, indent=2, sort_keys=True, ensure_ascii=False) + "\n"


def test_weights_and_epsilon_have_the_checkers_bounds() -> None:
    """The editor's schema says what COST032/COST021 say: weights 0..1e6, epsilon 1e-9..1e6 m."""
    experiment = os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "..", "trees", "paper", "experiment.xml"
    )
    data, _own = _converted(experiment)
    assert _errors(GENERIC, data) == []
    data["schedule"]["rules"][0]["eta"] = 2e6
    data["cost_model"]["epsilon"] = 1e-12
    assert sorted(_errors(GENERIC, data)) == [
        "cost_model/epsilon: 1e-12 is not valid under any of the given schemas",  # (a number, or text of one)
        "schedule/rules/0/eta: 2000000.0 is not valid under any of the given schemas",
    ]
    data["schedule"]["rules"][0]["eta"] = 1e6
    data["cost_model"]["epsilon"] = 1e-9
    assert _errors(GENERIC, data) == []  # the bounds themselves are allowed
