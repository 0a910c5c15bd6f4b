"""UIDs, full paths and subtree order for every tree of the shared corpus that BehaviorTree.CPP 4.10 loads.

The expectation is derived here, from the file's raw XML (ElementTree, not costbt's front ends) and
the rules BT.CPP 4.10 follows: UIDs from 1 in pre-order with each subtree instance expanded in place
(a SubTree node before its contents); a node's instance name is its ``name`` unless that is absent
or equals its ID (the subtree ID for a SubTree node), else ``ID::uid``; inside an instance the full
path is the instance path, ``/``, the instance name; an instance's path is the parent's, ``/``, and
the SubTree node's ``name`` if written (even equal to the ID), else ``ID::uid``; instances in the
order the walk reaches them, the main tree first. ``SOURCES.md`` says which tree BT.CPP instantiated
and how many subtree instances it made; both are checked too. Then the runtime tree costbt builds
numbers its nodes the same way (the ``.btlog`` records use ``RuntimeNode.uid``).
"""

from __future__ import annotations

import os
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from costbt_dsl.diagnostics import Severity
from costbt_dsl.groot.tree_xml import groot_tree
from costbt_dsl.loader import load

CORPUS = Path(__file__).resolve().parents[2].parent / "shared" / "corpus" / "btcpp-xml"
_SECTION = re.compile(r"^### `(?P<path>[^`]+)`\s*$")
_OK = re.compile(r"^- BT\.CPP 4\.10 load: OK \(instantiated '(?P<main>[^']+)', (?P<n>\d+) subtree instances?\)")
_EXPLICIT = ("Action", "Condition", "Control", "Decorator")
#: costbt reads this BT.CPP 3 name as the v4 type (BT.CPP 4.10 knew it only as a dummy custom node).
_V3_NAMES = {"SequenceStar": "SequenceWithMemory"}


def _loaded_by_btcpp() -> list[tuple[str, str, int]]:
    """(file, main tree ID, instance count) per file BT.CPP 4.10 loads; fails under CI without the corpus."""
    sources = CORPUS / "SOURCES.md"
    if not sources.is_file():
        if os.environ.get("CI") == "true":
            pytest.fail(f"the shared corpus is missing: {sources}")
        pytest.skip(f"the shared corpus is not here: {sources}")
    out: list[tuple[str, str, int]] = []
    current: str | None = None
    for line in sources.read_text(encoding="utf-8").splitlines():
        if (m := _SECTION.match(line)) is not None:
            current = m.group("path")
        elif current is not None and (m := _OK.match(line)) is not None:
            out.append((current, m.group("main"), int(m.group("n"))))
            current = None
    return out


def _cases() -> list[tuple[str, str, int]]:
    try:
        return _loaded_by_btcpp()
    except pytest.skip.Exception:
        return []


CASES = _cases()


def _expected(path: Path, main: str) -> tuple[list[tuple[int, str, str]], list[tuple[str, str]]]:
    """(uid, ID, full path) of every node and (tree ID, path) of every instance, by BT.CPP's rules."""
    trees: dict[str, ET.Element] = {}

    def read(file: Path) -> None:  # included files first, so the including file's definitions win
        root = ET.parse(file).getroot()
        for inc in root.findall("include"):
            read(file.parent / inc.attrib["path"])
        trees.update((bt.attrib["ID"], bt) for bt in root.findall("BehaviorTree"))

    read(path)
    nodes: list[tuple[int, str, str]] = []
    instances: list[tuple[str, str]] = []

    def instance(tree_id: str, ipath: str) -> None:
        instances.append((tree_id, ipath))
        body = list(trees[tree_id])
        assert len(body) == 1, f"tree {tree_id} must have one root element"
        visit(body[0], ipath)

    def visit(el: ET.Element, ipath: str) -> None:
        uid = len(nodes) + 1
        prefix = f"{ipath}/" if ipath else ""
        name = el.attrib.get("name")
        if el.tag == "SubTree":
            sid = el.attrib["ID"]
            nodes.append((uid, "SubTree", prefix + (name if name and name != sid else f"{sid}::{uid}")))
            instance(sid, prefix + (name if name is not None else f"{sid}::{uid}"))
            return
        ident = el.attrib["ID"] if el.tag in _EXPLICIT else el.tag
        ident = _V3_NAMES.get(ident, ident)
        nodes.append((uid, ident, prefix + (name if name and name != ident else f"{ident}::{uid}")))
        for child in el:
            visit(child, ipath)

    instance(main, "")
    return nodes, instances


def test_the_corpus_has_trees_btcpp_loads() -> None:
    assert len(_loaded_by_btcpp()) >= 60


@pytest.mark.parametrize(("name", "main", "count"), CASES, ids=[c[0] for c in CASES])
def test_uids_and_paths_are_btcpps(name: str, main: str, count: int) -> None:
    path = CORPUS / name
    loaded = load(str(path), allow_unknown=True)
    errors = [d for d in loaded.diagnostics if d.severity is Severity.ERROR]
    assert not errors and loaded.document is not None, errors
    assert loaded.main_tree == main
    nodes, instances = _expected(path, main)
    assert len(instances) == count  # SOURCES.md counts the main tree as an instance
    made = groot_tree(loaded.document.tree_map(), main, loaded.catalogue)
    assert [(n.uid, n.id, n.full_path) for n in made.nodes] == nodes
    assert [(s.id, s.path) for s in made.subtrees] == instances
    # the XML says the same: every _uid once, the SubTree nodes' and instances' _fullpath
    xml = ET.fromstring(made.xml)
    assert xml.attrib == {"BTCPP_format": "4"}
    blocks = xml.findall("BehaviorTree")
    assert [(b.attrib["ID"], b.attrib["_fullpath"]) for b in blocks] == instances
    uids = sorted(int(e.attrib["_uid"]) for b in blocks for e in b.iter() if "_uid" in e.attrib)
    assert uids == list(range(1, len(nodes) + 1))
    subtree_paths = {int(e.attrib["_uid"]): e.attrib["_fullpath"] for b in blocks for e in b.iter("SubTree")}
    assert subtree_paths == {uid: p for uid, ident, p in nodes if ident == "SubTree"}
    for sub, block in zip(made.subtrees, blocks, strict=True):  # each block holds exactly its instance's nodes
        assert sorted(int(e.attrib["_uid"]) for e in block.iter() if "_uid" in e.attrib) == sub.uids


def test_runtime_uids_match() -> None:
    """Every corpus tree the dry-run can build (not those with a custom control or decorator) numbers alike,
    and a .btlog of a few ticks of it names, in each record, the element of that very node."""
    import io

    from btlog_reader import read_log

    from costbt_backends.dryrun.backend import DryRunBackend
    from costbt_backends.dryrun.script import DryRunScript
    from costbt_dsl.diagnostics import DiagnosticError
    from costbt_dsl.groot.btlog import BtlogWriter
    from costbt_dsl.runtime.runner import RunOptions, run

    built = 0
    for name, main, _count in _loaded_by_btcpp():
        loaded = load(str(CORPUS / name), allow_unknown=True)
        assert loaded.document is not None
        made = groot_tree(loaded.document.tree_map(), main, loaded.catalogue)
        sink = io.BytesIO()
        writer = BtlogWriter(sink, made.xml)
        try:
            tree = DryRunBackend().build(loaded, DryRunScript("<none>"), [writer])  # type: ignore[list-item]
        except DiagnosticError as exc:  # a custom node with children: the dry-run has no implementation
            assert all("takes children" in d.message for d in exc.diagnostics), exc.diagnostics
            continue
        assert [(n.uid, n.id) for n in tree.nodes] == [(n.uid, n.id) for n in made.nodes], name
        outcome = run(tree, RunOptions(ticks=3), writer)
        log = read_log(sink.getvalue())
        elements = log.uids()
        by_uid = {n.uid: n for n in tree.nodes}
        for _dt, uid, _status in log.records:
            tag = elements[uid].tag
            assert tag == by_uid[uid].id, (name, uid, tag)
        if outcome.error is None:  # (a script of the tree may raise: its records are still checked)
            assert log.records, name
        built += 1
    assert built >= 30  # of 61 (the others have custom controls or decorators, Nav2 or MoveIt Pro ones)
