"""Mermaid ``flowchart TD`` text for tree graphs (GitHub renders it in Markdown).

Each style maps its shapes onto Mermaid's as far as Mermaid has them (see the style modules). Ids
are ``n<uid>``; nodes and edges come in pre-order, which is also the order Mermaid lays children out
left to right. An overlay adds a title with the tick and one ``style`` line per coloured node.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import networkx as nx

from costbt_dsl.render._common import mermaid_quote
from costbt_dsl.render.layout import Style, layout
from costbt_dsl.render.styles import rules

if TYPE_CHECKING:
    from costbt_dsl.render.overlay import Overlay

__all__ = ["to_mermaid"]


def to_mermaid(
    graph: nx.DiGraph,
    *,
    collapse: bool = False,
    style: Style = Style.textbook,
    ports: bool = False,
    overlay: Overlay | None = None,
) -> str:
    """The Mermaid text of a tree graph.

    Args:
        graph: a tree graph from :func:`costbt_dsl.compile.graph.build_graph`.
        collapse: draw SubTree calls as single nodes.
        style: the notation.
        ports: list each node's ports in its label.
        overlay: statuses, visit counts and costs at one tick of a trace.

    Returns:
        A ``flowchart TD`` ending with a newline.
    """
    look = rules(style)
    items, links = layout(graph, collapse, ports=ports, overlay=overlay)
    lines = []
    if overlay is not None:
        lines += ["---", f"title: 'tick {overlay.tick}: {look.legend}'", "---"]
    lines.append("flowchart TD")
    lines += [f"  {look.mermaid_node(item)}" for item in items]
    for link in links:
        arrow = f" {look.mermaid_link}|{mermaid_quote(link.label)}| " if link.label else f" {look.mermaid_link} "
        lines.append(f"  n{link.parent}{arrow}n{link.child}")
    lines += look.mermaid_classes
    if overlay is not None:
        for item in items:
            props = look.mermaid_overlay(item)
            if props is not None:
                lines.append(f"  style n{item.uid} {props}")
    return "\n".join(lines) + "\n"
