"""Every XML tree in ``trees/`` has ``.yaml`` and ``.cbt`` siblings that hold the same document.

The siblings are generated from the XML (``python -m costbt_dsl.frontends.writers.sync trees/``); this
test fails when one is missing, was edited by hand, or was not regenerated after the XML changed.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from costbt_dsl.frontends import parse_cbt_string, parse_xml_file, parse_yaml_string
from costbt_dsl.frontends.writers.compare import ir_difference
from costbt_dsl.frontends.writers.sync import COMMAND, SIBLINGS, expected_siblings, main, sync_folder, tree_sources

REPO = Path(__file__).resolve().parents[1]
TREES = tree_sources(REPO / "trees")
READERS = {".yaml": parse_yaml_string, ".cbt": parse_cbt_string}
HINT = f"regenerate the siblings with: {COMMAND}"


def test_there_are_trees() -> None:
    assert len(TREES) >= 3 and set(SIBLINGS) == set(READERS)


@pytest.mark.parametrize("source", TREES, ids=lambda p: str(p.relative_to(REPO / "trees")))
@pytest.mark.parametrize("suffix", sorted(SIBLINGS))
def test_sibling_exists_with_the_same_document(source: Path, suffix: str) -> None:
    sibling = source.with_suffix(suffix)
    assert sibling.is_file(), f"{sibling.relative_to(REPO)} is missing; {HINT}"
    xml_doc, diagnostics = parse_xml_file(str(source))
    assert xml_doc is not None and not any(d.is_error for d in diagnostics), diagnostics
    text = sibling.read_text(encoding="utf-8")
    doc, diagnostics = READERS[suffix](text, path=str(source), base_dir=os.path.dirname(source))
    assert doc is not None and not any(d.is_error for d in diagnostics), (str(sibling), diagnostics[:3], HINT)
    difference = ir_difference(xml_doc, doc)
    assert difference is None, f"{sibling.relative_to(REPO)} differs from {source.name} at {difference}; {HINT}"


@pytest.mark.parametrize("source", TREES, ids=lambda p: str(p.relative_to(REPO / "trees")))
def test_regenerating_gives_the_same_bytes(source: Path) -> None:
    siblings, diagnostics = expected_siblings(source)
    assert siblings and not diagnostics, diagnostics
    for sibling in siblings:
        assert sibling.is_current(), f"{sibling.path.relative_to(REPO)} is not what the writer makes now; {HINT}"


def test_sync_writes_missing_and_stale_siblings_and_check_reports_them(tmp_path: Path) -> None:
    tree = '<root BTCPP_format="4"><BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree></root>\n'
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "t.xml").write_text(tree, encoding="utf-8")
    (tmp_path / "t.script.xml").write_text("not a tree", encoding="utf-8")  # two suffixes: left alone
    assert main([str(tmp_path), "--check"]) == 1
    changed, problems = sync_folder(tmp_path)
    assert [c.path.name for c in changed] == ["t.yaml", "t.cbt"] and problems == []
    assert main([str(tmp_path), "--check"]) == 0
    (tmp_path / "sub" / "t.cbt").write_text("tree T {\n  AlwaysFailure\n}\n", encoding="utf-8")
    assert [c.path.name for c in sync_folder(tmp_path, check=True)[0]] == ["t.cbt"]
    (tmp_path / "bad.xml").write_text("<root>", encoding="utf-8")
    assert main([str(tmp_path)]) == 1 and not (tmp_path / "bad.cbt").exists()
    assert main([str(tmp_path / "nowhere")]) == 2
