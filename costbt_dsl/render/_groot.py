"""Groot2's look (``--style groot``): rounded boxes coloured by kind, the ID on top, the name below.

Groot2 draws every node as a rounded box whose colour says its kind, its registered ID in bold and
the instance name under it, and lists its ports in the box; SubTree calls show the tree they call.
The colours are close to Groot2's defaults (Groot2 is not open source: they are matched by eye).
An overlay draws the status as a thick border, as Groot2's monitor does, and adds the visit count.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from costbt_dsl.render._common import (
    BORDER_LEGEND,
    StyleRules,
    dot_border,
    html_escape,
    mermaid_border,
    mermaid_escape,
    overlay_lines,
    port_lines,
)
from costbt_dsl.render.layout import Item

#: Kind → fill colour.
KIND_COLOURS: dict[str, str] = {
    "action": "#f7c6c1",
    "condition": "#c3e6bf",
    "control": "#b9d3ef",
    "decorator": "#dcc9ee",
    "subtree": "#f2e2b6",
}

DOT_HEADER: tuple[str, ...] = (
    '  graph [ordering=out, rankdir=TB, nodesep=0.3, ranksep=0.45, splines=line, fontname="DejaVu Sans"];',
    '  node [shape=box, style="rounded,filled", color="#555555", fontname="DejaVu Sans", fontsize=11, '
    'margin="0.12,0.06"];',
    '  edge [fontname="DejaVu Sans", fontsize=10, color="#666666", arrowhead=none, tailport=s, headport=n];',
)

MERMAID_CLASSES: tuple[str, ...] = tuple(
    f"  classDef {kind} fill:{colour},stroke:#555,color:#111;" for kind, colour in KIND_COLOURS.items()
) + ("  classDef collapsed stroke-dasharray:4 2;",)


def title_and_name(item: Item) -> tuple[str, str | None]:
    """The bold title (the ID, or the called tree for a SubTree) and the name line when it differs."""
    title = (item.subtree or item.type) if item.kind == "subtree" else item.type
    return title, None if item.name == title else item.name


@dataclass(frozen=True, slots=True)
class LabelMarkup:
    """How one target language marks up the lines of a Groot box (each template has one ``{}``).

    Attributes:
        escape: makes a line of text safe inside the label.
        title: the bold ID (or called tree).
        port: one ``port: value`` line, small.
        overlay: the visit count, in italics.
        line_break: what separates the lines.
    """

    escape: Callable[[str], str]
    title: str
    port: str
    overlay: str
    line_break: str


DOT_MARKUP = LabelMarkup(html_escape, "<B>{}</B>", '<FONT POINT-SIZE="9">{}</FONT>', "<I>{}</I>", "<BR/>")
MERMAID_MARKUP = LabelMarkup(mermaid_escape, "<b>{}</b>", "<small>{}</small>", "<i>{}</i>", "<br/>")


def box_label(item: Item, markup: LabelMarkup) -> str:
    """The box's lines: the bold title, the name when it differs, the ports small, the visit count."""
    title, name = title_and_name(item)
    esc = markup.escape
    parts = [markup.title.format(esc(title))]
    if name is not None:
        parts.append(esc(name))
    parts += [markup.port.format(esc(line)) for line in port_lines(item)]
    parts += [markup.overlay.format(esc(line)) for line in overlay_lines(item)]
    return markup.line_break.join(parts)


def dot_node(item: Item) -> str:
    """The DOT attribute list of an item: an HTML-like label and the kind's fill."""
    attrs = f'label=<{box_label(item, DOT_MARKUP)}>, fillcolor="{KIND_COLOURS.get(item.kind, "#eeeeee")}"'
    if item.collapsed:
        attrs += ', style="rounded,filled,dashed"'
    return attrs + dot_border(item)


def mermaid_node(item: Item) -> str:
    """The Mermaid node text of an item: a rounded box with the bold ID, the name and the ports."""
    cls = item.kind + (",collapsed" if item.collapsed else "")
    return f'n{item.uid}("{box_label(item, MERMAID_MARKUP)}"):::{cls}'


RULES = StyleRules(DOT_HEADER, dot_node, mermaid_node, MERMAID_CLASSES, mermaid_border, BORDER_LEGEND)
