"""Front ends: every source syntax read into the one IR (:class:`~costbt_dsl.ir.document.Document`).

:func:`load_document` picks the front end by the file's extension: ``.xml`` (and ``.btproj``, Groot2's
project files) is BehaviorTree.CPP XML; ``.yaml``/``.yml`` is costbt's YAML syntax
(:mod:`costbt_dsl.frontends.yaml_frontend`); ``.cbt`` is costbt's DSL (:mod:`costbt_dsl.frontends.cbt_frontend`);
any other file is read as XML if its first non-blank character is ``<``.
"""

from __future__ import annotations

import os

from costbt_dsl.diagnostics import Diagnostic, SourceSpan, error
from costbt_dsl.frontends.cbt_frontend import parse_cbt_file, parse_cbt_string
from costbt_dsl.frontends.xml import parse_xml_file, parse_xml_string
from costbt_dsl.frontends.yaml_frontend import parse_yaml_file, parse_yaml_string
from costbt_dsl.ir.document import Document

__all__ = [
    "load_document",
    "parse_cbt_file",
    "parse_cbt_string",
    "parse_xml_file",
    "parse_xml_string",
    "parse_yaml_file",
    "parse_yaml_string",
]

_XML_EXTENSIONS = frozenset({".xml", ".btproj"})
_YAML_EXTENSIONS = frozenset({".yaml", ".yml"})
_CBT_EXTENSIONS = frozenset({".cbt"})


def _looks_like_xml(path: str) -> tuple[bool, str | None]:
    from costbt_dsl.frontends.text_input import read_regular_file

    head, problem = read_regular_file(path, 4096)
    if head is None:
        return False, problem
    head = head.removeprefix(b"\xef\xbb\xbf").lstrip()
    return head.startswith(b"<"), None


def load_document(path: str) -> tuple[Document | None, list[Diagnostic]]:
    """Read a tree file in whichever syntax its extension says.

    Args:
        path: the file; diagnostics use it as given.

    Returns:
        The document (None when it could not be read) and the front end's diagnostics.
    """
    extension = os.path.splitext(path)[1].lower()
    if extension in _XML_EXTENSIONS:
        return parse_xml_file(path)
    if extension in _YAML_EXTENSIONS:
        return parse_yaml_file(path)
    if extension in _CBT_EXTENSIONS:
        return parse_cbt_file(path)
    is_xml, problem = _looks_like_xml(path)
    if problem is not None:
        return None, [error("SRC001", f"cannot read file: {problem}", SourceSpan(path, 1, 1))]
    if is_xml:
        return parse_xml_file(path)
    msg = f"unknown file type '{extension or path}': costbt reads BT.CPP XML (.xml), YAML (.yaml) and its DSL (.cbt)"
    return None, [error("SRC002", msg, SourceSpan(path, 1, 1))]
