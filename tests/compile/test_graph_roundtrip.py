"""XML → YAML → XML and XML → DSL → XML give the same IR and the same compiled graph (issue #4).

For every XML tree of ``trees/`` and every file of the shared corpus that loads without an error
(unknown node IDs accepted, as BT.CPP accepts them once registered in C++), the document is written
as YAML and as the DSL, each written file is loaded again and written back as XML, and loaded once
more. Every one of these documents must have the IR of the original (spans aside) and compile to
the same graph for each of its trees: the same node attributes (the source span aside) under the
same uids, and the same edges with the same child order.

The converted files are written into a copy of the folder the original lives in, beside the copy
of the original, so that relative ``<include>`` paths resolve as they do for the original.
"""

from __future__ import annotations

import dataclasses
import os
import shutil
from collections.abc import Callable
from pathlib import Path

import networkx as nx
import pytest

from costbt_dsl.compile.graph import graph_from_loaded, to_node_link
from costbt_dsl.diagnostics import DiagnosticError
from costbt_dsl.frontends.writers import write_cbt, write_xml, write_yaml
from costbt_dsl.frontends.writers.compare import ir_difference
from costbt_dsl.ir.document import Document
from costbt_dsl.loader import Loaded, load

REPO = Path(__file__).resolve().parents[2]
TREES_DIR = REPO / "trees"
TREES = sorted(str(p) for p in TREES_DIR.glob("**/*.xml"))

#: Each conversion: the suffix of the written file and the writer.
Writer = Callable[[Document], str]
CHAINS: dict[str, tuple[tuple[str, Writer], ...]] = {
    "yaml": ((".yaml", write_yaml),),
    "yaml-xml": ((".yaml", write_yaml), (".xml", write_xml)),
    "cbt": ((".cbt", write_cbt),),
    "cbt-xml": ((".cbt", write_cbt), (".xml", write_xml)),
}

#: A tree's compiled graph with the places it was written removed, or the diagnostics building it raised.
GraphShape = tuple[dict[str, object], list[tuple[int, dict[str, object]]], list[tuple[int, int, int]]] | list[str]


def graph_shape(graph: nx.DiGraph) -> GraphShape:
    """The graph's attributes (the source file aside), its nodes (the span aside) and its ordered edges."""
    data = to_node_link(graph)
    attrs = {k: v for k, v in data["graph"].items() if k != "source"}
    nodes = [(n["id"], {k: v for k, v in n.items() if k not in ("id", "span")}) for n in data["nodes"]]
    edges = [(e["source"], e["target"], e["order"]) for e in data["edges"]]
    return attrs, nodes, edges


def graphs_of(loaded: Loaded) -> dict[str, GraphShape]:
    """The graph shape of every tree of the loaded document, by tree ID.

    A tree that cannot be built on its own (a SubTree it calls is missing) gives the codes and
    messages of the diagnostics the builder raised, which must then be the same for every syntax.
    """
    assert loaded.document is not None
    out: dict[str, GraphShape] = {}
    for tree in loaded.document.trees:
        try:
            out[tree.id] = graph_shape(graph_from_loaded(loaded.document, loaded.catalogue, tree.id))
        except DiagnosticError as exc:
            out[tree.id] = [f"{d.code}: {d.message}" for d in exc.diagnostics]
    return out


def copy_of(path: Path, root: Path, into: Path) -> Path:
    """The copy of ``path`` in a copy of ``root`` (made once under ``into``), so that includes resolve."""
    copied = into / root.name
    if not copied.exists():
        shutil.copytree(root, copied)
    return copied / path.relative_to(root)


def check_round_trips(path: Path, root: Path, into: Path) -> int | None:
    """Check every chain of conversions of ``path``: how many trees it compiles, None when it does not load.

    A file of node models alone (a Groot palette) has no tree: only its IR is compared.
    """
    source = copy_of(path, root, into)
    original = load(str(source), allow_unknown=True)
    if not original.ok or original.document is None:
        return None
    expected = graphs_of(original)
    source_path = original.document.path
    for chain_name, chain in CHAINS.items():
        document = original.document
        target = source
        for step, (suffix, write) in enumerate(chain):
            target = source.with_name(f"{source.stem}.roundtrip-{chain_name}-{step}{suffix}")
            target.write_text(write(document), encoding="utf-8")
            again = load(str(target), allow_unknown=True)
            where = f"{path} via {chain_name} (step {step}, {target.name})"
            assert again.ok and again.document is not None, (where, [str(d) for d in again.diagnostics[:3]])
            difference = ir_difference(original.document, dataclasses.replace(again.document, path=source_path))
            assert difference is None, (where, difference)
            assert again.main_tree == original.main_tree, where
            assert graphs_of(again) == expected, where
            document = again.document
    return len(expected)


@pytest.mark.parametrize("path", TREES, ids=lambda p: os.path.relpath(p, TREES_DIR))
def test_trees_compile_to_the_same_graph_in_every_syntax(path: str, tmp_path: Path) -> None:
    assert check_round_trips(Path(path), TREES_DIR, tmp_path), f"{path} does not load or has no tree"


def test_corpus_compiles_to_the_same_graph_in_every_syntax(shared_dir: Path, tmp_path: Path) -> None:
    corpus = shared_dir / "corpus" / "btcpp-xml"
    assert corpus.is_dir(), f"the shared corpus is missing: {corpus}"
    files = sorted(corpus.rglob("*.xml"))
    trees = [check_round_trips(p, corpus, tmp_path) for p in files]
    with_trees = sum(1 for n in trees if n)
    assert with_trees >= 50, f"only {with_trees} of {len(files)} corpus files load and have a tree"


def test_graph_shape_sees_a_changed_port(tmp_path: Path) -> None:
    """The comparison is not blind: a tree whose port value differs gives another shape."""
    a = tmp_path / "a.xml"
    a.write_text(
        '<root BTCPP_format="4" main_tree_to_execute="M"><BehaviorTree ID="M">'
        '<Sequence><Sleep msec="10"/><AlwaysSuccess/></Sequence></BehaviorTree></root>',
        encoding="utf-8",
    )
    b = tmp_path / "b.xml"
    b.write_text(a.read_text(encoding="utf-8").replace('msec="10"', 'msec="11"'), encoding="utf-8")
    first, second = graphs_of(load(str(a))), graphs_of(load(str(b)))
    assert first != second
    moved = tmp_path / "c.xml"
    moved.write_text(a.read_text(encoding="utf-8").replace("<Sequence>", "\n  <Sequence>"), encoding="utf-8")
    assert graphs_of(load(str(moved))) == first  # a span that moved does not count
