"""Validation of a Document against a node catalogue: everything BT.CPP checks when it loads a tree.

>>> from costbt_dsl.frontends.xml import parse_xml_string
>>> from costbt_dsl.ir.catalogue import Catalogue
>>> doc, _ = parse_xml_string('<root BTCPP_format="4"><BehaviorTree ID="T"><Inverter/></BehaviorTree></root>')
>>> [d.code for d in validate(doc, Catalogue.builtin())]
['BT101']

Each module returns a list of diagnostics and looks at one concern: :mod:`.structure` (node types,
child counts), :mod:`.trees` (tree IDs, main tree), :mod:`.ports`, :mod:`.subtrees`, :mod:`.scripts`,
:mod:`.ros` (declared ROS leaves; with the ros2 backend installed, also against the interface types).
:func:`validate` runs them all; an unexpected exception inside one becomes an INT001 diagnostic, so
validation never raises.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass

from costbt_dsl.diagnostics import Diagnostic, error, sort_key
from costbt_dsl.frontends._construct import paused_gc
from costbt_dsl.ir.catalogue import Catalogue
from costbt_dsl.ir.document import Document
from costbt_dsl.validate._context import Context, make_context
from costbt_dsl.validate.costs import check_costs
from costbt_dsl.validate.ports import check_ports
from costbt_dsl.validate.ros import check_ros, check_ros_types
from costbt_dsl.validate.scripts import check_scripts
from costbt_dsl.validate.structure import check_structure
from costbt_dsl.validate.subtrees import check_subtrees
from costbt_dsl.validate.trees import check_tree_ids, resolve_main_tree
from costbt_dsl.validate.unknown import named_unknown_ids, permissive_specs

__all__ = ["Validation", "check_document", "named_unknown_ids", "permissive_specs", "resolve_main_tree", "validate"]

_CHECKS: tuple[Callable[[Context], list[Diagnostic]], ...] = (
    check_structure,
    check_tree_ids,
    check_ports,
    check_subtrees,
    check_scripts,
    check_costs,
    check_ros,
)


def _internal(doc: Document, where: str, exc: BaseException) -> Diagnostic:
    msg = f"internal error in {where} ({type(exc).__name__}: {exc}); please report it"
    return error("INT001", " ".join(msg.split()), doc.span)


@dataclass(frozen=True)
class Validation:
    """The result of :func:`check_document`.

    Attributes:
        diagnostics: every diagnostic, sorted by place (what :func:`validate` returns).
        catalogue: the catalogue the checks used: the given one, the document's node models and the
            permissive specs of accepted unknown IDs; None if it could not be computed.
    """

    diagnostics: list[Diagnostic]
    catalogue: Catalogue | None


def validate(
    doc: Document,
    catalogue: Catalogue,
    allow_unknown: bool = False,
    *,
    known_leaves: Collection[str] = (),
    interfaces: Sequence[str] = (),
) -> list[Diagnostic]:
    """Check ``doc`` (and its includes) against ``catalogue``.

    Args:
        doc: the top-level document.
        catalogue: the node types available (usually :meth:`Catalogue.builtin`); the document's own
            ``<TreeNodesModel>`` entries are added here.
        allow_unknown: accept node IDs without a model as permissive nodes (one warning per ID).
        known_leaves: IDs or instance names of leaves that need no model (a dry-run script's leaves):
            their unknown IDs are accepted without a diagnostic, whatever ``allow_unknown`` says.
        interfaces: folders of ROS interface packages, besides the document's own settings, for the
            checks of declared ROS leaves against their types (``--interfaces``).

    Returns:
        Every diagnostic, sorted by place, including those of :func:`resolve_main_tree`.
    """
    return check_document(doc, catalogue, allow_unknown, known_leaves=known_leaves, interfaces=interfaces).diagnostics


def check_document(
    doc: Document,
    catalogue: Catalogue,
    allow_unknown: bool = False,
    *,
    known_leaves: Collection[str] = (),
    interfaces: Sequence[str] = (),
) -> Validation:
    """:func:`validate`, also returning the catalogue the checks used (see :class:`Validation`)."""
    with paused_gc():
        return _check_document(doc, catalogue, allow_unknown, known_leaves, interfaces)


def _check_document(
    doc: Document,
    catalogue: Catalogue,
    allow_unknown: bool,
    known_leaves: Collection[str],
    interfaces: Sequence[str] = (),
) -> Validation:
    try:
        ctx = make_context(doc, catalogue, allow_unknown, known_leaves)
    except Exception as exc:  # noqa: BLE001 - validation must never raise
        return Validation([_internal(doc, "validation", exc)], None)
    out: list[Diagnostic] = []
    for check in _CHECKS:
        try:
            out.extend(check(ctx))
        except Exception as exc:  # noqa: BLE001 - validation must never raise
            out.append(_internal(doc, check.__name__, exc))
    try:
        out.extend(check_ros_types(doc, interfaces))
    except Exception as exc:  # noqa: BLE001 - validation must never raise
        out.append(_internal(doc, "check_ros_types", exc))
    try:
        out.extend(resolve_main_tree(doc)[1])
    except Exception as exc:  # noqa: BLE001 - validation must never raise
        out.append(_internal(doc, "resolve_main_tree", exc))
    return Validation(sorted(dict.fromkeys(out), key=sort_key), ctx.catalogue)
