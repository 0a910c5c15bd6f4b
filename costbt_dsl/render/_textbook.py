"""The textbook notation of the paper's figures (``--style textbook``).

Control nodes are small squares holding a symbol (→ sequence, ? fallback, ⇒ parallel, →$
SequenceCosts, R? reactive fallback, R→ reactive sequence), decorators are diamonds with their
name (↻ for KeepRunningUntilSuccess), conditions are ellipses, actions boxes and SubTree calls
folders. Children are drawn left to right in order. An overlay fills each node with its status
colour and adds its visit count.
"""

from __future__ import annotations

from costbt_dsl.render._common import (
    FILL_LEGEND,
    StyleRules,
    dot_quote,
    html_escape,
    mermaid_quote,
    overlay_lines,
    port_lines,
    status_colour,
)
from costbt_dsl.render.layout import Item

#: Control node IDs → the symbol drawn in their square.
CONTROL_SYMBOLS: dict[str, str] = {
    "Sequence": "→",
    "SequenceWithMemory": "→*",
    "ReactiveSequence": "R→",
    "AsyncSequence": "→",
    "Fallback": "?",
    "ReactiveFallback": "R?",
    "AsyncFallback": "?",
    "Parallel": "⇒",
    "ParallelAll": "⇒",
    "SequenceCosts": "→$",
    "FallbackCosts": "?$",
}

#: Decorator IDs drawn with a symbol instead of their name.
DECORATOR_SYMBOLS: dict[str, str] = {
    "KeepRunningUntilSuccess": "↻",
}

_SYMBOLS = frozenset(DECORATOR_SYMBOLS.values())

#: Shape → DOT node attributes.
_DOT_SHAPES: dict[str, str] = {
    "control": 'shape=square, width=0.45, fixedsize=false, margin="0.02,0.02", fontsize=16',
    "other-control": 'shape=box, margin="0.08,0.04"',
    "decorator": 'shape=diamond, margin="0.02,0.02"',
    "condition": "shape=ellipse",
    "action": "shape=box",
    "subtree": "shape=folder",
}

#: Shape → Mermaid brackets (conditions as stadiums, Mermaid's nearest to an ellipse).
_MERMAID_SHAPES: dict[str, tuple[str, str]] = {
    "control": ("[", "]"),
    "other-control": ("[", "]"),
    "decorator": ("{", "}"),
    "condition": ("([", "])"),
    "action": ("[", "]"),
    "subtree": ("[[", "]]"),
}

DOT_HEADER: tuple[str, ...] = (
    '  graph [ordering=out, rankdir=TB, nodesep=0.25, ranksep=0.4, splines=line, fontname="DejaVu Sans"];',
    '  node [fontname="DejaVu Sans", fontsize=12, height=0.35];',
    '  edge [fontname="DejaVu Sans", fontsize=10, arrowhead=none, tailport=s, headport=n];',
)

MERMAID_CLASSES: tuple[str, ...] = (
    "  classDef control fill:#f4f4f4,stroke:#333,font-size:18px;",
    "  classDef collapsed stroke-dasharray:4 2;",
)


def shape_and_label(item: Item) -> tuple[str, str]:
    """The item's textbook shape name and its label (symbol or name, and a second line when useful)."""
    if item.kind == "control":
        symbol = CONTROL_SYMBOLS.get(item.type)
        if symbol is None:
            return "other-control", item.name if item.name == item.type else f"{item.name}\n{item.type}"
        return "control", symbol
    if item.kind == "decorator":
        symbol = DECORATOR_SYMBOLS.get(item.type)
        text = symbol if symbol is not None else item.type
        return "decorator", text if item.name == item.type else f"{text}\n{item.name}"
    if item.kind == "subtree":
        tree = item.subtree or item.type
        return "subtree", tree if item.name == tree else f"{item.name}\n{tree}"
    return ("condition" if item.kind == "condition" else "action"), item.name


def _label(item: Item) -> tuple[str, str]:
    shape, text = shape_and_label(item)
    return shape, "\n".join([text, *port_lines(item), *overlay_lines(item)])


def _dot_label(item: Item) -> tuple[str, str]:
    """The shape and the DOT label: plain text, or HTML-like when ports or an overlay add small lines."""
    shape, text = shape_and_label(item)
    extra = [*port_lines(item), *overlay_lines(item)]
    if not extra:
        return shape, dot_quote(text)
    big = shape == "control" or text in _SYMBOLS
    head = "<BR/>".join(html_escape(t) for t in text.split("\n"))
    if big:
        head = f'<FONT POINT-SIZE="16">{head}</FONT>'
    small = "".join(f'<BR/><FONT POINT-SIZE="10">{html_escape(line)}</FONT>' for line in extra)
    return ("other-control" if shape == "control" else shape), f"<{head}{small}>"


def dot_node(item: Item) -> str:
    """The DOT attribute list of an item (inside the brackets).

    A control's square holds only its symbol; with ports or an overlay it becomes a box holding the
    symbol large and the extra lines small (a square would grow to the width of the longest line).
    """
    shape, label = _dot_label(item)
    attrs = _DOT_SHAPES[shape]
    if shape == "decorator" and shape_and_label(item)[1] in _SYMBOLS and not label.startswith("<"):
        attrs += ", fontsize=16"
    if item.collapsed:
        attrs += ", peripheries=2"
    colour = status_colour(item)
    if colour is not None:
        attrs += f', style=filled, fillcolor="{colour}"'
    return f"label={label}, {attrs}"


def mermaid_node(item: Item) -> str:
    """The Mermaid node text of an item (``n1["→"]:::control``)."""
    shape, label = _label(item)
    open_, close = _MERMAID_SHAPES[shape]
    line = f"n{item.uid}{open_}{mermaid_quote(label)}{close}"
    if shape == "control":
        line += ":::control"
    elif item.collapsed:
        line += ":::collapsed"
    return line


def mermaid_fill(item: Item) -> str | None:
    """The overlay fill for a Mermaid ``style`` line (textbook nodes are filled by status)."""
    colour = status_colour(item)
    return None if colour is None else f"fill:{colour}"


RULES = StyleRules(DOT_HEADER, dot_node, mermaid_node, MERMAID_CLASSES, mermaid_fill, FILL_LEGEND)
