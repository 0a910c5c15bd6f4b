"""The YAML front end and writer: XML → YAML → IR is the XML's IR; YAML errors are located; no crash."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from syntax_corpus import (
    V3_NAMES,
    assert_converted_files_validate_the_same,
    assert_through_syntax,
    corpus_files,
    corpus_files_if_present,
)

from costbt_dsl.diagnostics import has_errors
from costbt_dsl.frontends import load_document, parse_xml_file, parse_xml_string
from costbt_dsl.frontends.writers import write_xml, write_yaml
from costbt_dsl.frontends.writers.compare import ir_difference
from costbt_dsl.frontends.yaml_frontend import CODES, parse_yaml_string
from costbt_dsl.ir.document import Document
from costbt_dsl.loader import load

REPO = Path(__file__).resolve().parents[2]
TREES = sorted(str(p) for p in [*REPO.glob("trees/*.xml"), *REPO.glob("trees/paper/*.xml")])


def via_yaml(doc: Document, path: str) -> Document:
    """``doc`` written as YAML and read again as if it were ``path`` (includes resolve the same way)."""
    again, diagnostics = parse_yaml_string(write_yaml(doc), path=path, base_dir=os.path.dirname(path) or ".")
    assert again is not None, diagnostics
    assert not [d for d in diagnostics if d.code.startswith("YAML")], diagnostics
    return again


@pytest.mark.parametrize("path", TREES, ids=os.path.basename)
def test_trees_through_yaml(path: str) -> None:
    doc, diagnostics = parse_xml_file(path)
    assert doc is not None and not has_errors(diagnostics)
    again = via_yaml(doc, path)
    assert ir_difference(doc, again) is None
    assert write_xml(again) == write_xml(doc)  # XML → YAML → XML gives the same XML
    assert again.source_syntax == "yaml"


def test_corpus_through_yaml() -> None:
    checked = 0
    for path in corpus_files():
        doc, diagnostics = parse_xml_file(path)
        if doc is None or has_errors(diagnostics):
            continue
        assert ir_difference(doc, via_yaml(doc, path)) is None, path
        checked += 1
    assert checked >= 50


def test_loader_validates_yaml_as_xml(tmp_path: Path) -> None:
    """The converted file validates the same: same codes (the XML front end's own warnings aside)."""
    checked = assert_converted_files_validate_the_same(TREES + corpus_files_if_present(), tmp_path, write_yaml, ".yaml")
    assert checked >= len(TREES)


def test_load_document_reads_yaml(tmp_path: Path) -> None:
    for name in ("t.yaml", "t.yml"):
        (tmp_path / name).write_text("BTCPP_format: '4'\ntrees:\n  - ID: T\n    root: {AlwaysSuccess: }\n")
        doc, diagnostics = load_document(str(tmp_path / name))
        assert doc is not None and diagnostics == []
        assert doc.trees[0].root is not None and doc.trees[0].root.id == "AlwaysSuccess"
        assert doc.trees[0].root.span.line == 4 and doc.trees[0].root.span.column == 12


def test_every_key_of_the_format(tmp_path: Path) -> None:
    text = """\
BTCPP_format: "4"
main_tree_to_execute: Main
root_attributes: {project: demo}
trees:
  - ID: Main
    comments: [" the main tree "]
    attributes: {_description: main}
    root:
      Sequence:
        name: seq
        z: 1
        a: true
        children:
          - Action: {ID: Say, message: "hi"}
          - SubTree: {ID: Sub, _autoremap: "true"}
          - Parallel:
              success_count: "-1"
              children:
                - AlwaysSuccess:
        comments_end: [" after "]
  - ID: Sub
    root: {AlwaysFailure: {}}
models:
  - kind: action
    ID: Say
    editable: true
    metadata: [[color, red]]
    ports:
      - {name: message, direction: input, type: std::string, default: hello, description: what}
tasks:
  - id: gear1
    weight: 1.5
    position: [0.6, 0.2, 0.9]
    duration: 12
    mean_duration: {robot: 14, human: 10}
    horizontal: moderate
    twist: false
    agents: [robot]
cost_model: {terms: [H, R], ergonomics: niosh}
schedule:
  rules:
    - {name: worker, when: human_present, eta: 0.51, rho: 0.49, xi: 0.6}
  default: {rho: 1}
comments_end: [" the end "]
"""
    doc, diagnostics = parse_yaml_string(text, path="f.yaml")
    assert doc is not None and diagnostics == [], diagnostics
    seq = doc.trees[0].root
    assert seq is not None and [a.name for a in seq.attributes] == ["z", "a"] and seq.attributes[1].value == "true"
    say, sub, par = seq.children
    assert (say.id, say.syntax, say.tag) == ("Say", "explicit", "Action")
    assert (sub.id, sub.subtree_id, sub.syntax) == ("SubTree", "Sub", "explicit")
    assert (par.id, par.children[0].id, par.attributes[0].value) == ("Parallel", "AlwaysSuccess", "-1")
    assert doc.tasks[0].position == (0.6, 0.2, 0.9) and doc.tasks[0].duration_mean == (("robot", 14.0), ("human", 10.0))
    assert doc.schedule is not None and doc.schedule.default.weights.rho == 1 and doc.schedule.default.weights.eta == 0
    # YAML → XML → IR and YAML → YAML → IR keep all of it.
    xml_doc, xml_diagnostics = parse_xml_string(write_xml(doc), path="f.yaml")
    assert xml_doc is not None and not has_errors(xml_diagnostics)
    assert ir_difference(doc, xml_doc) is None
    again, _ = parse_yaml_string(write_yaml(doc), path="f.yaml")
    assert ir_difference(doc, again) is None


def test_v3_names_survive_yaml() -> None:
    doc, _ = parse_xml_string(V3_NAMES)
    assert doc is not None
    text = assert_through_syntax(doc, write_yaml, parse_yaml_string)
    assert "xml: {tag: SequenceStar}" in text and "xml: {tag: SubTreePlus}" in text


def test_includes_of_xml_and_yaml_files(tmp_path: Path) -> None:
    (tmp_path / "sub.xml").write_text(
        '<root BTCPP_format="4"><BehaviorTree ID="X"><AlwaysSuccess/></BehaviorTree></root>', encoding="utf-8"
    )
    (tmp_path / "sub.yaml").write_text("BTCPP_format: '4'\ntrees: [{ID: Y, root: {AlwaysFailure: }}]\n")
    main = tmp_path / "main.yaml"
    main.write_text("includes: [{path: sub.xml}, {path: sub.yaml}]\ntrees: [{ID: M, root: {SubTree: {ID: X}}}]\n")
    doc, diagnostics = load_document(str(main))
    assert doc is not None and diagnostics == []
    assert set(doc.tree_map()) == {"X", "Y", "M"}
    assert [i.document.source_syntax for i in doc.includes if i.document] == ["xml", "yaml"]


def test_include_cycle_and_missing_file(tmp_path: Path) -> None:
    (tmp_path / "a.yaml").write_text("includes: [{path: b.yaml}]\ntrees: []\n")
    (tmp_path / "b.yaml").write_text("includes:\n  - path: a.yaml\n  - path: missing.xml\ntrees: []\n")
    doc, diagnostics = load_document(str(tmp_path / "a.yaml"))
    assert doc is not None
    found = sorted((d.code, d.span.line, d.span.column) for d in diagnostics)
    assert found == [("YAML007", 2, 11), ("YAML007", 3, 11)]
    assert "cycle" in diagnostics[0].message or "cycle" in diagnostics[1].message


ERRORS = [
    (  # bad indentation: the second child is less indented than the first
        "trees:\n  - ID: T\n    root:\n      Sequence:\n        children:\n        - A: {}\n       - B: {}\n",
        "YAML001",
        7,
        8,
    ),
    ("trees:\n  - ID: T\n    rooot:\n      A: {}\n", "YAML003", 3, 5),  # unknown key
    ("BTCPP_format: '4'\ntrees: []\nmodles: []\n", "YAML003", 3, 1),  # unknown key in the document
    ("trees:\n  - ID: T\n    root:\n      Sequence:\n        children:\n          - just text\n", "YAML008", 6, 13),
    ("trees:\n  - ID: T\n    root:\n      Sequence: 3\n", "YAML002", 4, 17),  # a node whose body is a number
    ("trees:\n  - ID: T\n    root:\n      Action: {name: x}\n", "YAML004", 4, 7),  # explicit node without ID
    ("trees:\n  - ID: T\n    root:\n      A: {port: [1, 2]}\n", "YAML002", 4, 17),  # a port given a list
    ("trees:\n  - ID: T\n    root:\n      A: {}\n      B: {}\n", "YAML008", 4, 7),  # two keys in one node
    ("trees: {ID: T}\n", "YAML002", 1, 8),
    ("trees: []\ntasks:\n  - {id: t, position: [1, 2, 3], weight: heavy, duration: 3}\n", "YAML005", 3, 42),
    ("trees: []\ntasks:\n  - {id: t, weight: 1, duration: 3}\n", "YAML004", 3, 5),
    ("trees: [&x {ID: T, root: {A: }}, *x]\n", "YAML010", 1, 34),
    ("trees: []\ntrees: []\n", "YAML006", 2, 1),
    ("", "YAML009", 1, 1),
    ("trees: []\n---\ntrees: []\n", "YAML009", 3, 1),
    ("trees: [\n", "YAML001", 2, 1),
    ("models:\n  - {kind: widget, ID: X}\ntrees: []\n", "YAML005", 2, 12),
    (
        "trees: []\ntasks:\n  - {id: t, position: [1, 2, 3], weight: 1, duration: 3, horizontal: inf}\n",
        "YAML005",
        3,
        70,
    ),
    ("trees:\n  - ID: T\n    root:\n      A: {odd name: 1}\n", "YAML012", 4, 11),  # a port XML cannot spell
    ("trees:\n  - ID: T\n    root:\n      odd node: {}\n", "YAML012", 4, 7),  # an element XML cannot spell
    ("models:\n  - {kind: action, ID: A, metadata: [[odd key, v]]}\ntrees: []\n", "YAML012", 2, 39),
    ("root_attributes: {'a b': x}\ntrees: []\n", "YAML012", 1, 19),
    ("trees:\n  - ID: T\n    root:\n      A: {xml: {tag: 'a b'}}\n", "YAML012", 4, 22),
]


@pytest.mark.parametrize(("text", "code", "line", "column"), ERRORS)
def test_errors_are_located(text: str, code: str, line: int, column: int) -> None:
    doc, diagnostics = parse_yaml_string(text, path="bad.yaml")
    first = diagnostics[0]
    assert (first.code, first.span.line, first.span.column) == (code, line, column), diagnostics
    assert first.is_error and "\n" not in first.message and first.span.path == "bad.yaml"
    assert all(d.code in CODES for d in diagnostics)


def test_cli_style_message_for_a_bad_file(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("trees:\n  - ID: T\n    root:\n      Action: {name: x}\n")
    loaded = load(str(path))
    assert not loaded.ok and [d.code for d in loaded.diagnostics] == ["YAML004"]
    assert str(loaded.diagnostics[0].span) == f"{path}:4:7"


@pytest.mark.parametrize("depth", [450, 5000])
def test_deep_nesting_is_reported(depth: int) -> None:
    deep = "trees: [{ID: T, root: " + "{S: {children: [" * depth + "{A: }" + "]}}" * depth + "}]\n"
    doc, diagnostics = parse_yaml_string(deep, path="deep.yaml")
    assert doc is None and [d.code for d in diagnostics] == ["YAML011"]


_YAML_PIECES = st.sampled_from(
    # fmt: off
    [
        "trees:",
        "- ID: T",
        "root:",
        "children:",
        "Sequence:",
        "Action: {ID: A}",
        "SubTree:",
        "- A: {}",
        "  ",
        "    ",
        "\t",
        "-",
        ":",
        "{",
        "}",
        "[",
        "]",
        "&a",
        "*a",
        "!!python/object:os.system",
        "'",
        '"',
        "tasks:",
        "- id: t",
        "position: [1, 2]",
        "weight: x",
        "schedule: {rules: [{when: a}]}",
        "models:",
        "- kind: action",
        "ports: [{name: p}]",
        "includes: [{path: nowhere.xml}]",
        "cost_model: {epsilon: .nan}",
        "\n",
        "\n",
        "\n",
        "#",
        "---",
        "~",
        "null",
        "1e999",
        "%YAML 1.1",
        "<<: *a",
        "? x",
    ]
    # fmt: on
)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.one_of(_YAML_PIECES, st.text(max_size=8)), max_size=40))
def test_random_yaml_never_raises(pieces: list[str]) -> None:
    text = " ".join(pieces)
    doc, diagnostics = parse_yaml_string(text, path="r.yaml", base_dir="/nonexistent")
    assert all(d.code != "INT001" for d in diagnostics), diagnostics
    assert doc is not None or has_errors(diagnostics)


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_mutated_yaml_never_raises(data: st.DataObject) -> None:
    base = write_yaml(parse_xml_file(TREES[-1])[0])  # type: ignore[arg-type]
    i = data.draw(st.integers(0, len(base)))
    j = data.draw(st.integers(i, min(len(base), i + 20)))
    text = base[:i] + data.draw(st.text(max_size=10)) + base[j:]
    doc, diagnostics = parse_yaml_string(text, path="m.yaml", base_dir="/nonexistent")
    assert all(d.code != "INT001" for d in diagnostics), diagnostics


def test_the_documented_example_reads(tmp_path: Path) -> None:
    import textwrap

    from costbt_dsl.frontends import yaml_frontend

    docstring = yaml_frontend.__doc__ or ""
    example = textwrap.dedent(docstring[docstring.index("::\n") + 3 : docstring.index("Only ``trees``")])
    (tmp_path / "common.xml").write_text(
        '<root BTCPP_format="4"><BehaviorTree ID="PickAndPlace"><AlwaysSuccess/></BehaviorTree></root>'
    )
    doc, diagnostics = parse_yaml_string(example, path=str(tmp_path / "ex.yaml"), base_dir=str(tmp_path))
    assert doc is not None and diagnostics == []
    assert doc.main_tree == "Boxing" and [t.id for t in doc.tasks] == ["gear1"]
    again, _ = parse_yaml_string(write_yaml(doc), path=str(tmp_path / "ex.yaml"), base_dir=str(tmp_path))
    assert ir_difference(doc, again) is None


def test_every_yaml_code_is_tested() -> None:
    tested = {code for _, code, _, _ in ERRORS} | {"YAML007", "YAML011"}
    assert tested == set(CODES)


@pytest.mark.parametrize("fast", ["ascii", "unicode"])
def test_a_control_character_is_located_without_pyyaml_jargon(fast: str) -> None:
    """It was reported at 1:1 with 'in "<unicode string>", position 57'."""
    name = "a\x01b" if fast == "ascii" else "é\x01b"
    text = f'trees:\n  - ID: M\n    root:\n      AlwaysSuccess: {{name: "{name}"}}\n'
    _, diagnostics = parse_yaml_string(text, path="c.yaml")
    (d,) = diagnostics
    assert (d.code, d.span.line, d.span.column) == ("YAML001", 4, 31)
    assert d.message == "malformed YAML: character #x0001 is not allowed in YAML (control characters are not allowed)"


def test_an_alias_after_deep_nesting_is_located_not_a_recursion_error() -> None:
    """Re-composing to locate the alias recursed once per level of the 900-deep list before it."""
    text = "comments_end: " + "[" * 900 + "]" * 900 + "\ntrees:\n  - ID: M\n    root:\n"
    text += "      AlwaysSuccess: {name: &n x}\ncomments: [*n]\n"
    _, diagnostics = parse_yaml_string(text, path="a.yaml")
    (d,) = diagnostics
    assert (d.code, d.span.line, d.span.column) == ("YAML010", 6, 12), d
