"""The XSD of BehaviorTree.CPP v4 XML, generated from the node catalogue (plus a document's models).

Layout of the generated schema (XSD 1.0, which libxml2 and so lxml implement):

* ``<root>`` holds ``<BehaviorTree>``, ``<TreeNodesModel>`` and ``<include>`` in any order, and any
  element of another namespace. That wildcard is ``processContents="lax"``: an element whose
  declaration is known is validated, others are accepted. The costbt extension elements are declared
  in their own schema (:mod:`costbt_dsl.schema.xsd_costbt`, imported from :data:`COSTBT_XSD_FILE`
  beside this one), so ``<costbt:Task>`` and friends are checked strictly while a foreign extension
  passes; a misspelt ``<costbt:…>`` element passes too, and ``costbt validate`` reports it (TASK002).
* Every node type of the catalogue is a global element: its ports as attributes, as many children as
  it takes. A port of type int, unsigned, double, bool or NodeStatus takes a ``{reference}`` or a
  literal BT.CPP converts at load time (as ``costbt validate`` checks, PORT203). Children are
  ``xs:any namespace="##local" processContents="lax"``, so a known node type anywhere in a tree is
  checked against its declaration, while a node type without a model (which BT.CPP accepts when it
  is registered in C++) is accepted with any attributes and the known nodes below it are still checked.
* The explicit forms (``<Action ID="…">`` …, ``<SubTree ID="…">``) take any attributes: XSD 1.0 cannot
  select a type by the value of ``ID``.

Every element may hold text (``mixed``): BT.CPP ignores it and ``costbt validate`` warns (XML011).
Two limits of XSD 1.0 remain: any global element validates as a document element (``<Sequence>``
alone passes, while ``costbt validate`` says XML006), and attribute names cannot be matched by a
pattern, so of the ``_``-prefixed editor attributes only :data:`EDITOR_ATTRIBUTES` are declared on
built-in nodes.
"""

from __future__ import annotations

import re

from lxml import etree

from costbt_dsl.frontends.xml_costbt import COSTBT_NS
from costbt_dsl.ir.catalogue import Catalogue, NodeSpec
from costbt_dsl.ir.document import AUTOREMAP, Document
from costbt_dsl.schema.sources import (
    INSTANCE_NAME_DOC,
    LITERAL_PATTERNS,
    REFERENCE_PATTERN,
    SCRIPT_DOCS,
    declared_ports,
    document_catalogue,
    node_specs,
    port_doc,
)
from costbt_dsl.schema.xsd_costbt import COSTBT_XSD_FILE, costbt_xsd, document, schema_element, xs

__all__ = [
    "BTCPP_XSD_FILE",
    "COSTBT_XSD_FILE",
    "EDITOR_ATTRIBUTES",
    "btcpp_xsd",
    "document_xsd",
    "render_xsd",
    "xml_schema",
]

#: The BT.CPP schema's file name (the generic one is committed under ``schemas/``).
BTCPP_XSD_FILE = "btcpp-v4.xsd"
#: Editor attributes (Groot2, MoveIt Pro) declared on every built-in node: ignored when the tree runs.
EDITOR_ATTRIBUTES: tuple[str, ...] = ("_collapsed", "_description", "_fullpath", "_uid")

_NCNAME = re.compile(r"[A-Za-z_][A-Za-z0-9._\-]*\Z")
_CHILD_ANY = {"namespace": "##local", "processContents": "lax"}


def _is_ncname(name: str) -> bool:
    """Whether ``name`` can be an element or attribute name (ASCII NCNames; others are left out)."""
    return _NCNAME.match(name) is not None


def _children(ct: etree._Element, lo: int, hi: int | None) -> None:
    if hi == 0:
        return
    seq = xs(ct, "sequence")
    xs(seq, "any", minOccurs=str(lo), maxOccurs="unbounded" if hi is None else str(hi), **_CHILD_ANY)


def _attribute(parent: etree._Element, name: str, doc: str, required: bool = False, type_: str = "xs:string") -> None:
    a = xs(parent, "attribute", name=name, type_=type_, **({"use": "required"} if required else {}))
    document(a, doc)


def _port_types(schema: etree._Element) -> None:
    """One simple type per converted port type: a raw ``{reference}`` or a literal that converts."""
    for port_type, literal in LITERAL_PATTERNS.items():
        st = xs(schema, "simpleType", name=f"{port_type}Port")
        document(st, f"a {{blackboard}} reference or a {port_type} literal")
        r = xs(st, "restriction", base="xs:string")
        xs(r, "pattern", value=REFERENCE_PATTERN)
        xs(r, "pattern", value=literal)


def _node_element(schema: etree._Element, spec: NodeSpec) -> None:
    el = xs(schema, "element", name=spec.id)
    document(el, f"{spec.kind} ({spec.origin}): {spec.doc}" if spec.doc else f"{spec.kind} ({spec.origin})")
    ct = xs(el, "complexType", mixed="true")
    _children(ct, spec.min_children, spec.max_children)
    for p in declared_ports(spec):
        if _is_ncname(p.name):
            type_ = f"{p.type}Port" if p.type in LITERAL_PATTERNS else "xs:string"
            _attribute(ct, p.name, port_doc(p), type_=type_)
    xs(ct, "attributeGroup", ref="nodeAttributes")


def _explicit_element(schema: etree._Element, tag: str, lo: int, hi: int | None) -> None:
    el = xs(schema, "element", name=tag)
    doc = "a SubTree: ID names the tree; the other attributes remap its ports"
    if tag != "SubTree":
        doc = f"a {tag.lower()} node written explicitly: ID names the type; the other attributes are its ports"
    document(el, doc)
    ct = xs(el, "complexType", mixed="true")
    _children(ct, lo, hi)
    _attribute(ct, "ID", "the tree to instantiate" if tag == "SubTree" else "the node type", required=True)
    _attribute(ct, "name", INSTANCE_NAME_DOC)
    if tag == "SubTree":
        _attribute(ct, AUTOREMAP, "remap every port to the entry of the same name (default false)")
    xs(ct, "anyAttribute", processContents="skip")


def _node_attributes(schema: etree._Element) -> None:
    group = xs(schema, "attributeGroup", name="nodeAttributes")
    _attribute(group, "name", INSTANCE_NAME_DOC)
    for name, doc in SCRIPT_DOCS.items():
        _attribute(group, name, doc)
    for name in EDITOR_ATTRIBUTES:
        _attribute(group, name, "editor metadata, ignored when the tree runs")
    xs(group, "anyAttribute", namespace="##other", processContents="lax")


def _structure_types(schema: etree._Element) -> None:
    tree = xs(schema, "complexType", name="behaviorTree", mixed="true")
    document(tree, "a behavior tree: exactly one root node")
    xs(xs(tree, "sequence"), "any", **_CHILD_ANY)
    _attribute(tree, "ID", "the tree ID (default BehaviorTree_N when the file has one tree)")
    xs(tree, "anyAttribute", processContents="skip")

    include = xs(schema, "complexType", name="include", mixed="true")
    document(include, "an included file, relative to this one")
    _attribute(include, "path", "the file", required=True)
    _attribute(include, "ros_pkg", "a ROS package (costbt needs a relative path instead)")

    models = xs(schema, "complexType", name="treeNodesModel", mixed="true")
    document(models, "custom node types (and SubTree ports) for editors and checks")
    choice = xs(models, "choice", minOccurs="0", maxOccurs="unbounded")
    for tag in ("Action", "Condition", "Control", "Decorator", "SubTree"):
        xs(choice, "element", name=tag, type_="nodeModel")
    xs(choice, "any", namespace="##other", processContents="lax")
    xs(models, "anyAttribute", processContents="skip")

    model = xs(schema, "complexType", name="nodeModel", mixed="true")
    choice = xs(model, "choice", minOccurs="0", maxOccurs="unbounded")
    for tag in ("input_port", "output_port", "inout_port", "bidirectional_port"):
        xs(choice, "element", name=tag, type_="portModel")
    xs(choice, "element", name="MetadataFields", type_="metadataFields")
    xs(choice, "any", namespace="##other", processContents="lax")
    _attribute(model, "ID", "the node type (or the tree, for SubTree)", required=True)
    _attribute(model, "editable", "whether Groot2 may edit the model (true/false)")
    xs(model, "anyAttribute", processContents="skip")

    port = xs(schema, "complexType", name="portModel", mixed="true")
    document(port, "a port; its text is the description")
    _attribute(port, "name", "the port name", required=True)
    _attribute(port, "type", "the C++ type (int, double, bool, std::string, …)")
    _attribute(port, "default", "the default value")
    _attribute(port, "description", "what the port is for")

    metadata = xs(schema, "complexType", name="metadataFields", mixed="true")
    xs(xs(metadata, "sequence"), "any", processContents="skip", minOccurs="0", maxOccurs="unbounded")
    xs(metadata, "anyAttribute", processContents="skip")


def _root(schema: etree._Element) -> None:
    root = xs(schema, "element", name="root")
    document(root, 'a BehaviorTree.CPP document: <root BTCPP_format="4">')
    ct = xs(root, "complexType", mixed="true")
    choice = xs(ct, "choice", minOccurs="0", maxOccurs="unbounded")
    xs(choice, "element", name="BehaviorTree", type_="behaviorTree")
    xs(choice, "element", name="TreeNodesModel", type_="treeNodesModel")
    xs(choice, "element", name="include", type_="include")
    xs(choice, "any", namespace="##other", processContents="lax")
    _attribute(ct, "BTCPP_format", 'the format version: "4" (absent: a v3 file)')
    _attribute(ct, "main_tree_to_execute", "the ID of the tree that runs")
    xs(ct, "anyAttribute", processContents="lax")


def btcpp_xsd(catalogue: Catalogue | None = None) -> etree._Element:
    """The BT.CPP v4 schema as an ``xs:schema`` element.

    Args:
        catalogue: the node types to declare; default the built-ins (the generic schema).
    """
    cat = Catalogue.builtin() if catalogue is None else catalogue
    schema = schema_element({"costbt": COSTBT_NS})
    document(
        schema,
        "BehaviorTree.CPP v4 XML with costbt's nodes and extension elements. Generated by costbt "
        "(costbt schema --xsd); the costbt elements are declared in " + COSTBT_XSD_FILE + ".",
    )
    xs(schema, "import", namespace=COSTBT_NS, schemaLocation=COSTBT_XSD_FILE)
    _root(schema)
    _structure_types(schema)
    _node_attributes(schema)
    _port_types(schema)
    for tag, lo, hi in (("Action", 0, 0), ("Condition", 0, 0), ("Control", 1, None), ("Decorator", 1, 1)):
        _explicit_element(schema, tag, lo, hi)
    _explicit_element(schema, "SubTree", 0, 0)
    for spec in node_specs(cat):
        if _is_ncname(spec.id):
            _node_element(schema, spec)
    return schema


def document_xsd(doc: Document, base: Catalogue | None = None) -> etree._Element:
    """The schema for one document: ``base`` (default: the built-ins) plus the node models of the document
    and its includes."""
    return btcpp_xsd(document_catalogue(doc, base))


def render_xsd(schema: etree._Element) -> str:
    """A schema element as text: XML declaration, two-space indentation, a final newline."""
    text = etree.tostring(schema, pretty_print=True, xml_declaration=True, encoding="UTF-8").decode("utf-8")
    return text if text.endswith("\n") else text + "\n"


class _CostbtSchemaResolver(etree.Resolver):
    """Serves the extension schema to the import of the BT.CPP schema, without touching the disk."""

    def __init__(self, text: str) -> None:
        super().__init__()
        self._text = text

    # lxml calls resolve(url, public_id, context); lxml-stubs leave the context out.
    def resolve(self, system_url: str, public_id: str, context: object) -> object:  # type: ignore[override]
        """The extension schema for its file name; None (lxml's own lookup) for anything else."""
        if system_url.replace("\\", "/").rsplit("/", 1)[-1] == COSTBT_XSD_FILE:
            return self.resolve_string(self._text, context, base_url=None)
        return None


def xml_schema(schema: etree._Element | None = None) -> etree.XMLSchema:
    """An lxml validator for ``schema`` (default the generic one), its import served from memory.

    >>> from lxml import etree
    >>> xml_schema().validate(etree.fromstring('<root BTCPP_format="4"><BehaviorTree ID="T">'
    ...                                        '<Sequence><AlwaysSuccess/></Sequence></BehaviorTree></root>'))
    True
    """
    parser = etree.XMLParser(resolve_entities=False, no_network=True)
    parser.resolvers.add(_CostbtSchemaResolver(render_xsd(costbt_xsd())))
    text = render_xsd(btcpp_xsd() if schema is None else schema).encode("utf-8")
    tree = etree.fromstring(text, parser, base_url=f"costbt-schemas/{BTCPP_XSD_FILE}")
    return etree.XMLSchema(tree)
