"""DOT text for tree graphs, and SVG/PNG/PDF through graphviz's ``dot`` program.

The DOT text is written directly (stable ids ``n<uid>``, nodes and edges in pre-order) so that it is
deterministic and golden tests and git diffs work; ``ordering=out`` keeps children left to right.
Writing it is linear in the number of nodes (a 10,000-node tree takes well under a second).

>>> from costbt_dsl.loader import load  # doctest: +SKIP
>>> text = to_dot(graph, style=Style.groot, ports=True)  # doctest: +SKIP
>>> render_dot(text, "svg", "tree.svg")  # doctest: +SKIP
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path
from typing import TYPE_CHECKING

import networkx as nx

from costbt_dsl.render._common import dot_quote
from costbt_dsl.render.layout import Style, layout
from costbt_dsl.render.styles import rules

if TYPE_CHECKING:
    from costbt_dsl.render.overlay import Overlay

__all__ = ["FORMATS", "RenderError", "render_dot", "to_dot"]

#: Formats :func:`render_dot` asks ``dot`` for.
FORMATS = ("svg", "png", "pdf")


class RenderError(Exception):
    """A diagram could not be rendered (``dot`` missing or failing); the message is one line."""


def to_dot(
    graph: nx.DiGraph,
    *,
    collapse: bool = False,
    style: Style = Style.textbook,
    ports: bool = False,
    overlay: Overlay | None = None,
) -> str:
    """The DOT text of a tree graph in the given style.

    Args:
        graph: a tree graph from :func:`costbt_dsl.compile.graph.build_graph`.
        collapse: draw SubTree calls as single nodes.
        style: the notation.
        ports: list each node's ports in its label.
        overlay: statuses, visit counts and costs at one tick of a trace (a caption says which).

    Returns:
        A ``digraph`` ending with a newline.
    """
    look = rules(style)
    items, links = layout(graph, collapse, ports=ports, overlay=overlay)
    name = str(graph.graph.get("main_tree") or "tree")
    lines = [f"digraph {dot_quote(name)} {{", *look.dot_header]
    if overlay is not None:
        caption = f"tick {overlay.tick}: {look.legend}"
        lines.append(f"  graph [label={dot_quote(caption)}, labelloc=b, fontsize=10];")
    lines += [f"  n{item.uid} [{look.dot_node(item)}];" for item in items]
    for link in links:
        label = f" [label={dot_quote(link.label)}]" if link.label else ""
        lines.append(f"  n{link.parent} -> n{link.child}{label};")
    lines.append("}")
    return "\n".join(lines) + "\n"


def render_dot(dot_text: str, fmt: str, out: str | Path, *, timeout: float = 120.0) -> None:
    """Render DOT text to ``out`` with graphviz's ``dot -T<fmt>``.

    Args:
        dot_text: the DOT source.
        fmt: one of :data:`FORMATS`.
        out: the file to write.
        timeout: seconds before ``dot`` is stopped.

    Raises:
        RenderError: ``dot`` is not installed, fails or takes too long.
    """
    if fmt not in FORMATS:
        raise RenderError(f"cannot render '{fmt}': choose one of {', '.join(FORMATS)}")
    exe = shutil.which("dot")
    if exe is None:
        raise RenderError(
            f"rendering {fmt} needs graphviz's `dot` program, which is not installed "
            "(apt-get install graphviz, or `make system`); DOT and Mermaid text need nothing"
        )
    try:
        proc = subprocess.run(
            [exe, f"-T{fmt}", "-o", str(out)],
            input=dot_text.encode("utf-8"),
            capture_output=True,
            timeout=timeout,
            check=False,
        )
    except subprocess.TimeoutExpired:
        raise RenderError(f"`dot -T{fmt}` took longer than {timeout:g} s") from None
    except OSError as exc:
        raise RenderError(f"`dot` could not be run: {exc}") from None
    if proc.returncode != 0:
        reason = proc.stderr.decode("utf-8", "replace").strip().splitlines()
        raise RenderError(f"`dot -T{fmt}` failed: {reason[0] if reason else f'exit {proc.returncode}'}")
