"""What a diagram draws, independent of style and syntax: items (nodes) and links in a stable order.

:func:`layout` walks a tree graph in pre-order (children left to right), optionally folding SubTree
calls, and attaches what an overlay knows about each node (:mod:`costbt_dsl.render.overlay`). The
renderers (:mod:`.dot`, :mod:`.mermaid`) turn items into text in one of the :class:`Style` s.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING

import networkx as nx

from costbt_dsl.compile.graph import children, roots

if TYPE_CHECKING:
    from costbt_dsl.render.overlay import Overlay

__all__ = ["COLLAPSE_THRESHOLD", "Item", "Link", "Style", "layout", "should_collapse", "task_ids"]

#: Graphs with more nodes than this are drawn with SubTree calls collapsed unless ``--expand`` is given.
COLLAPSE_THRESHOLD = 1000


class Style(str, Enum):
    """Diagram styles (``--style``)."""

    textbook = "textbook"
    groot = "groot"
    pytrees = "pytrees"


@dataclass(frozen=True, slots=True)
class Item:
    """One drawn node.

    Attributes:
        uid: the graph uid (DOT and Mermaid ids are ``n<uid>``).
        type: the node ID (``Sequence``, ``MoveTo``, ``SubTree``).
        kind: action, condition, control, decorator or subtree.
        name: the instance name.
        subtree: for SubTree calls, the tree they call.
        ports: the port attributes as written, in source order (empty unless ports are drawn).
        collapsed: a SubTree call drawn without the tree it calls.
        status: the status at the overlay's tick, or None without an overlay.
        visits: how often the node was ticked up to the overlay's tick, or None without an overlay.
    """

    uid: int
    type: str
    kind: str
    name: str
    subtree: str | None
    ports: tuple[tuple[str, str], ...] = ()
    collapsed: bool = False
    status: str | None = None
    visits: int | None = None


@dataclass(frozen=True, slots=True)
class Link:
    """One drawn edge, parent → child; ``label``: a SequenceCosts child's task id (and its cost)."""

    parent: int
    child: int
    label: str | None = None


def task_ids(attrs: dict[str, object]) -> list[str]:
    """The task ids of a SequenceCosts/FallbackCosts node's ``tasks`` port, one per child."""
    if attrs["type"] not in ("SequenceCosts", "FallbackCosts"):
        return []
    ports = attrs.get("ports")
    text = ports.get("tasks", "") if isinstance(ports, dict) else ""
    return [t.strip() for t in str(text).split(";") if t.strip()]


def should_collapse(graph: nx.DiGraph, collapse: bool, expand: bool) -> bool:
    """Whether SubTree calls are folded: ``--collapse``, or a graph beyond the threshold without ``--expand``."""
    return collapse or (not expand and graph.number_of_nodes() > COLLAPSE_THRESHOLD)


def _cost_label(task: str, overlay: Overlay | None) -> str:
    if overlay is None or task not in overlay.costs:
        return task
    return f"{task}\nC={overlay.costs[task]:.3f}"


def layout(
    graph: nx.DiGraph, collapse: bool = False, *, ports: bool = False, overlay: Overlay | None = None
) -> tuple[list[Item], list[Link]]:
    """The nodes and edges to draw, in a stable pre-order (so the output is deterministic).

    Args:
        graph: a tree graph from :func:`costbt_dsl.compile.graph.build_graph`.
        collapse: draw each SubTree call as one node, without the tree it calls.
        ports: carry each node's port attributes (for styles that list them).
        overlay: statuses, visit counts and costs at one tick of a trace.
    """
    items: list[Item] = []
    links: list[Link] = []
    for uid, parent, task in _walk(graph, collapse):
        a = graph.nodes[uid]
        path = str(a["path"])
        port_map = a.get("ports")
        items.append(
            Item(
                uid,
                str(a["type"]),
                str(a["kind"]),
                str(a["name"]),
                a.get("subtree"),
                tuple(port_map.items()) if ports and isinstance(port_map, dict) else (),
                collapse and a["kind"] == "subtree",
                overlay.status.get(path, "IDLE") if overlay is not None else None,
                overlay.visits.get(path, 0) if overlay is not None else None,
            )
        )
        if parent is not None:
            links.append(Link(parent, uid, _cost_label(task, overlay) if task is not None else None))
    return items, links


def _walk(graph: nx.DiGraph, collapse: bool) -> Iterator[tuple[int, int | None, str | None]]:
    todo: list[tuple[int, int | None, str | None]] = [(r, None, None) for r in reversed(roots(graph))]
    while todo:
        uid, parent, label = todo.pop()
        yield uid, parent, label
        attrs = graph.nodes[uid]
        if collapse and attrs["kind"] == "subtree":
            continue
        kids = children(graph, uid)
        tasks = task_ids(attrs)
        for i in range(len(kids) - 1, -1, -1):
            todo.append((kids[i], uid, tasks[i] if i < len(tasks) else None))
