"""load_document picks the front end by extension and says clearly what it cannot read."""

from __future__ import annotations

from pathlib import Path

import pytest

from costbt_dsl.frontends import load_document

TREE = '<root BTCPP_format="4"><BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree></root>'


@pytest.mark.parametrize("name", ["t.xml", "T.XML", "project.btproj", "tree.bt", "noext"])
def test_xml_is_read(tmp_path: Path, name: str) -> None:
    (tmp_path / name).write_text("\ufeff  \n" + TREE, encoding="utf-8")
    doc, diagnostics = load_document(str(tmp_path / name))
    assert doc is not None and diagnostics == []
    assert doc.path == str(tmp_path / name) and doc.trees[0].id == "T"


def test_the_dsl_is_read_by_its_extension(tmp_path: Path) -> None:
    (tmp_path / "t.cbt").write_text("tree T {\n  AlwaysSuccess\n}\n", encoding="utf-8")
    doc, diagnostics = load_document(str(tmp_path / "t.cbt"))
    assert doc is not None and diagnostics == []
    assert doc.trees[0].id == "T" and doc.trees[0].root.id == "AlwaysSuccess"


def test_unknown_non_xml_file(tmp_path: Path) -> None:
    (tmp_path / "notes.txt").write_text("not a tree\n", encoding="utf-8")
    doc, diagnostics = load_document(str(tmp_path / "notes.txt"))
    assert doc is None and [d.code for d in diagnostics] == ["SRC002"]


@pytest.mark.parametrize("name", ["missing.xml", "missing.txt"])
def test_missing_file(tmp_path: Path, name: str) -> None:
    doc, diagnostics = load_document(str(tmp_path / name))
    assert doc is None
    (d,) = diagnostics
    assert (d.code, d.span.path, d.span.line, d.span.column) == ("SRC001", str(tmp_path / name), 1, 1)


def test_a_directory_is_not_a_file(tmp_path: Path) -> None:
    doc, diagnostics = load_document(str(tmp_path))
    assert doc is None and [d.code for d in diagnostics] == ["SRC001"]
