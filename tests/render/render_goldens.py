"""What the diagram tests share: the sample trees, their graphs and the golden-file check."""

from __future__ import annotations

import os
from pathlib import Path

import networkx as nx

from costbt_dsl.compile.graph import graph_from_loaded
from costbt_dsl.loader import load

REPO = Path(__file__).resolve().parents[2]
GOLDEN = REPO / "tests" / "golden"
HELLO = REPO / "trees" / "hello.xml"
EXPERIMENT = REPO / "trees" / "paper" / "experiment.xml"


def graph_of(path: Path) -> nx.DiGraph:
    """The compiled graph of the main tree of ``path`` (which must load without a problem)."""
    loaded = load(str(path))
    assert loaded.ok and loaded.document is not None and loaded.main_tree is not None
    return graph_from_loaded(loaded.document, loaded.catalogue, loaded.main_tree)


def check_golden(name: str, text: str) -> None:
    """``text`` equals the golden file ``tests/golden/NAME`` (``COSTBT_REGEN=1`` rewrites it)."""
    path = GOLDEN / name
    if os.environ.get("COSTBT_REGEN"):
        path.write_text(text, "utf-8")
    assert path.exists(), f"missing golden file {path}: run with COSTBT_REGEN=1"
    assert text == path.read_text("utf-8"), f"{name} drifted from its golden file (COSTBT_REGEN=1 to accept)"
