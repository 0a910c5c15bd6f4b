"""Turning untrusted bytes into an lxml element tree without risk, or into located diagnostics.

The parser never resolves entities, never loads a DTD, never touches the network and keeps libxml2's
default limits (``huge_tree=False``: nesting depth 256, text nodes of 10 MB). A document type declaration
is refused outright (no DTD means no entity expansion, so "billion laughs" and external-entity tricks
cannot work). Inputs larger than :data:`MAX_INPUT_BYTES` are refused before parsing. Text is read as
UTF-8, as BehaviorTree.CPP (tinyxml2) reads it, whatever the XML declaration says.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from lxml import etree

from costbt_dsl.diagnostics import Diagnostic, SourceSpan, error
from costbt_dsl.frontends._xmlscan import LineIndex

#: The largest document the front end reads.
MAX_INPUT_BYTES = 64 * 1024 * 1024

_UTF8_BOM = b"\xef\xbb\xbf"
_LXML_POSITION_SUFFIX = re.compile(r",\s*line \d+,\s*column \d+\s*$")
_PROLOG_ITEM = re.compile(r"\s*(<\?.*?\?>|<!--.*?-->)", re.S)
_PARSER_JARGON = re.compile(r"^Resource limit exceeded:\s*|[,;]?\s*(?:try|use) XML_PARSE_HUGE(?: option)?", re.I)
#: libxml2's messages for its size limits, in words (its option names mean nothing to a user).
_LIMITS: tuple[tuple[str, str], ...] = (
    ("Excessive depth", "elements are nested more than 256 levels deep"),
    ("Text node too long", "a text is longer than 10 MB, more than costbt reads"),
    ("Comment too big", "a comment is longer than 10 MB, more than costbt reads"),
    ("Name too long", "an element or attribute name is longer than 50,000 characters, more than costbt reads"),
    ("AttValue length too long", "an attribute value is longer than 10 MB, more than costbt reads"),
    ("Buffer size limit exceeded", "a name, attribute value or text is longer than 10 MB, more than costbt reads"),
)


@dataclass(frozen=True, slots=True)
class ParsedXml:
    """A parsed document: the root element and the decoded text it came from."""

    root: etree._Element
    text: str
    #: Characters removed from the start of the text before counting columns (a byte-order mark).
    bom: bool


def _byte_position(data: bytes, byte_offset: int, bom: bool) -> tuple[int, int]:
    """1-based line and character column of a byte offset of UTF-8 ``data``."""
    prefix = data[:byte_offset]
    line_start = max(prefix.rfind(b"\n"), prefix.rfind(b"\r")) + 1
    line = prefix.count(b"\n") + prefix.count(b"\r") - prefix.count(b"\r\n") + 1
    column = len(prefix[line_start:].decode("utf-8", errors="replace")) + 1
    if bom and line_start == 0:
        column -= 1
    return line, max(column, 1)


def decode(data: bytes, path: str) -> tuple[str | None, bool, list[Diagnostic]]:
    """Decode ``data`` as UTF-8 (an optional BOM removed); invalid bytes give a located diagnostic."""
    if len(data) > MAX_INPUT_BYTES:
        mib = MAX_INPUT_BYTES // (1024 * 1024)
        return (
            None,
            False,
            [error("XML004", f"file is larger than {mib} MiB; costbt refuses to read it", SourceSpan(path, 1, 1))],
        )
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        msg = "file is UTF-16 encoded; BT.CPP and costbt read XML as UTF-8: save it as UTF-8"
        return None, False, [error("XML002", msg, SourceSpan(path, 1, 1))]
    bom = data.startswith(_UTF8_BOM)
    body = data[len(_UTF8_BOM) :] if bom else data
    try:
        text = body.decode("utf-8")
    except UnicodeDecodeError as exc:
        line, column = _byte_position(data, exc.start + (len(_UTF8_BOM) if bom else 0), bom)
        bad = body[exc.start : exc.start + 1].hex()
        msg = f"invalid UTF-8 (byte 0x{bad}); BT.CPP and costbt read XML as UTF-8: save the file as UTF-8"
        return None, False, [error("XML002", msg, SourceSpan(path, line, column, line, column + 1))]
    return text, bom, []


def _doctype_offset(text: str) -> int | None:
    """Offset of a ``<!DOCTYPE`` in the prolog (before the first element), if any."""
    pos = 0
    while True:
        m = _PROLOG_ITEM.match(text, pos)
        if m is None:
            break
        pos = m.end()
    rest = len(text) - len(text[pos:].lstrip())
    if text.startswith("<!DOCTYPE", rest) or text.startswith("<!ENTITY", rest):
        return rest
    return None


def _plain(message: str) -> str:
    """libxml2's ``message`` without its jargon: a size limit in words, no ``XML_PARSE_HUGE`` advice."""
    for marker, words in _LIMITS:
        if marker.lower() in message.lower():
            return words
    return _PARSER_JARGON.sub("", message).strip() or "syntax error"


def _parser() -> etree.XMLParser:
    return etree.XMLParser(
        resolve_entities=False,
        no_network=True,
        load_dtd=False,
        dtd_validation=False,
        huge_tree=False,
        remove_comments=False,
        remove_pis=False,
        recover=False,
        collect_ids=False,
        encoding="utf-8",
    )


def parse_bytes(data: bytes, path: str) -> tuple[ParsedXml | None, list[Diagnostic]]:
    """Parse ``data`` safely; return the tree, or None and the diagnostics that explain why not."""
    text, bom, diagnostics = decode(data, path)
    if text is None:
        return None, diagnostics
    if not text.strip():
        return None, [
            error(
                "XML003",
                'the document is empty; a BT.CPP file starts with <root BTCPP_format="4">',
                SourceSpan(path, 1, 1),
            )
        ]
    doctype = _doctype_offset(text)
    if doctype is not None:
        line, column = LineIndex(text).position(doctype)
        msg = "DOCTYPE and entity declarations are not allowed (they are never needed in a BT.CPP file); remove them"
        return None, [error("XML005", msg, SourceSpan(path, line, column, line, column + 9))]
    try:
        root = etree.fromstring(data, _parser())
    except etree.XMLSyntaxError as exc:
        # libxml2 counts columns in characters of the UTF-8 input (a BOM not counted), as costbt does.
        line, column = exc.position if exc.position else (1, 1)
        line, column = max(line or 1, 1), max(column or 1, 1)
        message = _plain(_LXML_POSITION_SUFFIX.sub("", str(exc.msg or exc)).strip() or "syntax error")
        return None, [error("XML001", f"malformed XML: {message}", SourceSpan(path, line, column))]
    docinfo = root.getroottree().docinfo
    if getattr(docinfo, "doctype", "") or getattr(docinfo, "internalDTD", None) is not None:
        msg = "DOCTYPE and entity declarations are not allowed (they are never needed in a BT.CPP file); remove them"
        return None, [error("XML005", msg, SourceSpan(path, 1, 1))]
    return ParsedXml(root, text, bom), []
