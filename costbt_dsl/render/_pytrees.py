"""py_trees' look (``--style pytrees``): the shapes and colours of ``py_trees.display.dot_tree``.

py_trees draws a selector as a cyan octagon, a sequence as an orange box, a parallel as a gold
parallelogram, a decorator as a ghost-white ellipse and any other behaviour as a grey ellipse,
labelled with the node's name in 9-point Times, and marks composites with memory with Ⓜ; a
collapsed subtree is drawn as its "black box" (dark grey, white text). An overlay uses py_trees'
own status marks and colours: ``name [✓]`` and a green border for SUCCESS, ✕ and red for FAILURE,
``*`` and blue for RUNNING, ``-`` and dark goldenrod for SKIPPED. BehaviorTree.CPP's nodes map
onto these by role: the Sequence family (SequenceCosts included) are sequences, the Fallback family
and the other controls that choose one child (Switch, IfThenElse, WhileDoElse) selectors, Parallel
and ParallelAll parallels, decorators and expanded SubTree calls decorators, leaves behaviours. The
composites with memory are those that resume a RUNNING child (Sequence, SequenceWithMemory,
AsyncSequence, Fallback, AsyncFallback). An overlay draws the status as a thick border.
"""

from __future__ import annotations

from costbt_dsl.render._common import (
    StyleRules,
    dot_quote,
    mermaid_quote,
    overlay_lines,
    port_lines,
)
from costbt_dsl.render.layout import Item

SEQUENCES = frozenset({"Sequence", "SequenceWithMemory", "ReactiveSequence", "AsyncSequence", "SequenceCosts"})
PARALLELS = frozenset({"Parallel", "ParallelAll"})
WITH_MEMORY = frozenset({"Sequence", "SequenceWithMemory", "AsyncSequence", "Fallback", "AsyncFallback"})
MEMORY_MARK = "Ⓜ"
#: Status → (py_trees' colour, py_trees' mark).
STATUS_MARKS: dict[str, tuple[str, str]] = {
    "SUCCESS": ("green", "✓"),
    "FAILURE": ("red", "✕"),
    "RUNNING": ("blue", "*"),
    "SKIPPED": ("darkgoldenrod", "-"),
}
LEGEND = "[✓] green SUCCESS, [*] blue RUNNING, [✕] red FAILURE, [-] SKIPPED, unmarked IDLE; ×N: times ticked"

#: Role → (DOT shape, fill colour, font colour, Mermaid brackets).
ROLES: dict[str, tuple[str, str, str, tuple[str, str]]] = {
    "sequence": ("box", "orange", "black", ("[", "]")),
    "selector": ("octagon", "cyan", "black", ("{{", "}}")),
    "parallel": ("parallelogram", "gold", "black", ("[/", "/]")),
    "decorator": ("ellipse", "ghostwhite", "black", ("([", "])")),
    "behaviour": ("ellipse", "gray", "black", ("([", "])")),
    "blackbox": ("ellipse", "gray20", "white", ("([", "])")),
}

DOT_HEADER: tuple[str, ...] = (
    '  graph [ordering=out, fontname="times-roman"];',
    '  node [fontname="times-roman", fontsize=9, style=filled];',
    '  edge [fontname="times-roman", fontsize=9];',
)

_MERMAID_COLOURS = {"gray20": "#333333", "gray": "#bebebe", "ghostwhite": "#f8f8ff"}
MERMAID_CLASSES: tuple[str, ...] = tuple(
    f"  classDef {role} fill:{_MERMAID_COLOURS.get(fill, fill)},stroke:#333,color:{font};"
    for role, (_, fill, font, _) in ROLES.items()
)


def role(item: Item) -> str:
    """The py_trees role an item is drawn as."""
    if item.kind == "control":
        if item.type in SEQUENCES:
            return "sequence"
        return "parallel" if item.type in PARALLELS else "selector"
    if item.kind == "subtree":
        return "blackbox" if item.collapsed else "decorator"
    return "decorator" if item.kind == "decorator" else "behaviour"


def label(item: Item) -> str:
    """The name (Ⓜ-prefixed for composites with memory), the called tree, ports and the overlay."""
    first = f"{MEMORY_MARK} {item.name}" if item.type in WITH_MEMORY else item.name
    mark = STATUS_MARKS.get(item.status or "")
    if mark is not None:
        first += f" [{mark[1]}]"
    lines = [first]
    if item.kind == "subtree" and item.subtree and item.subtree != item.name:
        lines.append(f"({item.subtree})")
    return "\n".join(lines + port_lines(item) + overlay_lines(item))


def dot_node(item: Item) -> str:
    """The DOT attribute list of an item."""
    shape, fill, font, _ = ROLES[role(item)]
    attrs = f"label={dot_quote(label(item))}, shape={shape}, fillcolor={fill}, fontcolor={font}"
    mark = STATUS_MARKS.get(item.status or "")
    return attrs + (f", color={mark[0]}, penwidth=4" if mark is not None else "")


def mermaid_node(item: Item) -> str:
    """The Mermaid node text of an item (octagons become hexagons, Mermaid has no octagon)."""
    r = role(item)
    open_, close = ROLES[r][3]
    return f"n{item.uid}{open_}{mermaid_quote(label(item))}{close}:::{r}"


def mermaid_overlay(item: Item) -> str | None:
    """The status as a thick border in py_trees' colour."""
    mark = STATUS_MARKS.get(item.status or "")
    return None if mark is None else f"stroke:{mark[0]},stroke-width:4px"


RULES = StyleRules(DOT_HEADER, dot_node, mermaid_node, MERMAID_CLASSES, mermaid_overlay, LEGEND, "-->")
