"""Text helpers every style shares: DOT and Mermaid quoting, and the colours of an overlay's statuses."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from costbt_dsl.render.layout import Item


@dataclass(frozen=True)
class StyleRules:
    """How one style draws: DOT header lines and node attributes, Mermaid node text and classes.

    Attributes:
        dot_header: the ``graph``/``node``/``edge`` default lines of the digraph.
        dot_node: an item's DOT attribute list (inside the brackets, label included).
        mermaid_node: an item's Mermaid node text (``n1["…"]:::cls``).
        mermaid_classes: the ``classDef`` lines.
        mermaid_overlay: an item's overlay ``style`` properties (``fill:#…``), None when none.
        legend: the overlay's caption after ``tick N:``, saying what the colours mean.
        mermaid_link: the Mermaid link between a parent and a child (``---`` a line, ``-->`` an arrow).
    """

    dot_header: tuple[str, ...]
    dot_node: Callable[[Item], str]
    mermaid_node: Callable[[Item], str]
    mermaid_classes: tuple[str, ...]
    mermaid_overlay: Callable[[Item], str | None]
    legend: str
    mermaid_link: str = "---"


#: Fill (or border) colour of each status in an overlay; IDLE nodes keep their style's look.
STATUS_COLOURS: dict[str, str] = {
    "SUCCESS": "#7ccf7c",
    "FAILURE": "#ef7f7f",
    "RUNNING": "#ffd24d",
    "SKIPPED": "#c8c8c8",
}
#: The caption an overlay adds, after ``tick N:`` (styles that fill by status).
FILL_LEGEND = "fill green SUCCESS, yellow RUNNING, red FAILURE, grey SKIPPED, none IDLE; ×N: times ticked"
#: The caption of styles that draw the status as a border.
BORDER_LEGEND = "border green SUCCESS, yellow RUNNING, red FAILURE, grey SKIPPED, none IDLE; ×N: times ticked"


def dot_quote(text: str) -> str:
    """A DOT string literal (lines as ``\\n``)."""
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{escaped}"'


def html_escape(text: str) -> str:
    """Text for a DOT HTML-like label."""
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace('"', "&quot;")


def mermaid_escape(text: str) -> str:
    """Mermaid label text: quotes and markup characters as entities, lines as ``<br/>``."""
    escaped = text.replace("&", "#amp;").replace('"', "#quot;").replace("<", "#lt;").replace(">", "#gt;")
    return escaped.replace("\n", "<br/>")


def mermaid_quote(text: str) -> str:
    """A quoted Mermaid label."""
    return '"' + mermaid_escape(text) + '"'


def port_lines(item: Item) -> list[str]:
    """``port: value`` for each port the item carries (empty unless ports are drawn)."""
    return [f"{k}: {v}" for k, v in item.ports]


def overlay_lines(item: Item) -> list[str]:
    """The overlay's extra label line (``×N``), or none without an overlay."""
    return [] if item.visits is None else [f"×{item.visits}"]


def status_colour(item: Item) -> str | None:
    """The overlay colour of the item's status (None: no overlay, or IDLE)."""
    return STATUS_COLOURS.get(item.status) if item.status is not None else None


def mermaid_border(item: Item) -> str | None:
    """The overlay as a thick border of the status colour (styles whose fill shows the kind)."""
    colour = status_colour(item)
    return None if colour is None else f"stroke:{colour},stroke-width:4px"


def dot_border(item: Item) -> str:
    """DOT attributes drawing the overlay as a thick border of the status colour ('' when none)."""
    colour = status_colour(item)
    return "" if colour is None else f', color="{colour}", penwidth=4'
