"""A costbt XML file after Groot2 saved it: what survives, and what is reported when something is lost.

Groot2 is closed source and what it does on save is not documented, so :func:`groot2_rewrite`
simulates the rewrites an editor of its kind makes (assumed, not observed):

* comments are dropped, the file is re-indented with four spaces and gets an XML declaration;
* ``<root>`` keeps only ``BTCPP_format`` and ``main_tree_to_execute``;
* the trees are sorted by ID; a node's attributes are written ``ID``, ``name``, then alphabetically;
* ``<TreeNodesModel>`` comes last, after Groot2's comment, entries sorted by ID, ports sorted by
  name, port attributes in another order (``default``, ``name``, ``type``);
* elements Groot2 does not know (``costbt:Tasks``, ``costbt:RosNodes`` …) are either kept, moved
  after the models (``keep_unknown=True``), or dropped with the ``xmlns:costbt`` declaration.

Kept: the tasks, cost model, schedule and ROS declarations read back the same, the generated model
entries are still recognised (no new user models), the file validates. Dropped: the file still
validates, and XML053 says the costbt: elements are gone (at the cost node; at each ROS leaf's model).
"""

from __future__ import annotations

from pathlib import Path

import pytest
from btcpp_terms import undeclared_ids
from lxml import etree

from costbt_dsl.diagnostics import Diagnostic, Severity, has_errors
from costbt_dsl.frontends import load_document, parse_xml_string
from costbt_dsl.frontends.writers import write_xml
from costbt_dsl.frontends.writers.compare import ir_difference
from costbt_dsl.ir.catalogue import Catalogue
from costbt_dsl.ir.document import Document, Node
from costbt_dsl.validate import validate

REPO = Path(__file__).resolve().parents[2]
EXPERIMENT = REPO / "trees" / "paper" / "experiment.xml"
ROS_EXAMPLE = REPO / "examples" / "ros2" / "declared_leaves.xml"
COSTBT_FIELDS = ("tasks", "cost_model", "schedule", "ros_leaves", "ros_settings")
NOT_COMPARED = {"comments_before", "field_spans"}


def _node_attributes(el: etree._Element) -> list[tuple[str, str]]:
    items = list(el.attrib.items())
    first = [(k, v) for k, v in items if k == "ID"] + [(k, v) for k, v in items if k == "name"]
    return first + sorted((k, v) for k, v in items if k not in ("ID", "name"))


def _copy_node(el: etree._Element, parent: etree._Element) -> None:
    out = etree.SubElement(parent, el.tag)
    for k, v in _node_attributes(el):
        out.set(k, v)
    for child in el:
        if isinstance(child.tag, str):
            _copy_node(child, out)


def _copy_models(models: etree._Element, parent: etree._Element) -> None:
    out = etree.SubElement(parent, "TreeNodesModel")
    for entry in sorted((e for e in models if isinstance(e.tag, str)), key=lambda e: e.get("ID")):
        new = etree.SubElement(out, entry.tag, dict(_node_attributes(entry)))
        for port in sorted((p for p in entry if isinstance(p.tag, str)), key=lambda p: p.get("name", "")):
            attrs = {k: port.get(k) for k in ("default", "name", "type") if port.get(k) is not None}
            new_port = etree.SubElement(new, port.tag, attrs)
            new_port.text = port.text


def groot2_rewrite(text: str, keep_unknown: bool) -> str:
    """``text`` as an editor that rewrites files the way Groot2 is assumed to would save it."""
    parser = etree.XMLParser(remove_comments=True, remove_blank_text=True)
    source = etree.fromstring(text.encode("utf-8"), parser)
    nsmap = {k: v for k, v in source.nsmap.items() if keep_unknown and k is not None}
    root = etree.Element("root", nsmap=nsmap)
    for key in ("BTCPP_format", "main_tree_to_execute"):
        if source.get(key) is not None:
            root.set(key, source.get(key))
    trees = sorted(source.findall("BehaviorTree"), key=lambda t: t.get("ID", ""))
    for tree in trees:
        out = etree.SubElement(root, "BehaviorTree", dict(_node_attributes(tree)))
        for child in tree:
            if isinstance(child.tag, str):
                _copy_node(child, out)
    root.append(etree.Comment(" Description of Node Models (used by Groot) "))
    models = source.find("TreeNodesModel")
    _copy_models(models if models is not None else etree.Element("TreeNodesModel"), root)
    if keep_unknown:
        for el in source:
            if isinstance(el.tag, str) and el.tag.startswith("{"):
                root.append(el)
    etree.indent(root, space="    ")
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8").decode("utf-8") + "\n"


def costbt_written(path: Path) -> tuple[Document, str]:
    doc, diagnostics = load_document(str(path))
    assert doc is not None and diagnostics == []
    return doc, write_xml(doc)


def reread(text: str, path: Path) -> tuple[Document, list[Diagnostic]]:
    doc, diagnostics = parse_xml_string(text, path=str(path), base_dir=str(path.parent))
    assert doc is not None and not has_errors(diagnostics), diagnostics
    return doc, diagnostics + validate(doc, Catalogue.builtin(), allow_unknown=False)


def shape(node: Node | None) -> object:
    """A node's content with the order of its attributes aside (Groot2 reorders them)."""
    if node is None:
        return None
    attrs = sorted((a.name, a.value) for a in node.attributes)
    return (node.id, node.name, node.subtree_id, attrs, [shape(c) for c in node.children])


def trees_of(doc: Document) -> dict[str, object]:
    return {t.id: shape(t.root) for t in doc.trees}


@pytest.mark.parametrize("path", [EXPERIMENT, ROS_EXAMPLE], ids=lambda p: p.stem)
def test_groot2_keeping_unknown_elements_loses_nothing_costbt_needs(path: Path) -> None:
    original, written = costbt_written(path)
    rewritten = groot2_rewrite(written, keep_unknown=True)
    assert "costbt:Tasks" in rewritten or "costbt:RosNodes" in rewritten
    doc, diagnostics = reread(rewritten, path)
    assert not has_errors(diagnostics), diagnostics
    assert not [d for d in diagnostics if d.code == "XML053"]
    for name in COSTBT_FIELDS:
        # the comments are Groot2's loss (it drops them), the declarations themselves survive
        assert ir_difference(getattr(original, name), getattr(doc, name), ignore=NOT_COMPARED) is None, name
    assert [m.id for m in doc.models] == sorted(m.id for m in original.models)  # no generated entry is the user's
    assert trees_of(doc) == trees_of(original)
    assert undeclared_ids(write_xml(doc)) == set()


def test_groot2_dropping_unknown_elements_is_reported_for_the_cost_nodes() -> None:
    original, written = costbt_written(EXPERIMENT)
    rewritten = groot2_rewrite(written, keep_unknown=False)
    assert "costbt:" not in rewritten and 'ID="SequenceCosts"' in rewritten
    doc, diagnostics = reread(rewritten, EXPERIMENT)
    assert not has_errors(diagnostics)
    assert doc.tasks == () and doc.cost_model is None and doc.schedule is None
    lost = [d for d in diagnostics if d.code == "XML053"]
    assert len(lost) == 1 and lost[0].severity is Severity.WARNING
    assert "SequenceCosts 'boxing' names tasks but no <costbt:Task> is declared" in lost[0].message
    assert "Groot2" in lost[0].message and lost[0].span is not None and lost[0].span.line > 1
    assert trees_of(doc) == trees_of(original)  # the trees themselves survive


def test_groot2_dropping_unknown_elements_is_reported_for_the_ros_leaves() -> None:
    original, written = costbt_written(ROS_EXAMPLE)
    doc, diagnostics = reread(groot2_rewrite(written, keep_unknown=False), ROS_EXAMPLE)
    assert doc.ros_leaves == () and not has_errors(diagnostics)
    lost = sorted(d.message.split("'")[1] for d in diagnostics if d.code == "XML053")
    assert lost == sorted(leaf.id for leaf in original.ros_leaves)
    assert trees_of(doc) == trees_of(original)


def test_a_hand_written_file_without_tasks_is_not_warned_about() -> None:
    text = (
        '<root BTCPP_format="4"><BehaviorTree ID="T"><SequenceCosts tasks="a">'
        "<AlwaysSuccess/></SequenceCosts></BehaviorTree></root>"
    )
    _, diagnostics = parse_xml_string(text)
    assert diagnostics == []
