"""The DSL front end and writer: every construct read, errors located, both readers agree, no crash."""

from __future__ import annotations

import re
import textwrap
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from syntax_corpus import V3_NAMES, assert_through_syntax

from costbt_dsl.diagnostics import Diagnostic, has_errors, render_full
from costbt_dsl.frontends import _cbt_raw, load_document, parse_xml_file, parse_xml_string
from costbt_dsl.frontends._cbt_lark import grammar_text, lark_parser
from costbt_dsl.frontends.cbt_frontend import CODES, parse_cbt_string, read_raw
from costbt_dsl.frontends.writers import write_cbt, write_xml, write_yaml
from costbt_dsl.frontends.writers.cbt_writer import comment_lines, quote
from costbt_dsl.frontends.writers.compare import ir_difference
from costbt_dsl.frontends.xml_names import is_xml_name
from costbt_dsl.frontends.yaml_frontend import parse_yaml_string
from costbt_dsl.loader import load

REPO = Path(__file__).resolve().parents[2]
EXPERIMENT = REPO / "trees" / "paper" / "experiment.xml"

EVERYTHING = """\
root BTCPP_format="4" main_tree_to_execute="Main" project="demo"

/* the main tree */
tree Main _description="main" {
  // the root
  Sequence name="seq" z="1" a="true" {
    Action ID="Say" message="hi \\"there\\"\\n\\u{e9}"
    SubTree ID="Sub" _autoremap="true"
    Parallel success_count="-1" {
      AlwaysSuccess
      // after the last child
    }
    SequenceWithMemory _uid="7" \"q\"="v"
  }
}

tree "Sub tree" {
  AlwaysFailure
}

// Groot's palette
models {
  // a model
  action Say editable color="red" {
    in message: std::string = "hello" "what to say"
    out said: "std::vector<std::string, int>"
    inout both
    metadata shelf="A"
  }
  subtree Sub
}

task gear1 {
  weight = 1.5
  position = [0.6, 0.2, 0.9]
  duration = 12
  mean_duration = {robot: 14, human: 10}
  horizontal = moderate
  twist = false
  agents = [robot]
  description = "the gear"
}
task {
  position = [1, 2, 3]
  id = "second task"
  weight = 2
  duration = 3
  horizontal = 0.4
}
cost model { terms = [H, R]  ergonomics = niosh }
weights {
  rule { name = "worker"  when = "human_present"  eta = 0.51  rho = 0.49  xi = 0.6 }
  default { rho = 1 }
}
// the end
"""


def parse(text: str, path: str = "t.cbt") -> tuple[object, list[Diagnostic]]:
    return parse_cbt_string(text, path=path, base_dir="/nonexistent")


def test_every_construct() -> None:
    doc, diagnostics = parse_cbt_string(EVERYTHING, path="f.cbt")
    assert doc is not None and diagnostics == [], diagnostics
    assert (doc.format_version, doc.main_tree, [a.name for a in doc.attributes]) == ("4", "Main", ["project"])
    assert [t.id for t in doc.trees] == ["Main", "Sub tree"] and doc.trees[0].comments_before == (" the main tree ",)
    seq = doc.trees[0].root
    assert seq is not None and seq.comments_before == (" the root ",)
    assert (seq.name, [a.name for a in seq.attributes], seq.attributes[1].value) == ("seq", ["z", "a"], "true")
    say, sub, par, star = seq.children
    assert (say.id, say.syntax, say.tag, say.attributes[0].value) == ("Say", "explicit", "Action", 'hi "there"\né')
    assert (sub.id, sub.subtree_id, sub.syntax) == ("SubTree", "Sub", "explicit")
    assert par.comments_inside == (" after the last child ",) and par.children[0].id == "AlwaysSuccess"
    assert (star.id, star.tag, [a.name for a in star.attributes]) == (
        "SequenceWithMemory",
        "SequenceWithMemory",
        ["_uid", "q"],
    )
    say_model = doc.models[0]
    assert doc.comments_before_models == (" Groot's palette ",) and say_model.comments_before == (" a model ",)
    assert (say_model.editable, say_model.attributes[0].name, say_model.metadata) == (True, "color", (("shelf", "A"),))
    message, said, both = say_model.ports
    assert (message.direction, message.type, message.default, message.description) == (
        "input",
        "std::string",
        "hello",
        "what to say",
    )
    assert (said.direction, said.type, both.direction, both.type) == (
        "output",
        "std::vector<std::string, int>",
        "inout",
        None,
    )
    gear1, second = doc.tasks
    assert gear1.position == (0.6, 0.2, 0.9)
    assert [n for n, _ in gear1.field_spans][:3] == ["id", "weight", "position"]
    assert gear1.duration_mean == (("robot", 14.0), ("human", 10.0)) and gear1.agents == ("robot",)
    assert (second.id, second.horizontal, [n for n, _ in second.field_spans][:2]) == (
        "second task",
        0.4,
        ["position", "id"],
    )
    assert doc.cost_model is not None and doc.cost_model.terms == ("H", "R") and doc.cost_model.ergonomics == "niosh"
    schedule = doc.schedule
    assert schedule is not None and schedule.rules[0].when == "human_present" and schedule.rules[0].weights.upsilon == 0
    assert schedule.default.weights.rho == 1 and schedule.default.weights.eta == 0
    assert doc.comments_end == (" the end ",) and doc.source_syntax == "cbt"


def test_every_construct_survives_every_syntax() -> None:
    doc, _ = parse_cbt_string(EVERYTHING, path="f.cbt")
    assert doc is not None
    for write, read in ((write_xml, parse_xml_string), (write_yaml, parse_yaml_string), (write_cbt, parse_cbt_string)):
        again, diagnostics = read(write(doc), path="f.cbt")
        assert again is not None and not has_errors(diagnostics), diagnostics
        assert ir_difference(doc, again) is None, write.__name__
        assert write_cbt(again) == write_cbt(doc)


def test_task_comments_survive_yaml() -> None:
    text = "// a task\ntask t {\n  position = [1, 2, 3]\n  weight = 1\n  duration = 2\n}\n"
    doc, diagnostics = parse(text)
    assert doc is not None and diagnostics == [] and doc.tasks[0].comments_before == (" a task ",)  # type: ignore[attr-defined]
    again, _ = parse_yaml_string(write_yaml(doc), path="t.cbt")  # type: ignore[arg-type]
    assert ir_difference(doc, again) is None and write_cbt(again) == text  # type: ignore[arg-type]


def test_spans_point_at_the_text() -> None:
    doc, _ = parse_cbt_string(EVERYTHING, path="f.cbt")
    assert doc is not None and doc.trees[0].root is not None
    seq = doc.trees[0].root
    assert (seq.span.line, seq.span.column) == (6, 3)
    assert (seq.attributes[0].span.line, seq.attributes[0].span.column) == (6, 23)
    assert (seq.children[1].span.line, seq.children[1].span.column) == (8, 5)
    assert doc.tasks[0].field_spans[1][1].line == 34 and doc.main_tree_span is not None
    assert (doc.main_tree_span.line, doc.main_tree_span.column) == (1, 23)


def test_writer_output_is_canonical_and_stable() -> None:
    doc, _ = parse_xml_file(str(EXPERIMENT))
    assert doc is not None
    text = write_cbt(doc)
    assert text.endswith("}\n") and "\t" not in text and not any(line != line.rstrip() for line in text.splitlines())
    assert '    ReactiveFallback name="gear1" {\n      IsHumanDoing name="human_does_gear1" task="gear1"\n' in text
    assert "cost model { terms = [H, R, E, T]  epsilon = 0.001  ergonomics = wisha  duration_agent = robot }" in text
    again, diagnostics = parse_cbt_string(text, path=str(EXPERIMENT))
    assert again is not None and diagnostics == []
    assert write_cbt(again) == text and ir_difference(doc, again) is None


@pytest.mark.parametrize(
    "comment", [" text ", "text ", " ", "", "two\nlines", " trailing  ", "a */ b", "*", " tab\there ", "x\r\ny"]
)
def test_comments_round_trip(comment: str) -> None:
    text = "\n".join(comment_lines(comment)) + "\ntree T {\n  A\n}\n"
    doc, diagnostics = parse(text)
    assert doc is not None and diagnostics == []
    assert doc.trees[0].comments_before == (comment.replace("*/", "* /"),)  # type: ignore[attr-defined]


@pytest.mark.parametrize("value", ["plain", 'q"uote', "back\\slash", "new\nline", "\t\r", "\x01\x7f", "é€😀", ""])
def test_strings_round_trip(value: str) -> None:
    """Any value reads back exactly; a quoted name does when XML can spell it, else it is refused (CBT013)."""
    doc, diagnostics = parse(f"tree T {{\n  A v={quote(value)} {quote(value)}={quote(value)}\n}}\n")
    assert doc is not None, diagnostics
    node = doc.trees[0].root  # type: ignore[attr-defined]
    if is_xml_name(value):
        assert diagnostics == [] and [(a.name, a.value) for a in node.attributes] == [("v", value), (value, value)]
    else:
        name_column = len(f"  A v={quote(value)} ") + 1
        assert [(d.code, d.span.line, d.span.column) for d in diagnostics] == [("CBT013", 2, name_column)]
        assert [(a.name, a.value) for a in node.attributes] == [("v", value)]


def test_v3_names_survive_the_dsl() -> None:
    doc, _ = parse_xml_string(V3_NAMES)
    assert doc is not None
    text = assert_through_syntax(doc, write_cbt, parse_cbt_string)
    assert "SequenceWithMemory <SequenceStar> {" in text and 'SubTree <SubTreePlus> ID="S" a="{b}"' in text


def test_a_tree_without_id_gets_btcpps_name() -> None:
    doc, diagnostics = parse("tree {\n  AlwaysSuccess\n}\n")
    assert doc is not None and diagnostics == []
    assert (doc.trees[0].id, doc.trees[0].implicit_id) == ("BehaviorTree_0", True)  # type: ignore[attr-defined]
    xml_doc, _ = parse_xml_string(write_xml(doc), path="t.cbt")  # type: ignore[arg-type]
    assert ir_difference(doc, xml_doc) is None and write_cbt(doc).startswith("tree {")  # type: ignore[arg-type]


def test_keywords_are_names_inside_trees() -> None:
    doc, diagnostics = parse('tree tree {\n  task tree="1" {\n    models\n    root\n  }\n}\n')
    assert doc is not None and diagnostics == []
    root = doc.trees[0].root  # type: ignore[attr-defined]
    assert (doc.trees[0].id, root.id, [c.id for c in root.children]) == ("tree", "task", ["models", "root"])  # type: ignore[attr-defined]


def test_load_document_and_validation_read_cbt(tmp_path: Path) -> None:
    path = tmp_path / "t.cbt"
    path.write_text('root BTCPP_format="4"\ntree T {\n  Sequence {\n    AlwaysSuccess\n  }\n}\n', encoding="utf-8")
    doc, diagnostics = load_document(str(path))
    assert doc is not None and diagnostics == [] and doc.trees[0].root is not None
    assert (doc.trees[0].root.span.line, doc.trees[0].root.span.column) == (3, 3)
    loaded = load(str(path))
    assert loaded.ok and loaded.main_tree == "T"


def test_validator_problems_point_into_the_cbt_file(tmp_path: Path) -> None:
    path = tmp_path / "bad.cbt"
    path.write_text('root BTCPP_format="4"\ntree T {\n  Repeat num_cycles="three" {\n    Sequense\n  }\n}\n')
    loaded = load(str(path))
    found = sorted((d.code, d.span.line, d.span.column) for d in loaded.diagnostics)
    assert ("BT103", 4, 5) in found and ("PORT203", 3, 10) in found, found


def test_includes_of_every_syntax_and_cycles(tmp_path: Path) -> None:
    (tmp_path / "x.xml").write_text(
        '<root BTCPP_format="4"><BehaviorTree ID="X"><AlwaysSuccess/></BehaviorTree></root>'
    )
    (tmp_path / "y.yaml").write_text("BTCPP_format: '4'\ntrees: [{ID: Y, root: {AlwaysFailure: }}]\n")
    (tmp_path / "z.cbt").write_text('include "main.cbt"\ntree Z {\n  AlwaysSuccess\n}\n')
    main = tmp_path / "main.cbt"
    main.write_text(
        'include "x.xml"\ninclude "y.yaml"\ninclude "z.cbt"\ninclude "gone.xml"\ntree M {\n  SubTree ID="X"\n}\n'
    )
    doc, diagnostics = load_document(str(main))
    assert doc is not None and set(doc.tree_map()) == {"X", "Y", "Z", "M"}
    found = sorted((d.code, Path(d.span.path).name, d.span.line, d.span.column) for d in diagnostics)
    assert found == [("CBT008", "main.cbt", 4, 9), ("CBT008", "z.cbt", 1, 9)], found
    assert "cycle" in " ".join(d.message for d in diagnostics)


def test_the_documented_example_reads(tmp_path: Path) -> None:
    from costbt_dsl.frontends import cbt_frontend

    docstring = cbt_frontend.__doc__ or ""
    example = textwrap.dedent(docstring[docstring.index("::\n") + 3 : docstring.index("Every item is optional")])
    (tmp_path / "common.xml").write_text(
        '<root BTCPP_format="4"><BehaviorTree ID="PickAndPlace"><AlwaysSuccess/></BehaviorTree></root>'
    )
    doc, diagnostics = parse_cbt_string(example, path=str(tmp_path / "ex.cbt"), base_dir=str(tmp_path))
    assert doc is not None and diagnostics == [], diagnostics
    assert doc.main_tree == "Fetch" and [t.id for t in doc.tasks] == ["gear1"] and doc.models[1].editable
    again, _ = parse_cbt_string(write_cbt(doc), path=str(tmp_path / "ex.cbt"), base_dir=str(tmp_path))
    assert ir_difference(doc, again) is None


def test_grammar_and_fast_reader_share_token_patterns() -> None:
    # lark keeps "\t" in a regular expression as the tab character itself; the constants spell it out.
    spelled = {"\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r", "\ufeff": "\\ufeff"}
    terminals = {t.name: "".join(spelled.get(c, c) for c in t.pattern.value) for t in lark_parser().terminals}
    for name in ("NODE_ID", "NAME", "TYPE", "ATTR", "QATTR", "FIELD", "STRING", "NUMBER", "LINE_COMMENT"):
        assert terminals[name] == getattr(_cbt_raw, name), name
    assert terminals["BLOCK_COMMENT"] == _cbt_raw.BLOCK_COMMENT and terminals["WS"] == _cbt_raw.WS
    assert "lalr" in grammar_text().lower() or "LALR" in grammar_text()


@pytest.mark.parametrize(
    "text",
    [
        EVERYTHING,
        "",
        'tree T { A < x > a="1" /* c */ b = "2" }\n',
        'tree T { "q id" "q"="v" }',
        'models { action A { in x: t = "d" "e" out y "only description" } }',
        "task t { position = [1, 2, 3,] weight = 1 duration = 2 mean_duration = {a: 1, b: 2,} agents = [] }",
        "weights {}\ncost model {}\nmodels {}\n",
    ],
)
def test_both_readers_give_the_same_raw_parse(text: str) -> None:
    assert read_raw(text, fast=True) == read_raw(text, fast=False)


ERRORS = [
    ('tree T {\n  A a="1"\n  B b=2\n}\n', "CBT001", 3, 7),  # an unquoted value
    ("tree T {\n  Sequence {\n    A\n", "CBT002", 3, 6),  # the file ends inside Sequence
    ("tree T {\n  A\n}\n}\n", "CBT002", 4, 1),  # closes nothing
    ("task t { position = [1, 2, 3} }\n", "CBT002", 1, 29),  # `}` where `]` closes the list
    ('tree T {\n  A a="open\n}\n', "CBT003", 2, 7),
    ("/* never closed\ntree T { A }\n", "CBT003", 1, 1),
    ("task t { position = [1, 2, 3]  weight = 1  duration = 2  colour = red }\n", "CBT004", 1, 58),
    ('include "x.xml" path="y"\n', "CBT004", 1, 17),
    ("task t { position = [1, 2]  weight = 1  duration = 2 }\n", "CBT005", 1, 21),
    ("task t { position = [1, 2, 3]  weight = heavy  duration = 2 }\n", "CBT005", 1, 41),
    ("task t { position = [1, 2, 3]  weight = 1e999  duration = 2 }\n", "CBT005", 1, 41),
    ('tree T {\n  A v="\\q"\n}\n', "CBT005", 2, 8),
    ("task t { position = [1, 2, 3]  weight = 1  duration = 2  horizontal = inf }\n", "CBT005", 1, 71),
    ('tree T {\n  A v="1" v="2"\n}\n', "CBT006", 2, 11),
    ("cost model {}\ncost model {}\n", "CBT006", 2, 1),
    ("task t { id = u  position = [1, 2, 3]  weight = 1  duration = 2 }\n", "CBT006", 1, 10),
    ('tree T {\n  Action name="x"\n}\n', "CBT007", 2, 3),  # explicit node without ID
    ("task t { weight = 1  duration = 2 }\n", "CBT007", 1, 1),
    ("weights {\n  rule { eta = 1 }\n}\n", "CBT007", 2, 3),
    ('include "gone.xml"\n', "CBT008", 1, 9),
    ('include "x.xml" ros_pkg="pkg"\n', "CBT008", 1, 9),
    ("tree T {\n  " + "Inverter {\n" * 401 + "A" + "}\n" * 401 + "}\n", "CBT010", 402, 1),
    ('tree T {\n  A ID="B"\n}\n', "CBT011", 2, 5),
    ('models {\n  action A ID="A"\n}\n', "CBT011", 2, 12),
    ("tree T {}\n", "CBT012", 1, 8),
    ("tree T {\n  A\n  B\n}\n", "CBT012", 3, 3),
    ('tree T {\n  A "odd name"="1"\n}\n', "CBT013", 2, 5),  # a port XML cannot spell
    ('tree T {\n  "odd node" a="1"\n}\n', "CBT013", 2, 3),  # an element XML cannot spell
    ('models {\n  action A {\n    metadata "odd key"="v"\n  }\n}\n', "CBT013", 3, 14),
    ("", "CBT014", 1, 1),  # an empty file, as an empty .xml or .yaml file, is no document
    ("// only a comment\n\n   \n/* and another */\n", "CBT014", 1, 1),
]


@pytest.mark.parametrize(("text", "code", "line", "column"), ERRORS)
def test_errors_are_located(text: str, code: str, line: int, column: int) -> None:
    doc, diagnostics = parse(text, path="bad.cbt")
    shown = [f"{d.code} {d.span.line}:{d.span.column} {d.message}" for d in diagnostics]
    assert any((d.code, d.span.line, d.span.column) == (code, line, column) for d in diagnostics), shown
    for d in diagnostics:
        assert d.code in CODES or d.code.startswith(("SRC", "XML")), shown
        assert "\n" not in d.message and d.span.path == "bad.cbt" and d.span.line >= 1 and d.span.column >= 1
    assert doc is None or has_errors(diagnostics)


def test_syntax_errors_read_as_sentences() -> None:
    text = "tree T {\n  ReactiveSequence {\n    Sequence {\n      A\n    }\n\ntree U {\n  B\n}\n"
    _, diagnostics = parse(text, path="bad.cbt")
    (d,) = diagnostics
    assert d.code == "CBT002"
    assert "expected `}` to close the children of ReactiveSequence opened at 2:20" in d.message
    assert "line 7 starts with 'tree' inside it" in d.message
    _, diagnostics = parse("tree T {\n  MoveTo goal=5\n}\n", path="bad.cbt")
    assert diagnostics[0].message.startswith('expected a quoted string ("…"), found the number 5')
    assert "Token" not in diagnostics[0].message and "$END" not in diagnostics[0].message


def test_a_bad_file_gives_one_located_line_with_a_caret(tmp_path: Path) -> None:
    path = tmp_path / "bad.cbt"
    path.write_text('tree T {\n  Sequence {\n    A b="1" c\n  }\n}}\n', encoding="utf-8")
    loaded = load(str(path))
    assert not loaded.ok and [d.code for d in loaded.diagnostics] == ["CBT002"]
    full = render_full(loaded.diagnostics[0]).splitlines()
    assert full[0].startswith(f"{path}:5:2: error[CBT002]: `}}` closes nothing") and full[2].strip() == "^"


def test_every_cbt_code_is_tested() -> None:
    assert {code for _, code, _, _ in ERRORS} | {"CBT009"} == set(CODES)
    doc, diagnostics = parse_cbt_string(b'tree T { A v="\xff" }', path="bin.cbt")
    assert doc is None and [(d.code, d.span.line, d.span.column) for d in diagnostics] == [("CBT009", 1, 1)]


_PIECES = st.sampled_from(
    [
        "tree",
        "T",
        "{",
        "}",
        "[",
        "]",
        "Sequence",
        'a="1"',
        "=",
        '"',
        "\\",
        "//",
        "/*",
        "*/",
        "<",
        ">",
        ":",
        ",",
        "root",
        "include",
        "models",
        "action",
        "in",
        "out",
        "task",
        "position = [1, 2, 3]",
        "weight = 1",
        "cost model",
        "weights",
        "rule",
        "default",
        "when",
        "1e999",
        "-",
        "\n",
        "\n",
        "  ",
        "\t",
        "\ufeff",
        "é",
    ]
)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.one_of(_PIECES, st.text(max_size=6)), max_size=40))
def test_random_text_never_crashes(pieces: list[str]) -> None:
    text = " ".join(pieces)
    doc, diagnostics = parse(text, path="r.cbt")
    assert all(d.code != "INT001" for d in diagnostics), diagnostics
    assert doc is not None or has_errors(diagnostics)
    try:
        fast = read_raw(text, fast=True)
    except Exception:  # noqa: BLE001 - the fast reader hands every text it cannot read to lark
        return
    assert fast == read_raw(text, fast=False)


@settings(max_examples=200, deadline=None)
@given(st.data())
def test_mutated_text_never_crashes(data: st.DataObject) -> None:
    base = EVERYTHING
    i = data.draw(st.integers(0, len(base)))
    j = data.draw(st.integers(i, min(len(base), i + 12)))
    text = base[:i] + data.draw(st.one_of(_PIECES, st.text(max_size=6))) + base[j:]
    doc, diagnostics = parse(text, path="m.cbt")
    assert all(d.code != "INT001" for d in diagnostics), diagnostics
    assert doc is not None or has_errors(diagnostics)
    if doc is not None and not has_errors(diagnostics):
        again, more = parse(write_cbt(doc), path="m.cbt")  # type: ignore[arg-type]
        assert again is not None and not has_errors(more)
        assert ir_difference(doc, again) is None


def test_no_lark_internals_leak_into_messages() -> None:
    for text in ("tree", "tree T { A", "models { action }", "task { position = }", "weights { rule }", "x"):
        _, diagnostics = parse(text, path="e.cbt")
        assert diagnostics and not re.search(r"Token\(|\$END|LBRACE|NODE_ID|__ANON", diagnostics[0].message), (
            diagnostics
        )
