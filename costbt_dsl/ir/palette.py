"""The node catalogue written as BT.CPP's ``<TreeNodesModel>`` (a Groot2 palette) and as JSON.

It also says which entries costbt adds to the ``<TreeNodesModel>`` of every XML document it writes
(:func:`generated_models`): its own node types the document uses (``SequenceCosts``,
``FallbackCosts``, ``KeepRunningUntilSuccess``) and the document's declared ROS leaves, so that
BT.CPP and Groot2 see declared nodes; and how a reader recognises them again
(:func:`strip_generated_models`), so that reading back a file costbt wrote gives the document it was
written from.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace

from lxml import etree

from costbt_dsl.diagnostics import SourceSpan
from costbt_dsl.ir.catalogue import (
    BUILTIN_SPECS,
    COSTBT_SPECS,
    Catalogue,
    NodeSpec,
    PortSpec,
    spec_from_ros_leaf,
)
from costbt_dsl.ir.document import Document, NodeModel, PortModel, subtree_nodes

_TAGS = {
    "action": "Action",
    "condition": "Condition",
    "control": "Control",
    "decorator": "Decorator",
    "subtree": "SubTree",
}
_CPP = {
    "int": "int",
    "unsigned": "unsigned int",
    "double": "double",
    "bool": "bool",
    "string": "std::string",
    "NodeStatus": "BT::NodeStatus",
    "any": "BT::AnyTypeAllowed",
}


def palette_xml(specs: Iterable[NodeSpec]) -> str:
    """``<root BTCPP_format="4"><TreeNodesModel>…`` with one entry per spec, sorted by ID."""
    root = etree.Element("root", BTCPP_format="4")
    model = etree.SubElement(root, "TreeNodesModel")
    for spec in sorted(specs, key=lambda s: s.id):
        el = etree.SubElement(model, _TAGS[spec.kind], ID=spec.id)
        for p in spec.ports:
            attrs = {"name": p.name, "type": cpp_type_of(p)}
            if p.default is not None:
                attrs["default"] = p.default
            port = etree.SubElement(el, f"{p.direction}_port", attrs)
            if p.doc:
                port.text = p.doc
        if spec.metadata:
            fields = etree.SubElement(el, "MetadataFields")
            for k, v in spec.metadata:
                etree.SubElement(fields, "Metadata", {k: v})
    etree.indent(root, space="    ")
    return etree.tostring(root, encoding="unicode") + "\n"


def spec_json(spec: NodeSpec) -> dict[str, object]:
    """A JSON-ready description of one node type."""
    return {
        "id": spec.id,
        "kind": spec.kind,
        "origin": spec.origin,
        "min_children": spec.min_children,
        "max_children": spec.max_children,
        "doc": spec.doc,
        "ports": [
            {"name": p.name, "direction": p.direction, "type": p.type, "default": p.default, "doc": p.doc}
            for p in spec.ports
        ],
    }


def catalogue_json(catalogue: Catalogue) -> list[dict[str, object]]:
    """Every spec of the catalogue, sorted by ID."""
    return [spec_json(catalogue[k]) for k in sorted(catalogue)]


# -- the models costbt declares in the XML it writes ---------------------------------------------

#: Where generated model entries come from (they are not in any file).
_GENERATED = SourceSpan("<costbt>", 1, 1)


def cpp_type_of(port: PortSpec) -> str:
    """The C++ type name a model entry gives ``port`` (its own, or BT.CPP's name for its canonical type)."""
    return port.cpp_type or _CPP.get(port.type, "BT::AnyTypeAllowed")


def model_of_spec(spec: NodeSpec) -> NodeModel:
    """``spec`` as a ``<TreeNodesModel>`` entry, in BT.CPP's model syntax (ports with type, default, text)."""
    ports = tuple(PortModel(p.name, p.direction, cpp_type_of(p), p.default, p.doc, _GENERATED) for p in spec.ports)
    return NodeModel(spec.kind, spec.id, ports, _GENERATED)


def costbt_ids() -> frozenset[str]:
    """IDs of costbt's own node types: catalogue entries that are not BT.CPP 4.10 built-ins."""
    return _COSTBT_IDS


def generated_models(doc: Document, used: Iterable[str]) -> list[NodeModel]:
    """The entries costbt adds to ``doc``'s ``<TreeNodesModel>`` when it writes it as XML, sorted by ID.

    One per costbt node type in ``used`` (the IDs ``doc``'s own trees use) and one per ROS leaf the
    document declares (the first declaration of an ID). Never a built-in, never an ID the document
    already has a model for (the user's entry wins), never twice.
    """
    taken = {m.id for m in doc.models}
    out: dict[str, NodeModel] = {}
    for node_id in used:
        if node_id in _COSTBT_IDS and node_id not in taken:
            out[node_id] = _COSTBT_MODELS[node_id]
    for leaf in doc.ros_leaves:
        if leaf.id in _BUILTIN_IDS or leaf.id in _COSTBT_IDS or leaf.id in taken or leaf.id in out:
            continue
        out[leaf.id] = model_of_spec(spec_from_ros_leaf(leaf))
    return [out[k] for k in sorted(out)]


def costbt_ids_used(doc: Document) -> set[str]:
    """The costbt node types (:func:`costbt_ids`) that ``doc``'s own trees use (not its includes')."""
    used: set[str] = set()
    for tree in doc.trees:
        if tree.root is not None:
            used.update(n.id for n in subtree_nodes(tree.root)[0] if n.id in _COSTBT_IDS)
    return used


def _model_key(model: NodeModel) -> tuple[object, ...]:
    ports = sorted(
        (p.name, p.direction, p.type or "", p.default is None, p.default or "", p.description) for p in model.ports
    )
    extra = (model.editable, model.metadata, tuple((a.name, a.value) for a in model.attributes), model.comments_before)
    return (model.kind, model.id, tuple(ports), extra)


def strip_generated_models(doc: Document) -> Document:
    """``doc`` without the ``<TreeNodesModel>`` entries costbt generated when it wrote it (:func:`generated_models`).

    An entry is generated when it says exactly what costbt would write for its ID (port order aside):
    reading back a file costbt wrote gives the document it was written from, and an entry the user
    changed (in Groot2, say) is the user's and is kept. When every entry of the element was generated
    and no comment precedes it, the document reads as one without the element. Documents without
    such an entry are returned as they are (a set look-up per model).
    """
    if not doc.models:
        return doc
    leaf_ids = {leaf.id for leaf in doc.ros_leaves}
    candidates = [m for m in doc.models if m.id in _COSTBT_IDS or m.id in leaf_ids]
    if not candidates:
        return doc
    used = costbt_ids_used(doc) if any(m.id in _COSTBT_IDS for m in candidates) else set()
    bare = replace(doc, models=())
    expected = {m.id: _model_key(m) for m in generated_models(bare, used)}
    kept = tuple(m for m in doc.models if expected.get(m.id) != _model_key(m))
    if len(kept) == len(doc.models):
        return doc
    return replace(doc, models=kept, has_models_element=bool(kept or doc.comments_before_models))


_BUILTIN_IDS: frozenset[str] = frozenset(s.id for s in BUILTIN_SPECS)
_COSTBT_IDS: frozenset[str] = frozenset(s.id for s in COSTBT_SPECS if s.id not in _BUILTIN_IDS)
_COSTBT_MODELS: dict[str, NodeModel] = {s.id: model_of_spec(s) for s in COSTBT_SPECS if s.id in _COSTBT_IDS}
