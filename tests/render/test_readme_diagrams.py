"""The README's diagrams (docs/diagrams) are what the CLI draws now.

``docs/diagrams/regen.sh`` is run into a temporary folder and its DOT and Mermaid text must equal the
committed files byte for byte. SVG and PNG bytes depend on the graphviz and cairo versions, so they
are not compared: the committed SVG must show exactly the nodes, edges and labels of the committed
DOT (so it was drawn from it), and the PNG must be a PNG of a sensible size.
"""

from __future__ import annotations

import os
import re
import shutil
import struct
import subprocess
import sys
from pathlib import Path

import pytest
from lxml import etree

REPO = Path(__file__).resolve().parents[2]
DIAGRAMS = REPO / "docs" / "diagrams"
TREES = ("experiment", "simulation")
SVG = "{http://www.w3.org/2000/svg}"


def _regen(out: Path) -> None:
    has_dot = shutil.which("dot") is not None
    if not has_dot and os.environ.get("CI") == "true":
        pytest.fail("graphviz's dot is missing: CI must install it (make system)")
    env = {
        **os.environ,
        "PYTHONPATH": str(REPO),
        "COSTBT": f"{sys.executable} -m costbt_dsl",
        "FORMATS": "dot mmd svg png" if has_dot else "dot mmd",
    }
    subprocess.run(["bash", str(DIAGRAMS / "regen.sh"), str(out)], check=True, env=env, capture_output=True)


@pytest.fixture(scope="module")
def fresh(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("diagrams")
    _regen(out)
    return out


@pytest.mark.parametrize("tree", TREES)
@pytest.mark.parametrize("suffix", [".dot", ".mmd"])
def test_text_sources_are_current(fresh: Path, tree: str, suffix: str) -> None:
    committed = DIAGRAMS / f"{tree}{suffix}"
    assert committed.exists(), f"{committed} is missing: run docs/diagrams/regen.sh (make diagrams)"
    assert (fresh / f"{tree}{suffix}").read_text() == committed.read_text(), (
        f"{committed} is stale: run docs/diagrams/regen.sh (make diagrams)"
    )


def _dot_facts(text: str) -> tuple[set[str], int, list[str]]:
    nodes = set(re.findall(r"^  (n\d+) \[", text, re.M))
    edges = len(re.findall(r"^  n\d+ -> n\d+", text, re.M))
    labels = [part for label in re.findall(r'label="([^"]*)"', text) for part in label.split("\\n")]
    return nodes, edges, labels


def _svg_facts(path: Path) -> tuple[set[str], int, list[str]]:
    root = etree.parse(str(path)).getroot()
    groups = list(root.iter(f"{SVG}g"))
    nodes = {g.findtext(f"{SVG}title") or "" for g in groups if g.get("class") == "node"}
    edges = sum(1 for g in groups if g.get("class") == "edge")
    texts = [t.text or "" for t in root.iter(f"{SVG}text")]
    return nodes, edges, texts


@pytest.mark.parametrize("tree", TREES)
def test_svg_is_drawn_from_the_dot(fresh: Path, tree: str) -> None:
    nodes, edges, labels = _dot_facts((DIAGRAMS / f"{tree}.dot").read_text())
    svg_nodes, svg_edges, texts = _svg_facts(DIAGRAMS / f"{tree}.svg")
    assert svg_nodes == nodes and svg_edges == edges
    assert sorted(labels) == sorted(texts)
    if (fresh / f"{tree}.svg").exists():  # drawn here too: the same picture, whatever the graphviz version
        assert _svg_facts(fresh / f"{tree}.svg")[:2] == (svg_nodes, svg_edges)


@pytest.mark.parametrize("tree", TREES)
def test_png_is_a_png(tree: str) -> None:
    data = (DIAGRAMS / f"{tree}.png").read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    width, height = struct.unpack(">II", data[16:24])
    assert 400 < width < 4000 and 100 < height < 2000


MARK = re.compile(r"%% drawn by: costbt diagram trees/paper/(\w+)\.xml[^\n]*\n")


def _marked_blocks(text: str) -> list[tuple[str, str]]:
    """(tree, Mermaid text) of every ```mermaid block that starts with the ``%% drawn by:`` mark."""
    out = []
    for block in re.findall(r"```mermaid\n(.*?)```", text, re.S):
        mark = MARK.match(block)
        if mark is not None:
            out.append((mark.group(1), block[mark.end() :]))
    return out


def test_embedded_mermaid_is_current() -> None:
    """docs/diagrams/README.md, and the project README once it copies a block (marked ``%% drawn by:
    costbt diagram …``), embed the Mermaid text the CLI draws now."""
    notes = (DIAGRAMS / "README.md").read_text()
    blocks = _marked_blocks(notes)
    assert [tree for tree, _ in blocks] == ["experiment"]
    for tree in TREES:
        assert f"]({tree}.svg)" in notes
    for name, text in [("docs/diagrams/README.md", notes), ("README.md", (REPO / "README.md").read_text())]:
        for tree, block in _marked_blocks(text):
            assert block == (DIAGRAMS / f"{tree}.mmd").read_text(), f"{name}: stale Mermaid of {tree}"
