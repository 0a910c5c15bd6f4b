"""A document's leading comments (before ``<root>``, before the ``.cbt`` ``root`` header, YAML's top-level
``comments``) are read into :attr:`Document.comments_before` and written back by every writer."""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path

import jsonschema
import pytest
import yaml
from lxml import etree

from costbt_dsl.diagnostics import Diagnostic, has_errors
from costbt_dsl.frontends import parse_cbt_string, parse_xml_file, parse_xml_string, parse_yaml_string
from costbt_dsl.frontends.cbt_frontend import read_raw
from costbt_dsl.frontends.writers import write_cbt, write_xml, write_yaml
from costbt_dsl.frontends.writers.compare import ir_difference
from costbt_dsl.ir.document import Document
from costbt_dsl.schema.json_schema import json_schema

REPO = Path(__file__).resolve().parents[2]
EXPERIMENT = REPO / "trees" / "paper" / "experiment.xml"
TREES = sorted(p for p in REPO.glob("trees/**/*.xml") if len(p.suffixes) == 1)

#: Comments, a processing instruction and blank lines before <root>, and a comment after </root>.
PROLOGUE = (
    '<?xml version="1.0" encoding="UTF-8"?>\n'
    "<!-- first -->\n"
    "<?editor keep-me?>\n"
    "\n"
    "<!--\n  second, over\n    several lines\n-->"
    "<!---->\n"
    '<root BTCPP_format="4">\n'
    "  <!-- the tree -->\n"
    '  <BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree>\n'
    "</root>\n"
)
PROLOGUE_COMMENTS = (" first ", "\n  second, over\n    several lines\n", "")

Writer = Callable[[Document], str]
Reader = Callable[..., tuple[Document | None, list[Diagnostic]]]


def clean(doc: Document | None, diagnostics: list[Diagnostic]) -> Document:
    """``doc``, which must have been read without errors."""
    assert doc is not None and not has_errors(diagnostics), diagnostics
    return doc


def comments_before_root(text: str) -> tuple[str, ...]:
    """The texts of the comments written before ``<root`` in ``text``, exactly as the file has them."""
    return tuple(re.findall(r"<!--(.*?)-->", text[: text.index("<root")], flags=re.DOTALL))


def test_the_xml_reader_keeps_comments_before_root_in_order() -> None:
    doc = clean(*parse_xml_string(PROLOGUE))
    assert doc.comments_before == PROLOGUE_COMMENTS
    # The comment inside <root> is the tree's, not the document's; nothing after </root> is taken.
    assert doc.trees[0].comments_before == (" the tree ",)
    assert doc.comments_end == ()


def test_experiment_header_comment_is_read_byte_for_byte() -> None:
    text = EXPERIMENT.read_text(encoding="utf-8")
    doc = clean(*parse_xml_file(str(EXPERIMENT)))
    expected = comments_before_root(text)
    assert len(expected) == 1 and "Fusaro et al." in expected[0]
    assert doc.comments_before == expected


@pytest.mark.parametrize("path", TREES, ids=lambda p: p.name)
def test_xml_to_xml_keeps_the_leading_comments(path: Path) -> None:
    doc = clean(*parse_xml_file(str(path)))
    written = write_xml(doc)
    # The comments come right after the declaration, exactly as the source wrote them.
    assert comments_before_root(written) == comments_before_root(path.read_text(encoding="utf-8"))
    again = clean(*parse_xml_string(written, path=str(path), base_dir=str(path.parent)))
    assert again.comments_before == doc.comments_before
    assert ir_difference(doc, again) is None


@pytest.mark.parametrize(
    ("write", "read"), [(write_yaml, parse_yaml_string), (write_cbt, parse_cbt_string)], ids=["yaml", "cbt"]
)
@pytest.mark.parametrize("source", ["experiment", "prologue"])
def test_xml_through_another_syntax_and_back_keeps_the_leading_comments(
    write: Writer, read: Reader, source: str
) -> None:
    text = EXPERIMENT.read_text(encoding="utf-8") if source == "experiment" else PROLOGUE
    doc = clean(*parse_xml_string(text))
    middle = clean(*read(write(doc)))
    assert middle.comments_before == doc.comments_before == comments_before_root(text)
    back = clean(*parse_xml_string(write_xml(middle)))
    assert back.comments_before == doc.comments_before
    assert ir_difference(doc, back) is None
    assert write_xml(back) == write_xml(doc)


def test_the_xml_writer_output_is_well_formed_and_lxml_reads_the_comments() -> None:
    doc = clean(*parse_xml_string(PROLOGUE))
    written = write_xml(doc)
    assert written.startswith('<?xml version="1.0" encoding="UTF-8"?>\n<!-- first -->\n<!--\n  second')
    root = etree.fromstring(written.encode("utf-8"))
    assert root.tag == "root"
    before = [n for n in root.itersiblings(preceding=True)]
    before.reverse()
    assert all(isinstance(n, etree._Comment) for n in before)
    assert tuple(n.text or "" for n in before) == PROLOGUE_COMMENTS


def test_the_xml_writer_makes_a_comment_legal_before_root() -> None:
    """A comment from another syntax may hold ``--``: the XML output must still be well-formed."""
    doc = clean(*parse_cbt_string('/* a -- b -*/\nroot BTCPP_format="4"\ntree T { AlwaysSuccess }\n'))
    assert doc.comments_before == (" a -- b -",)
    written = write_xml(doc)
    root = etree.fromstring(written.encode("utf-8"))
    comment = root.getprevious()
    assert isinstance(comment, etree._Comment) and comment.text == " a - - b - "
    assert clean(*parse_xml_string(written)).comments_before == (" a - - b - ",)


# -- the DSL ---------------------------------------------------------------------------------

CBT_LEADING = (
    '// licence: MIT\n/* two\n   lines */\n\nroot BTCPP_format="4"\n\n// the tree\ntree T {\n  AlwaysSuccess\n}\n'
)


def test_a_cbt_file_keeps_the_comments_before_root() -> None:
    doc = clean(*parse_cbt_string(CBT_LEADING))
    assert doc.comments_before == (" licence: MIT ", " two\n   lines ")
    assert doc.trees[0].comments_before == (" the tree ",)
    written = write_cbt(doc)
    assert written.startswith('// licence: MIT\n/* two\n   lines */\nroot BTCPP_format="4"\n\n// the tree\ntree T {')
    assert read_raw(written, fast=True) == read_raw(written, fast=False)
    again = clean(*parse_cbt_string(written))
    assert ir_difference(doc, again) is None
    assert write_cbt(again) == written


def test_both_dsl_parsers_read_the_same_items_around_leading_comments() -> None:
    assert read_raw(CBT_LEADING, fast=True) == read_raw(CBT_LEADING, fast=False)


def test_comments_directly_before_a_later_root_header_are_the_documents() -> None:
    text = 'tree T { AlwaysSuccess }\n// about the file\nroot BTCPP_format="4"\n'
    doc = clean(*parse_cbt_string(text))
    assert doc.comments_before == (" about the file ",)
    assert doc.trees[0].comments_before == ()
    again = clean(*parse_cbt_string(write_cbt(doc)))
    assert again.comments_before == (" about the file ",) and ir_difference(doc, again) is None


def test_without_a_header_the_first_comments_stay_the_first_items() -> None:
    doc = clean(*parse_cbt_string("// about T\ntree T { AlwaysSuccess }\n"))
    assert doc.comments_before == ()
    assert doc.trees[0].comments_before == (" about T ",)
    assert write_cbt(doc) == "// about T\ntree T {\n  AlwaysSuccess\n}\n"


def test_leading_comments_without_root_attributes_get_a_bare_root_header() -> None:
    """A v3 XML file (no ``BTCPP_format``) with a header comment: the DSL needs a ``root`` to hold it."""
    xml = '<!-- v3 file --><root><BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree></root>'
    doc = clean(*parse_xml_string(xml))
    assert doc.format_version is None and doc.comments_before == (" v3 file ",)
    written = write_cbt(doc)
    assert written == "// v3 file\nroot\n\ntree T {\n  AlwaysSuccess\n}\n"
    again = clean(*parse_cbt_string(written))
    assert again.comments_before == (" v3 file ",) and again.trees[0].comments_before == ()
    assert ir_difference(doc, again) is None


# -- YAML ------------------------------------------------------------------------------------


def test_yaml_writes_and_reads_a_top_level_comments_list() -> None:
    doc = clean(*parse_xml_string(PROLOGUE))
    written = write_yaml(doc)
    assert written.splitlines()[0].startswith("comments: ")
    data = yaml.safe_load(written)
    assert list(data)[0] == "comments" and data["comments"] == list(PROLOGUE_COMMENTS)
    assert clean(*parse_yaml_string(written)).comments_before == PROLOGUE_COMMENTS


def test_a_document_without_leading_comments_writes_no_comments_key() -> None:
    doc = clean(*parse_xml_string('<root BTCPP_format="4"><BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree></root>'))
    assert doc.comments_before == ()
    assert "comments" not in yaml.safe_load(write_yaml(doc))
    assert write_cbt(doc).startswith('root BTCPP_format="4"\n')
    assert write_xml(doc).splitlines()[1].startswith("<root ")


def test_yaml_comments_of_the_wrong_type_are_located_errors() -> None:
    text = 'BTCPP_format: "4"\ncomments: {a: b}\ntrees:\n  - ID: T\n    root: {AlwaysSuccess: {}}\n'
    _, diagnostics = parse_yaml_string(text, path="bad.yaml")
    errors = [d for d in diagnostics if d.is_error]
    assert [(d.code, d.span.line, d.span.column) for d in errors] == [("YAML002", 2, 11)]


def test_the_json_schema_accepts_leading_comments_and_only_as_strings() -> None:
    validator = jsonschema.Draft7Validator(json_schema())
    doc = clean(*parse_xml_file(str(EXPERIMENT)))
    data = yaml.safe_load(write_yaml(doc))
    assert data["comments"] and not list(validator.iter_errors(data))
    data["comments"] = {"not": "a list"}
    assert list(validator.iter_errors(data))


def test_ir_difference_compares_the_leading_comments() -> None:
    doc = clean(*parse_xml_string(PROLOGUE))
    other = clean(*parse_xml_string(PROLOGUE.replace("<!-- first -->", "<!-- First -->")))
    assert ir_difference(doc, other) == ".comments_before[0]: ' first ' != ' First '"
