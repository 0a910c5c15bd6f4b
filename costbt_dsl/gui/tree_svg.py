"""The tree drawn once at start for the operator's page, with every node tagged by its runtime path.

The SVG comes from the project's own renderer (:func:`costbt_dsl.render.dot.to_dot`, textbook
style, subtrees expanded) through graphviz's ``dot``. graphviz names each ``<g class="node">`` by
its DOT id (``n<uid>`` in its ``<title>``); this module adds ``data-path`` (the runtime path that
``status`` events carry) and ``data-kind`` so the page recolours nodes from the event stream
without knowing the layout. Fixed width and height are dropped so the drawing scales to its box.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import networkx as nx
from lxml import etree

from costbt_dsl.render.dot import RenderError, render_dot, to_dot

__all__ = ["TreeDrawing", "draw_tree"]

_SVG_NS = "http://www.w3.org/2000/svg"


class TreeDrawing:
    """The operator page's tree: SVG text, or why there is none.

    Attributes:
        svg: the SVG document (no XML declaration), or None.
        reason: why there is no SVG (``dot`` missing …), or None.
        paths: runtime path of every drawn node, by graph uid.
    """

    def __init__(self, svg: str | None, reason: str | None, paths: dict[int, str]) -> None:
        self.svg = svg
        self.reason = reason
        self.paths = paths


def draw_tree(graph: nx.DiGraph) -> TreeDrawing:
    """Render ``graph`` (from :func:`costbt_dsl.compile.graph.graph_from_loaded`) and tag its nodes."""
    paths = {int(uid): str(attrs["path"]) for uid, attrs in graph.nodes(data=True)}
    kinds = {int(uid): str(attrs["kind"]) for uid, attrs in graph.nodes(data=True)}
    with tempfile.TemporaryDirectory(prefix="costbt-serve-") as tmp:
        out = Path(tmp) / "tree.svg"
        try:
            render_dot(to_dot(graph), "svg", out)
        except RenderError as exc:
            return TreeDrawing(None, str(exc), paths)
        raw = out.read_bytes()
    return TreeDrawing(tag_svg(raw, paths, kinds), None, paths)


def tag_svg(raw: bytes, paths: dict[int, str], kinds: dict[int, str]) -> str:
    """Add ``data-path``/``data-kind`` to graphviz's node groups; drop the fixed size.

    Args:
        raw: graphviz's SVG output.
        paths: runtime path by graph uid.
        kinds: node kind by graph uid.
    """
    parser = etree.XMLParser(resolve_entities=False, no_network=True, remove_comments=True)
    root = etree.fromstring(raw, parser)
    for attr in ("width", "height"):
        if attr in root.attrib:
            del root.attrib[attr]
    root.set("class", "tree")
    root.set("preserveAspectRatio", "xMidYMin meet")
    for group in root.iter(f"{{{_SVG_NS}}}g"):
        if group.get("class") != "node":
            continue
        title = group.find(f"{{{_SVG_NS}}}title")
        name = (title.text or "") if title is not None else ""
        if not name.startswith("n") or not name[1:].isdigit():
            continue
        uid = int(name[1:])
        if uid in paths:
            group.set("data-path", paths[uid])
            group.set("data-kind", kinds.get(uid, ""))
    return etree.tostring(root, encoding="unicode")
