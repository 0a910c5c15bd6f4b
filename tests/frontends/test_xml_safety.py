"""The XML reader is safe on hostile input and never raises: entity tricks, huge or deep input, random bytes."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from costbt_dsl.diagnostic_codes import CODES
from costbt_dsl.diagnostics import Diagnostic
from costbt_dsl.frontends import load_document
from costbt_dsl.frontends.xml import parse_xml_string
from costbt_dsl.ir.catalogue import Catalogue
from costbt_dsl.validate import validate

CORPUS = Path(__file__).resolve().parents[2].parent / "shared" / "corpus" / "btcpp-xml"


def _check(diagnostics: list[Diagnostic]) -> None:
    for d in diagnostics:
        assert d.code in CODES, d
        assert d.span.line >= 1 and d.span.column >= 1, d
        assert d.code != "INT001", d


def parse_and_validate(data: str | bytes, allow_unknown: bool = False) -> list[Diagnostic]:
    doc, diagnostics = parse_xml_string(data, path="fuzz.xml", base_dir="/nonexistent-costbt-dir")
    if doc is not None:
        diagnostics = diagnostics + validate(doc, Catalogue.builtin(), allow_unknown)
    _check(diagnostics)
    return diagnostics


def test_billion_laughs_is_refused_without_expansion() -> None:
    lol = "".join(f'<!ENTITY l{i} "{f"&l{i - 1};" * 10}">' for i in range(1, 12))
    text = (
        f'<!DOCTYPE r [<!ENTITY l0 "lol">{lol}]><root BTCPP_format="4"><BehaviorTree ID="T"><Script code="&l11;"/>'
        f"</BehaviorTree></root>"
    )
    doc, diagnostics = parse_xml_string(text)  # refused at the DOCTYPE: nothing is ever expanded
    assert doc is None and [d.code for d in diagnostics] == ["XML005"]


def test_external_entities_are_never_read(tmp_path: Path) -> None:
    secret = tmp_path / "secret.txt"
    secret.write_text("TOP-SECRET", encoding="utf-8")
    text = f'<?xml version="1.0"?>\n<!DOCTYPE root [<!ENTITY x SYSTEM "file://{secret}">]>\n<root>&x;</root>'
    doc, diagnostics = parse_xml_string(text)
    assert doc is None and [(d.code, d.span.line) for d in diagnostics] == [("XML005", 2)]
    assert all("TOP-SECRET" not in d.message for d in diagnostics)


def test_parameter_entities_and_xinclude_do_nothing(tmp_path: Path) -> None:
    text = f'<!DOCTYPE r [<!ENTITY % p SYSTEM "file://{tmp_path}/x.dtd"> %p;]><root/>'
    assert [d.code for d in parse_xml_string(text)[1]] == ["XML005"]
    xinclude = (
        '<root BTCPP_format="4" xmlns:xi="http://www.w3.org/2001/XInclude">'
        f'<xi:include href="file://{tmp_path}/x.xml"/><BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree></root>'
    )
    doc, diagnostics = parse_xml_string(xinclude)
    assert doc is not None and diagnostics == []


def test_an_entity_reference_without_a_declaration_is_malformed() -> None:
    doc, diagnostics = parse_xml_string('<root BTCPP_format="4">&xxe;</root>')
    assert doc is None and [(d.code, d.span.line, d.span.column) for d in diagnostics] == [("XML001", 1, 29)]


def test_deep_nesting_is_refused_with_a_clear_message() -> None:
    depth = 300
    text = '<root BTCPP_format="4"><BehaviorTree ID="T">' + "<Inverter>" * depth + "</Inverter>" * depth
    doc, diagnostics = parse_xml_string(text + "</BehaviorTree></root>")
    assert doc is None
    (d,) = diagnostics
    assert d.code == "XML001" and "256 levels" in d.message


def test_the_deepest_accepted_nesting_validates_without_recursion_trouble() -> None:
    depth = 250
    text = '<root BTCPP_format="4"><BehaviorTree ID="T">' + "<Inverter>" * depth + "<AlwaysSuccess/>"
    text += "</Inverter>" * depth + "</BehaviorTree></root>"
    assert parse_and_validate(text) == []


def test_a_large_file_is_refused_before_parsing(tmp_path: Path) -> None:
    path = tmp_path / "big.xml"
    with open(path, "wb") as f:
        f.write(b'<root BTCPP_format="4"><!--')
        f.truncate(64 * 1024 * 1024 + 10)
    doc, diagnostics = load_document(str(path))
    assert doc is None and [d.code for d in diagnostics] == ["XML004"]
    os.remove(path)


def test_lone_surrogates_in_a_str_are_reported() -> None:
    doc, diagnostics = parse_xml_string('<root BTCPP_format="4">\ud800</root>')
    assert doc is None and [d.code for d in diagnostics] == ["XML002"]


def _corpus_texts() -> list[bytes]:
    if not CORPUS.is_dir():
        return [
            b'<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence><AlwaysSuccess/></Sequence></BehaviorTree></root>'
        ]
    return [p.read_bytes() for p in sorted(CORPUS.rglob("*.xml"))]


CORPUS_TEXTS = _corpus_texts()
SNIPPETS = [
    b"<",
    b">",
    b"/>",
    b"</",
    b'"',
    b"'",
    b"=",
    b"{",
    b"}",
    b"&",
    b"&lt;",
    b"<!--",
    b"-->",
    b' ID="X"',
    b'<SubTree ID="T"/>',
    b"<Sequence>",
    b"</Sequence>",
    b'_skipIf="a &lt;"',
    b"\x00",
    b"\xff",
    b"\xc3",
    b"<!DOCTYPE x>",
    b'<include path="x.xml"/>',
    b"<TreeNodesModel/>",
    b'num_cycles="x"',
    b"\r\n",
]


@st.composite
def mutated_corpus(draw: st.DrawFn) -> bytes:
    data = bytearray(draw(st.sampled_from(CORPUS_TEXTS)))
    for _ in range(draw(st.integers(1, 6))):
        if not data:
            break
        at = draw(st.integers(0, len(data) - 1))
        action = draw(st.sampled_from(["insert", "delete", "replace", "attribute"]))
        if action == "insert":
            data[at:at] = draw(st.sampled_from(SNIPPETS))
        elif action == "delete":
            del data[at : at + draw(st.integers(1, 40))]
        elif action == "replace":
            data[at : at + 1] = draw(st.binary(min_size=0, max_size=3))
        else:
            quote = data.find(b'="', at)
            if quote >= 0:
                end = data.find(b'"', quote + 2)
                if end >= 0:
                    data[quote + 2 : end] = draw(
                        st.sampled_from([b"", b"{", b"{}", b"abc", b"-1", b"{ k }", b"@k", b"a := ;"])
                    )
    return bytes(data)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.binary(max_size=400))
def test_random_bytes_never_crash(data: bytes) -> None:
    parse_and_validate(data)
    parse_and_validate(b'<root BTCPP_format="4">' + data + b"</root>")


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(mutated_corpus(), st.booleans())
def test_mutated_corpus_never_crashes(data: bytes, allow_unknown: bool) -> None:
    parse_and_validate(data, allow_unknown)


@settings(max_examples=100, deadline=None)
@given(st.text(alphabet=st.sampled_from(list("<>/=\"' {}&;:_-abcDT!?\n\t")), max_size=200))
def test_random_markup_never_crashes(text: str) -> None:
    parse_and_validate(text)
    parse_and_validate(f'<root BTCPP_format="4"><BehaviorTree ID="T">{text}</BehaviorTree></root>')


@pytest.mark.parametrize("allow_unknown", [False, True])
def test_every_corpus_file_parses_without_internal_errors(allow_unknown: bool) -> None:
    for data in CORPUS_TEXTS:
        parse_and_validate(data, allow_unknown)


_BIG = "x" * (11 * 1024 * 1024)


@pytest.mark.parametrize(
    ("text", "words"),
    [
        (
            f'<root BTCPP_format="4"><BehaviorTree ID="M"><Script code="{_BIG}"/></BehaviorTree></root>',
            "longer than 10 MB",
        ),
        (
            f'<root BTCPP_format="4"><BehaviorTree ID="M"><A/></BehaviorTree>{_BIG}</root>',
            "a text is longer than 10 MB",
        ),
        (f'<root BTCPP_format="4"><!--{_BIG}--></root>', "a comment is longer than 10 MB"),
        ('<root BTCPP_format="4"><A' + "a" * 60_000 + "/></root>", "name is longer than 50,000 characters"),
    ],
    ids=["attribute", "text", "comment", "name"],
)
def test_size_limits_are_said_in_words_not_libxml2_options(text: str, words: str) -> None:
    """Issue 13, item 21: the message said "try XML_PARSE_HUGE" (a libxml2 option the user cannot set)."""
    doc, diagnostics = parse_xml_string(text, path="big.xml")
    (d,) = diagnostics
    assert doc is None and d.code == "XML001" and words in d.message, d.message
    assert "XML_PARSE_HUGE" not in d.message and "Resource limit" not in d.message
