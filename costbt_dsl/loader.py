"""One call from a path to a checked document: read it, validate it, pick the main tree.

>>> loaded = load("trees/cell.xml")  # doctest: +SKIP
>>> loaded.ok, loaded.main_tree
(True, 'MainTree')
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass

from costbt_dsl.diagnostics import Diagnostic, has_errors, sort_key
from costbt_dsl.frontends import load_document
from costbt_dsl.frontends._construct import paused_gc
from costbt_dsl.ir.catalogue import Catalogue
from costbt_dsl.ir.document import Document
from costbt_dsl.validate import check_document, named_unknown_ids, permissive_specs, resolve_main_tree

__all__ = ["Loaded", "load", "load_checked"]

#: Files with this suffix are graph files written by ``costbt compile`` (``NAME.graph.json``).
GRAPH_SUFFIX = ".json"


@dataclass(frozen=True)
class Loaded:
    """The result of :func:`load`.

    Attributes:
        document: the document, or None when the file could not be read.
        catalogue: built-ins, the document's node models and (with ``allow_unknown``) a permissive spec
            for every unknown node ID: everything later stages need to build the tree.
        main_tree: the ID of the tree that runs, or None.
        diagnostics: front-end and validation diagnostics, sorted by place.
        ok: True when there is no error.
    """

    document: Document | None
    catalogue: Catalogue
    main_tree: str | None
    diagnostics: list[Diagnostic]
    ok: bool


def load(
    path: str,
    allow_unknown: bool = False,
    known_leaves: Collection[str] | None = None,
    warn_unknown: bool | None = None,
    catalogue: Catalogue | None = None,
    interfaces: Sequence[str] = (),
) -> Loaded:
    """Read ``path`` (any supported syntax, includes followed, or a ``.graph.json``) and validate it.

    A ``.json`` file is a graph file written by ``costbt compile``: its embedded document is
    validated like a source (:func:`costbt_dsl.compile.graph_load.load_graph`), so a run of it is
    a run of the source it was compiled from.

    Args:
        path: the file.
        allow_unknown: accept node IDs without a model, as ``--allow-unknown`` does (a warning per ID).
        known_leaves: IDs or instance names of leaves that need no model (the leaves a dry-run script
            scripts); their IDs are accepted silently.
        warn_unknown: with ``known_leaves``, whether the *other* unknown IDs are accepted with a warning
            (True) or stay errors (False); default: ``allow_unknown``. ``costbt run`` passes
            ``allow_unknown=True`` when a script names leaves and ``warn_unknown=--allow-unknown``.
        catalogue: the node types to check against (default: the built-ins); a
            :class:`~costbt_dsl.Factory` passes the built-ins plus the types registered in Python.
        interfaces: extra folders of ROS interface packages for the checks of declared ROS leaves
            (``--interfaces``).

    Returns:
        A :class:`Loaded`; it never raises for a user's mistake.
    """
    if path.lower().endswith(GRAPH_SUFFIX):
        from costbt_dsl.compile.graph_load import load_graph

        with paused_gc():
            return load_graph(path, allow_unknown, known_leaves, warn_unknown, catalogue)
    with paused_gc():
        document, diagnostics = load_document(path)
        if document is None:
            ordered = sorted(dict.fromkeys(diagnostics), key=sort_key)
            return Loaded(None, catalogue or Catalogue.builtin(), None, ordered, not has_errors(ordered))
        return load_checked(document, diagnostics, allow_unknown, known_leaves, warn_unknown, catalogue, interfaces)


def load_checked(
    document: Document,
    diagnostics: list[Diagnostic],
    allow_unknown: bool = False,
    known_leaves: Collection[str] | None = None,
    warn_unknown: bool | None = None,
    catalogue: Catalogue | None = None,
    interfaces: Sequence[str] = (),
) -> Loaded:
    """Validate a document read already (``diagnostics``: what reading it reported); see :func:`load`."""
    builtin = catalogue if catalogue is not None else Catalogue.builtin()
    accept_others = allow_unknown and (warn_unknown if warn_unknown is not None else True)
    named = frozenset(known_leaves or ())
    validation = check_document(document, builtin, accept_others, known_leaves=named, interfaces=interfaces)
    diagnostics = diagnostics + validation.diagnostics
    if validation.catalogue is not None:  # the same catalogue as below, already computed
        catalogue = validation.catalogue
    else:
        catalogue = builtin.with_models(document.model_list())
        silent = named_unknown_ids(document, catalogue, named) if named else set()
        if accept_others or silent:
            catalogue = catalogue.with_specs(permissive_specs(document, catalogue, None if accept_others else silent))
    try:
        main_tree, _ = resolve_main_tree(document)
    except Exception:  # noqa: BLE001 - validate() has reported it already
        main_tree = None
    ordered = sorted(dict.fromkeys(diagnostics), key=sort_key)
    return Loaded(document, catalogue, main_tree, ordered, not has_errors(ordered))
