"""A Groot2 project file (``.btproj``) for one document: its trees by ``<include>``, and a palette.

The layout is inferred from project files BT.CPP users commit (Groot2 is closed source and its
project format is not documented): a ``<root BTCPP_format="4" project_name="…">`` holding one
``<include path="…"/>`` per tree file, relative to the project file, and one ``<TreeNodesModel>``,
the palette Groot2 shows. BT.CPP's factory reads the same file (``registerBehaviorTreeFromFile``
follows the includes and ignores the models).

The palette lists, once each, sorted as they come: the document's own models (and its includes'),
then costbt's node types (all of them, so they can be dragged into a tree) and the document's
declared ROS leaves, sorted by ID. BT.CPP's built-ins are never listed (Groot2 knows them).

>>> from costbt_dsl.frontends.xml import parse_xml_string
>>> doc, _ = parse_xml_string('<root BTCPP_format="4"><BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree></root>')
>>> text = write_btproj(doc, "t.xml", "demo")
>>> text.splitlines()[1:3]
['<root BTCPP_format="4" project_name="demo">', '  <include path="t.xml"/>']
"""

from __future__ import annotations

from dataclasses import replace

from costbt_dsl.frontends.writers.xml_writer import escape_attribute, write_models_element
from costbt_dsl.ir.catalogue import BUILTIN_SPECS
from costbt_dsl.ir.document import Document, NodeModel
from costbt_dsl.ir.palette import costbt_ids, generated_models

__all__ = ["project_palette", "write_btproj"]

#: Groot2 writes this comment before the palette of a project.
_PALETTE_COMMENT = "<!-- Description of Node Models (used by Groot) -->"


def project_palette(doc: Document) -> list[NodeModel]:
    """The palette of ``doc``'s project: its models (included documents' first), then costbt's types and ROS leaves.

    Each ID once (the first model of an ID wins); never a BT.CPP built-in.
    """
    builtin = {s.id for s in BUILTIN_SPECS}
    seen: set[str] = set()
    own: list[NodeModel] = []
    for model in doc.model_list():
        if model.id in builtin or model.id in seen:
            continue
        seen.add(model.id)
        own.append(model)
    everything = replace(doc, trees=(), includes=(), models=tuple(own), ros_leaves=tuple(doc.ros_leaf_list()))
    return own + generated_models(everything, costbt_ids())


def write_btproj(doc: Document, include: str, project_name: str) -> str:
    """A ``.btproj`` that includes the tree file ``include`` (a path relative to the project) with ``doc``'s palette.

    Args:
        doc: the document whose trees ``include`` holds (for the palette).
        include: the XML file with the trees, as the project should name it.
        project_name: Groot2's project name.

    Returns:
        The project file's text, UTF-8 declared, ending with a newline.
    """
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<root BTCPP_format="4" project_name="{escape_attribute(project_name)}">',
        f'  <include path="{escape_attribute(include)}"/>',
        f"  {_PALETTE_COMMENT}",
        *write_models_element(project_palette(doc)),
        "</root>",
    ]
    return "\n".join(lines) + "\n"
