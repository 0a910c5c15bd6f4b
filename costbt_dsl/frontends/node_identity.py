"""A node's type from how it is written, the same in YAML and the DSL: its key, or the ``ID`` of an explicit tag.

``Sequence``/``MyAction`` name their own type (compact form); ``Action``, ``Condition``, ``Control``,
``Decorator`` and ``SubTree`` take it from an ``ID`` (explicit form), and a ``SubTree``'s ``ID`` is the
tree it calls. What goes wrong (an explicit tag without ``ID``, an ``ID`` on a compact node) is reported
by the front end, in its own words and code, through the two callbacks.
"""

from __future__ import annotations

from collections.abc import Callable

from costbt_dsl.ir.document import EXPLICIT_TAGS, Attribute

__all__ = ["is_explicit_element", "node_identity"]


def node_identity(
    key: str,
    id_attr: Attribute | None,
    missing_id: Callable[[], None],
    unexpected_id: Callable[[Attribute], None],
) -> tuple[str, str | None]:
    """The node ID and the called tree's ID (SubTree only) of a node written as ``key`` with ``id_attr``.

    Args:
        key: what the node is written as (``Sequence``, ``Action``, ``SubTree`` …).
        id_attr: its ``ID`` attribute, if written.
        missing_id: called when an explicit tag has no ``ID`` (the node ID is then empty).
        unexpected_id: called with the ``ID`` of a compact node (which is then ignored).
    """
    if key not in EXPLICIT_TAGS:
        if id_attr is not None:
            unexpected_id(id_attr)
        return key, None
    if id_attr is None:
        missing_id()
    if key == "SubTree":
        return "SubTree", id_attr.value if id_attr is not None else None
    return (id_attr.value if id_attr is not None else ""), None


def is_explicit_element(element: str) -> bool:
    """Whether the XML element ``element`` is written in explicit form (``SubTreePlus``, v3's, included)."""
    return element in EXPLICIT_TAGS or element == "SubTreePlus"
