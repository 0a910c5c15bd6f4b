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


def test_an_xml_file_includes_yaml_and_dsl_files_by_their_own_front_end(tmp_path: Path) -> None:
    """Issue 13, item 21: an included YAML file was read as XML ("malformed XML")."""
    (tmp_path / "n.yaml").write_text("trees:\n  - ID: N\n    root:\n      AlwaysSuccess: {}\n", encoding="utf-8")
    (tmp_path / "k.cbt").write_text("tree K {\n  AlwaysFailure\n}\n", encoding="utf-8")
    main = tmp_path / "m.xml"
    main.write_text(
        '<root BTCPP_format="4" main_tree_to_execute="M">\n  <include path="n.yaml"/>\n  <include path="k.cbt"/>\n'
        '  <BehaviorTree ID="M"><Sequence><SubTree ID="N"/><SubTree ID="K"/></Sequence></BehaviorTree>\n</root>\n',
        encoding="utf-8",
    )
    doc, diagnostics = load_document(str(main))
    assert diagnostics == [] and doc is not None
    assert set(doc.tree_map()) == {"M", "N", "K"}
    assert [inc.document.source_syntax for inc in doc.includes if inc.document] == ["yaml", "cbt"]
