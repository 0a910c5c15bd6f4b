"""The fast YAML composer gives exactly ``yaml.compose``'s node graph, or gives up.

The reference is ``yaml.compose`` with the YAML front end's own loader (libyaml's composer with the
front end's resolver): node classes, tags, values, styles, flow styles and the line, column and index
of every start and end mark must be the same. Sources: the writer's output for every tree of
``trees/`` and every corpus file that loads, random documents (the round-trip test's generator),
hand-written edge cases, and random mutations of writer output (where the composer must either give
up or agree, and must give up wherever PyYAML refuses the text).
"""

from __future__ import annotations

import functools
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from syntax_corpus import corpus_files
from test_syntax_roundtrip import documents
from yaml.nodes import MappingNode, Node, ScalarNode

from costbt_dsl.diagnostics import has_errors
from costbt_dsl.frontends import parse_xml_file, parse_xml_string, parse_yaml_string
from costbt_dsl.frontends._yaml_fast import FastMark, NotInSubset, fast_compose
from costbt_dsl.frontends.writers import write_xml, write_yaml
from costbt_dsl.frontends.yaml_frontend import _FAST_LOADER, _resolve
from costbt_dsl.ir.document import Document

REPO = Path(__file__).resolve().parents[2]
TREE_FILES = sorted(str(p) for p in REPO.glob("trees/**/*.xml") if len(p.suffixes) == 1)
YAML_FILES = sorted(str(p) for p in REPO.glob("trees/**/*.yaml")) + sorted(
    str(p) for p in REPO.glob("examples/**/*.yaml")
)

#: The front end's resolver (nulls and strings only), as its loader calls it.
FRONT_END_RESOLVE = functools.partial(_resolve, None)


def difference(mine: Node, ref: Node, where: str = "root") -> str | None:
    """The first difference between two node graphs (None when they are the same)."""
    if type(mine) is not type(ref):
        return f"{where}: {type(mine).__name__} against {type(ref).__name__}"
    for attr in ("tag", "style", "flow_style"):
        if getattr(mine, attr, None) != getattr(ref, attr, None):
            return f"{where}: {attr} {getattr(mine, attr, None)!r} against {getattr(ref, attr, None)!r}"
    for attr in ("start_mark", "end_mark"):
        a, b = getattr(mine, attr), getattr(ref, attr)
        if (a.line, a.column, a.index) != (b.line, b.column, b.index):
            return f"{where}: {attr} {(a.line, a.column, a.index)} against {(b.line, b.column, b.index)}"
    if isinstance(ref, ScalarNode):
        return None if mine.value == ref.value else f"{where}: value {mine.value!r} against {ref.value!r}"
    if len(mine.value) != len(ref.value):
        return f"{where}: {len(mine.value)} entries against {len(ref.value)}"
    if isinstance(ref, MappingNode):
        for i, ((k1, v1), (k2, v2)) in enumerate(zip(mine.value, ref.value, strict=True)):
            found = difference(k1, k2, f"{where}.key{i}") or difference(v1, v2, f"{where}.{k2.value}")
            if found:
                return found
        return None
    for i, (a_item, b_item) in enumerate(zip(mine.value, ref.value, strict=True)):
        found = difference(a_item, b_item, f"{where}[{i}]")
        if found:
            return found
    return None


def reference(text: str) -> Node:
    """``yaml.compose`` with the front end's loader."""
    node = yaml.compose(text, Loader=_FAST_LOADER)
    assert node is not None
    return node


def assert_same(text: str) -> None:
    """The fast composer reads ``text`` (no giving up) and gives PyYAML's graph."""
    mine = fast_compose(text, FRONT_END_RESOLVE)
    found = difference(mine, reference(text))
    assert found is None, found


def assert_same_or_gives_up(text: str) -> bool:
    """The fast composer gives up on ``text`` or agrees with PyYAML; it gives up wherever PyYAML fails.

    Returns whether it read the text.
    """
    try:
        ref: Node | None = yaml.compose(text, Loader=_FAST_LOADER)
    except yaml.YAMLError:
        ref = None
    try:
        mine = fast_compose(text, FRONT_END_RESOLVE)
    except NotInSubset:
        return False
    assert ref is not None, f"PyYAML refuses {text!r}, the fast composer read it"
    found = difference(mine, ref)
    assert found is None, f"{found} in {text!r}"
    return True


def written(path: str) -> str:
    """The YAML the writer makes of the XML file ``path``."""
    doc, diagnostics = parse_xml_file(path)
    assert doc is not None and not has_errors(diagnostics), diagnostics[:3]
    return write_yaml(doc)


# -- what the writer writes ---------------------------------------------------------------------------
@pytest.mark.parametrize("path", TREE_FILES, ids=lambda p: Path(p).name)
def test_the_writer_output_of_every_tree(path: str) -> None:
    assert_same(written(path))


@pytest.mark.parametrize("path", YAML_FILES, ids=lambda p: Path(p).name)
def test_hand_written_yaml_files_agree_or_give_up(path: str) -> None:
    assert_same_or_gives_up(Path(path).read_text(encoding="utf-8"))


def test_the_writer_output_of_every_corpus_file() -> None:
    checked = 0
    for path in corpus_files():
        doc, diagnostics = parse_xml_file(path)
        if doc is None or has_errors(diagnostics):
            continue
        assert_same(write_yaml(doc))
        checked += 1
    assert checked >= 50


def test_a_large_generated_tree() -> None:
    nodes = "".join(f'<Action ID="MoveTo" name="m{i}" goal="{{pose_{i % 3}}}"/>' for i in range(300))
    xml = f'<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence>{nodes}</Sequence></BehaviorTree></root>'
    doc, _ = parse_xml_string(xml)
    assert doc is not None
    assert_same(write_yaml(doc))  # repeated lines go through the generated builders


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(documents())
def test_random_documents(generated: Document) -> None:
    doc, diagnostics = parse_xml_string(write_xml(generated), path="gen.xml", base_dir="/nonexistent")
    assume(doc is not None and not has_errors(diagnostics))
    assert doc is not None
    assert_same(write_yaml(doc))


def test_the_front_end_reads_the_same_document_from_the_fast_graph() -> None:
    doc, diagnostics = parse_xml_file(str(REPO / "trees" / "hello.xml"))
    assert doc is not None and not has_errors(diagnostics)
    text = write_yaml(doc)
    again, problems = parse_yaml_string(text, path="hello.yaml")
    assert again is not None and not has_errors(problems)
    fast = fast_compose(text, FRONT_END_RESOLVE)
    assert fast.start_mark.line == 0 and isinstance(fast, MappingNode)


# -- hand-written edge cases ----------------------------------------------------------------------
EDGE_CASES = {
    "escaped single quote": "a: 'it''s'\n",
    "double-quoted escapes": 'a: "a\\nb\\t\\"q\\" \\\\ \\x41 \\u00e9 \\U0001F600 \\/ \\0"\n',
    "colon-space inside quotes": "a: 'x: y'\nb: \"p: q\"\n",
    "hash inside quotes": "a: '#x # y'\nb: \"# z\"\n",
    "hash inside a plain scalar": "a: x#y\nb: {c: d#e}\n",
    "comments": "# top\na: b  # trailing\n  # indented\nc: d\n# end\n",
    "empty collections": "a: {}\nb: []\nc: [{}, []]\n",
    "keys needing quotes": "'a: b': 1\n\"#c\": 2\n'-': 3\n'': 4\n",
    "numbers and specials": "a: 1e3\nb: .inf\nc: 0x10\nd: ~\ne: yes\nf: no\ng: -1.5\nh: 1_000\ni: 0o17\nj: .NaN\n",
    "trailing spaces": "a: b   \nc:   \n  d: e  \n",
    "CRLF line ends": "a: b\r\nc:\r\n- d\r\n- {e: 'f'}\r\n",
    "a byte-order mark": "\ufeffa: b\nc: [d]\n",
    "null values": "a:\nb: ~\nc:\n  d:\n",
    "no final newline": "a: b\nc: [1, 2]",
    "no final newline after a comment": "a: b # c",
    "indented sequence": "a:\n  - b\n  - c: d\n    e: f\nz: 1\n",
    "indentless sequences": "a:\n- b: 1\n  c:\n  - d\n- e\nf: g\n",
    "root sequence": "- a\n- b: c\n",
    "root flow mapping": "{a: 1, b: [x, 'y']}\n",
    "root mapping indented": "  a: b\n  c: d\n",
    "multi-line single-quoted": "a: 'first\n\n  second\n  third\n\n\n  fourth'\nb: c\n",
    "multi-line single-quoted in flow": "a: ['x\n\n    y', z]\n",
    "colons in plain scalars": "a: std::string\nb: {c: x:y, d: 'http://e'}\nk:x: v\n",
    "spaces inside flow": "a: {  b: c ,d: [ 1 ,2 ] }\n",
    "dash scalars": "a: -b\nb: [-c, -1]\n",
    "unicode": "a: é€😀 z\nb: {c: ü}\n",
    "duplicate keys": "a: 1\na: 2\n",
    "plain with inner spaces": "a: done == true\nb: {c: x  y}\n",
    "space before the colon": "a : b\n",
    "an item mapping further in": "- a\n-  b: c\n   d: e\n",
    "block keys starting with ? and :": "?x: 1\n:x: y\n",
    "empty quoted scalars": "a: ''\nb: \"\"\n",
    "a quoted scalar ending on a line of its own": "a:  'x\n\n\n  y\n  '\n",
    "nested flow": "a: {b: [c, {d: e}]}\n",
    "indented comment lines": "x: 1 # c\n  # d\ny: 2\na: b\n  # c\n",
    "blocks open at a short last line": "a:\n    b: c\n  ",
    "a language-server line": "# yaml-language-server: $schema=../schemas/document.schema.json\ntrees: []\n",
}


@pytest.mark.parametrize("text", EDGE_CASES.values(), ids=EDGE_CASES.keys())
def test_edge_cases_read_as_pyyaml_reads_them(text: str) -> None:
    assert_same(text)


OUT_OF_SUBSET = {
    "anchor and alias": "a: &x b\nc: *x\n",
    "tag": "a: !!str 1\n",
    "several documents": "a: 1\n---\nb: 2\n",
    "document start": "---\na: 1\n",
    "directive": "%YAML 1.1\n---\na: 1\n",
    "literal block": "a: |\n  x\n",
    "folded block": "a: >\n  x\n",
    "tab": "a:\tb\n",
    "complex key": "? a\n: b\n",
    "flow key": "{[a]: b}\n",
    "nested entry": "- - a\n",
    "empty entry": "-\n- a\n",
    "multi-line plain": "a: b\n  c\n",
    "multi-line flow": "a: [b,\n  c]\n",
    "multi-line double-quoted": 'a: "b\n  c"\n',
    "trailing comma": "a: [b, ]\n",
    "flow pair in sequence": "a: [b: c]\n",
    "empty document": "# only a comment\n",
    "root scalar": "hello\n",
    "lone carriage return": "a: b\rc: d\n",
    "non-printable": "a: b\x01\n",
    "unterminated quote": "a: 'b\n",
    "bad indentation": "a:\n    b: 1\n  c: 2\n",
    "value after value": "a: b: c\n",
    "unknown escape": 'a: "\\q"\n',
    "long key": "k" * 1200 + ": v\n",
    "mapping after scalar": "a: b\n- c\n",
}


@pytest.mark.parametrize("text", OUT_OF_SUBSET.values(), ids=OUT_OF_SUBSET.keys())
def test_outside_the_subset_it_gives_up(text: str) -> None:
    with pytest.raises(NotInSubset):
        fast_compose(text, FRONT_END_RESOLVE)


def test_yaml_1_1_resolution_by_default() -> None:
    text = EDGE_CASES["numbers and specials"] + "k: 'yes'\nl: [true, null, 3]\n"
    found = difference(fast_compose(text), yaml.compose(text, Loader=yaml.CSafeLoader))
    assert found is None, found
    tags = [v.tag.rsplit(":", 1)[1] for _, v in fast_compose(text).value]
    assert tags[:6] == ["str", "float", "int", "null", "bool", "bool"]  # YAML 1.1: a float needs a dot


def test_marks_behave_as_pyyaml_marks() -> None:
    node = fast_compose("a: b\n")
    mark = node.value[0][1].start_mark
    assert isinstance(mark, FastMark) and isinstance(mark, yaml.error.Mark)
    assert (mark.line, mark.column, mark.index, mark.name, mark.buffer) == (0, 3, 3, "<unicode string>", None)
    assert "line 1, column 4" in str(mark) and mark.get_snippet() is None
    assert repr(mark) == "FastMark(line=0, column=3, index=3)"


def test_deep_nesting_gives_up() -> None:
    text = "a: " + "[" * 600 + "]" * 600 + "\n"
    with pytest.raises(NotInSubset):
        fast_compose(text)


# -- fuzz: mutations of writer output ----------------------------------------------------------------
SEED = write_yaml(parse_xml_file(str(REPO / "trees" / "hello.xml"))[0]) + (
    "tasks:\n- id: g1\n  position: [2.0, -1.0, 1.5]\n  description: 'it''s: #1'\n"
    "  comments: [' a\n\n    b ']\n  twist: false\n"
)
_ALPHABET = list(" :-#'\"{}[],&*!|>?%@`\\\n\r\tx0.~") + ["  ", "- ", ": ", " #", "\n  ", "''", "---\n"]


SEEDS = [SEED, *EDGE_CASES.values()]


@st.composite
def mutated(draw: st.DrawFn) -> str:
    """A seed (the writer's output, or an edge case) with a few random insertions, deletions and line swaps."""
    text = draw(st.sampled_from(SEEDS))
    for _ in range(draw(st.integers(1, 4))):
        pos = draw(st.integers(0, len(text)))
        op = draw(st.sampled_from(["insert", "delete", "duplicate-line", "swap-lines"]))
        if op == "insert":
            text = text[:pos] + draw(st.sampled_from(_ALPHABET)) + text[pos:]
        elif op == "delete":
            text = text[:pos] + text[pos + draw(st.integers(1, 3)) :]
        else:
            lines = text.split("\n")
            i = draw(st.integers(0, len(lines) - 1))
            j = draw(st.integers(0, len(lines) - 1))
            if op == "duplicate-line":
                lines.insert(j, lines[i])
            else:
                lines[i], lines[j] = lines[j], lines[i]
            text = "\n".join(lines)
    return text


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_mutations_agree_or_give_up(text: str) -> None:
    assert_same_or_gives_up(text)


def test_the_seed_itself_is_read() -> None:
    assert_same(SEED)
