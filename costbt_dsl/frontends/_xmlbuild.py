"""Building the IR from a parsed BT.CPP XML document (``reference/btcpp-v4-semantics.md`` §A.1–A.9, A.14).

:class:`Session` holds what all files of one load share: the diagnostics, the documents already loaded
(an include reached twice is read once), the stack of files being loaded (to detect include cycles)
and BT.CPP's counter for implicit tree IDs (``BehaviorTree_0``, ``BehaviorTree_1``, … across all files,
included files first). :class:`DocumentBuilder` turns one file's element tree into a
:class:`~costbt_dsl.ir.document.Document`, reporting what BT.CPP would reject while loading the text
(the checks that need the node catalogue are the validator's).
"""

from __future__ import annotations

import operator
import os
import re
from bisect import bisect_right
from collections.abc import Callable
from dataclasses import dataclass, field
from itertools import accumulate, repeat

from lxml import etree

from costbt_dsl.diagnostics import Diagnostic, SourceSpan, error, warning
from costbt_dsl.frontends._construct import frozen_constructor
from costbt_dsl.frontends._xmlsafe import ParsedXml
from costbt_dsl.frontends._xmlscan import LineIndex, StartTags, scan_tags
from costbt_dsl.frontends.xml_costbt import read_costbt
from costbt_dsl.ir.catalogue import V3_RENAMES
from costbt_dsl.ir.document import (
    AUTOREMAP,
    EXPLICIT_TAGS,
    Attribute,
    Document,
    Include,
    Kind,
    Node,
    NodeModel,
    PortDirection,
    PortModel,
    TreeDef,
    is_port_name,
)

_XML_NS = "http://www.w3.org/XML/1998/namespace"
_MODEL_KINDS: dict[str, Kind] = {
    "Action": "action",
    "Condition": "condition",
    "Control": "control",
    "Decorator": "decorator",
    "SubTree": "subtree",
}
_PORT_TAGS: dict[str, PortDirection] = {
    "input_port": "input",
    "output_port": "output",
    "inout_port": "inout",
    "bidirectional_port": "inout",
}
_TRUE_TEXTS = frozenset({"true", "True", "TRUE", "1"})
_COMMENT = etree.Comment
#: A ``>`` followed by a character that is neither blank nor ``<``: possibly non-blank text content.
_TEXT_AFTER_MARKUP = re.compile(r">\s*[^\s<]")
_EXPLICIT = frozenset(EXPLICIT_TAGS)
_NO_COMMENTS: tuple[str, ...] = ()

# The front end builds one Node, one SourceSpan and one Attribute per element or attribute written:
# these constructors give the same frozen objects without the frozen dataclass __init__'s overhead.
_make_span = frozen_constructor(SourceSpan)
_make_attribute = frozen_constructor(Attribute)
_make_node = frozen_constructor(Node)


@dataclass
class Session:
    """State shared by every file of one load.

    Attributes:
        diagnostics: everything reported so far, in the order found.
        loaded: documents already read, by real path (None for a file that could not be read).
        stack: real paths of the files being read, outermost first (an include cycle returns to one).
        stack_paths: the same files as diagnostics name them.
        tree_counter: the next N of an implicit ``BehaviorTree_N`` ID.
    """

    diagnostics: list[Diagnostic] = field(default_factory=list)
    loaded: dict[str, Document | None] = field(default_factory=dict)
    stack: list[str] = field(default_factory=list)
    stack_paths: list[str] = field(default_factory=list)
    tree_counter: int = 0

    def report(self, diagnostic: Diagnostic) -> None:
        """Record a diagnostic."""
        self.diagnostics.append(diagnostic)


def _is_element(node: object) -> bool:
    return isinstance(node, etree._Element) and isinstance(node.tag, str)


def _is_comment(node: object) -> bool:
    return isinstance(node, etree._Comment)


def _is_blank(text: str | None) -> bool:
    """True for None and for text that ``str.strip()`` empties (``isspace`` tests the same characters)."""
    return not text or text.isspace()


#: Up to this many attributes, an element's values are read with ``el.attrib``; beyond, with one XPath query.
_FEW_ATTRIBUTES = 32


def _attribute_values(el: etree._Element, count: int) -> dict[str, str]:
    """The element's attributes as ``{lxml key: value}`` in document order, in time linear in their number.

    ``count`` is how many the element has (or is expected to have). lxml reads each attribute value by
    looking its name up in the element's attribute list, so ``el.attrib.items()`` (and a ``get`` per
    attribute) is quadratic in the attribute count: an element with 200,000 attributes took minutes.
    The XPath ``@*`` returns the attribute nodes with their values in one pass; for the usual few
    attributes ``el.attrib`` is quicker.
    """
    if count <= _FEW_ATTRIBUTES:
        return {str(k): str(v) for k, v in el.attrib.items()}
    found = el.xpath("@*")
    assert isinstance(found, list)
    return {str(a.attrname): str(a) for a in found}  # type: ignore[union-attr]


def _is_bb_pointer(value: str) -> bool:
    t = value.strip(" ")
    return len(t) >= 3 and t[0] == "{" and t[-1] == "}"


class DocumentBuilder:
    """Builds the Document of one parsed file.

    Args:
        session: the shared load state.
        path: the file's path as it should appear in diagnostics.
        parsed: the parsed element tree and its text.
        base_dir: directory that relative ``<include path>`` values are resolved against.
        load_include: called to load an included file (path joined with ``base_dir``, include span).
    """

    def __init__(
        self,
        session: Session,
        path: str,
        parsed: ParsedXml,
        base_dir: str,
        load_include: Callable[[str, SourceSpan], Document | None],
    ) -> None:
        self.session = session
        self.path = path
        self.root = parsed.root
        self.text = parsed.text
        self.base_dir = base_dir
        self.load_include = load_include
        self.index = LineIndex(parsed.text)
        self._line_starts = self.index.starts
        self.v3 = False
        self._plain_names = False  # set by _pair_tags: every element is written as its lxml tag
        self.tags, self.tag_index = self._pair_tags()
        #: The span of every paired start tag, by tag index (made in one go: it is most of the work).
        self._tag_spans = self._spans(self.tags.offsets, self.tags.ends) if self.tag_index else []
        self._plain_content = self._has_plain_content()

    # ----------------------------------------------------------------- positions

    def _pair_tags(self) -> tuple[StartTags, dict[etree._Element, int]]:
        """The scanned start tags and, when they pair one-to-one with lxml's elements, each element's index.

        Both are in document order; they pair when there are as many and every scanned name is the
        element's name (an element's local name, for a prefixed one). Otherwise the index is empty
        and spans fall back to lxml's line numbers.
        """
        elements = list(self.root.iter(etree.Element))
        tags = scan_tags(self.text)
        if len(tags) != len(elements):
            return tags, {}
        names = tags.names
        self._plain_names = [el.tag for el in elements] == names
        if not self._plain_names:
            # Namespaced elements: lxml's tag is {uri}local where the text has prefix:local.
            for el, name in zip(elements, names, strict=True):
                if name.rpartition(":")[2] != etree.QName(el).localname:
                    return tags, {}
        return tags, dict(zip(elements, range(len(elements)), strict=True))

    def _has_plain_content(self) -> bool:
        """True when every element holds only elements and blank text (no comment, PI, text or CDATA).

        Then the builder need not look at texts, tails and comments. Every text run inside the root
        follows a ``>``; a ``>`` followed by non-blank text before the next ``<`` may also be inside an
        attribute value or a comment, which only means that the slower, exact path is taken.
        """
        if next(self.root.iter(etree.Comment, etree.ProcessingInstruction, etree.Entity), None) is not None:
            return False
        return "<![CDATA[" not in self.text and _TEXT_AFTER_MARKUP.search(self.text) is None

    def _span(self, start: int, end: int) -> SourceSpan:
        starts = self._line_starts
        i = bisect_right(starts, start) - 1
        j = bisect_right(starts, end) - 1
        return _make_span(self.path, i + 1, start - starts[i] + 1, j + 1, end - starts[j] + 1)

    def _spans(self, starts: list[int], ends: list[int]) -> list[SourceSpan]:
        """``[self._span(s, e) for s, e in zip(starts, ends)]`` for increasing ``starts``, computed by C loops.

        With LF line breaks only (the usual case), line numbers come from counting the breaks between
        consecutive offsets, which reads the text once; otherwise from the line index.
        """
        text = self.text
        line_starts = self._line_starts
        if "\r" in text:
            lines = list(map(bisect_right, repeat(line_starts), starts))
            end_lines = list(map(bisect_right, repeat(line_starts), ends))
        else:
            lines = list(accumulate(map(text.count, repeat("\n"), [0, *starts[:-1]], starts), initial=1))
            del lines[0]
            end_lines = list(map(operator.add, lines, map(text.count, repeat("\n"), starts, ends)))
        # before[k] is one less than the offset at which line k (1-based) starts: column = offset - before[line].
        before = [0, *map(operator.sub, line_starts, repeat(1))]
        columns = map(operator.sub, starts, map(before.__getitem__, lines))
        end_columns = map(operator.sub, ends, map(before.__getitem__, end_lines))
        return list(map(_make_span, repeat(self.path), lines, columns, end_lines, end_columns))

    def element_span(self, el: etree._Element) -> SourceSpan:
        """The span of the element's start tag."""
        i = self.tag_index.get(el)
        if i is not None:
            return self._tag_spans[i]
        line = el.sourceline
        return SourceSpan(self.path, line if isinstance(line, int) and line > 0 else 1, 1)

    @staticmethod
    def name_of(el: etree._Element) -> str:
        """The element name as written (``prefix:local`` for a prefixed element)."""
        local = etree.QName(el).localname
        return f"{el.prefix}:{local}" if el.prefix else local

    def attributes(self, el: etree._Element) -> list[Attribute]:
        """The element's attributes in source order, each with the span of its name and value."""
        i = self.tag_index.get(el)
        return self._attributes(el, i) if i is not None else self._lxml_attributes(el)

    def _attributes(self, el: etree._Element, i: int) -> list[Attribute]:
        """:meth:`attributes` of the element paired with scanned tag ``i``."""
        raw_attributes = self.tags.attributes[i]
        if not raw_attributes:  # nothing written in the start tag, so lxml has no attribute either
            return []
        out: list[Attribute] = []
        count = len(raw_attributes)
        attrib: etree._Attrib | dict[str, str] = el.attrib if count <= _FEW_ATTRIBUTES else _attribute_values(el, count)
        for ra in raw_attributes:
            name = ra.name
            if name == "xmlns" or name.startswith("xmlns:"):
                continue
            found = attrib.get(self._attribute_key(el, name))
            if found is None:
                break
            out.append(_make_attribute(name, str(found), self._span(ra.name_offset, ra.value_end + 1)))
        if len(out) == len(attrib):
            return out
        return self._lxml_attributes(el)

    def _lxml_attributes(self, el: etree._Element) -> list[Attribute]:
        """The attributes in lxml's order, all with the element's span (when the raw text cannot be used)."""
        span = self.element_span(el)
        reverse = {ns: prefix for prefix, ns in el.nsmap.items() if prefix}
        reverse[_XML_NS] = "xml"
        out: list[Attribute] = []
        for key, value in _attribute_values(el, len(el.attrib)).items():
            q = etree.QName(key)
            name = f"{reverse.get(q.namespace, 'ns')}:{q.localname}" if q.namespace else q.localname
            out.append(Attribute(name, str(value), span))
        return out

    @staticmethod
    def _attribute_key(el: etree._Element, name: str) -> str:
        prefix, colon, local = name.partition(":")
        if not colon:
            return name
        ns = _XML_NS if prefix == "xml" else el.nsmap.get(prefix)
        return f"{{{ns}}}{local}" if ns else name

    # ----------------------------------------------------------------- helpers

    def _report(self, diagnostic: Diagnostic) -> None:
        self.session.report(diagnostic)

    def _stray_text(self, el: etree._Element, what: str) -> None:
        text = el.text
        stray = text if not _is_blank(text) else next((c.tail for c in el if not _is_blank(c.tail)), None)
        if stray is not None:
            self._report_stray(el, stray, what)

    def _report_stray(self, el: etree._Element, text: str, what: str) -> None:
        """XML011 for ``text``, the first non-blank text directly inside ``el``."""
        stray = text.strip()
        shown = stray if len(stray) <= 30 else stray[:27] + "..."
        shown = " ".join(shown.split())
        msg = f"text '{shown}' inside {what} is ignored by BT.CPP; remove it"
        self._report(warning("XML011", msg, self.element_span(el)))

    # ----------------------------------------------------------------- document

    def build(self) -> Document | None:
        """Build the Document, or None when the root element is not ``<root>``."""
        root = self.root
        root_span = self.element_span(root)
        if self.name_of(root) != "root":
            msg = f'the root element is <{self.name_of(root)}>; a BT.CPP file must start with <root BTCPP_format="4">'
            self._report(error("XML006", msg, root_span))
            return None
        root_attributes = self.attributes(root)
        format_attr = next((a for a in root_attributes if a.name == "BTCPP_format"), None)
        main_attr = next((a for a in root_attributes if a.name == "main_tree_to_execute"), None)
        others = tuple(a for a in root_attributes if a is not format_attr and a is not main_attr)
        if format_attr is None:
            self.v3 = True
            msg = 'no BTCPP_format attribute: read as a BT.CPP v3 (Groot 1) file; add BTCPP_format="4" once converted'
            self._report(warning("XML007", msg, root_span))
        elif format_attr.value.strip() != "4":
            msg = f'BTCPP_format="{format_attr.value}" is read as version 4 (BT.CPP never checks the value); write "4"'
            self._report(warning("XML008", msg, format_attr.span))
        self._stray_text(root, "<root>")

        element_count = sum(1 for child in root if _is_element(child))
        include_elements: list[tuple[etree._Element, tuple[str, ...]]] = []
        tree_elements: list[tuple[etree._Element, tuple[str, ...]]] = []
        model_elements: list[tuple[etree._Element, tuple[str, ...]]] = []
        pending: list[str] = []
        extension_elements: list[etree._Element] = []
        for child in root:
            if _is_comment(child):
                pending.append(child.text or "")
                continue
            if not _is_element(child):
                continue
            name = self.name_of(child)
            if ":" in name:
                extension_elements.append(child)
                continue
            if name == "include":
                include_elements.append((child, tuple(pending)))
            elif name == "BehaviorTree":
                tree_elements.append((child, tuple(pending)))
            elif name == "TreeNodesModel":
                model_elements.append((child, tuple(pending)))
            else:
                msg = f"<{name}> is not a BT.CPP element (expected BehaviorTree, TreeNodesModel, include): ignored"
                self._report(warning("XML010", msg, self.element_span(child)))
                continue
            pending = []

        includes = tuple(self._include(el, comments) for el, comments in include_elements)
        models: list[NodeModel] = []
        comments_before_models: tuple[str, ...] = ()
        for i, (el, comments) in enumerate(model_elements):
            if i == 0:
                comments_before_models = comments
            else:
                msg = "only one <TreeNodesModel> is allowed per file (BT.CPP rejects a second one); merge them"
                self._report(error("XML009", msg, self.element_span(el)))
            models.extend(self._models(el))
        trees = tuple(self._tree(el, comments, element_count) for el, comments in tree_elements)
        costbt = read_costbt(extension_elements, self.element_span, self.attributes, self._report)
        return Document(
            path=self.path,
            format_version=format_attr.value if format_attr is not None else None,
            main_tree=main_attr.value if main_attr is not None else None,
            trees=trees,
            models=tuple(models),
            includes=includes,
            span=root_span,
            attributes=others,
            main_tree_span=main_attr.span if main_attr is not None else None,
            comments_before=self._comments_before_root(root),
            comments_before_models=comments_before_models,
            comments_end=tuple(pending),
            source_syntax="xml",
            has_models_element=bool(model_elements),
            tasks=tuple(costbt.tasks),
            cost_model=costbt.cost_model,
            schedule=costbt.schedule,
            ros_leaves=tuple(costbt.ros_leaves),
            ros_settings=costbt.ros_settings,
        )

    @staticmethod
    def _comments_before_root(root: etree._Element) -> tuple[str, ...]:
        """The comments written before the root element (after the XML declaration), in document order.

        Processing instructions there are not kept (BT.CPP ignores them, as it ignores the comments).
        """
        found = [node.text or "" for node in root.itersiblings(preceding=True) if _is_comment(node)]
        found.reverse()
        return tuple(found)

    # ----------------------------------------------------------------- include

    def _include(self, el: etree._Element, comments: tuple[str, ...]) -> Include:
        span = self.element_span(el)
        attributes = {a.name: a for a in self.attributes(el)}
        path_attr = attributes.get("path")
        ros_attr = attributes.get("ros_pkg")
        ros_pkg = ros_attr.value if ros_attr is not None else None
        if path_attr is None or not path_attr.value.strip():
            self._report(error("XML020", '<include> has no path attribute; write <include path="file.xml"/>', span))
            return Include("", span, ros_pkg, None, None, comments)
        value = path_attr.value
        if ros_pkg is not None:
            if os.path.isabs(value):
                msg = f'ros_pkg="{ros_pkg}" is ignored because the include path is absolute (as BT.CPP does)'
                self._report(warning("XML024", msg, ros_attr.span if ros_attr else span))
            else:
                msg = (
                    f'<include ros_pkg="{ros_pkg}"> needs ROS to find the package directory and costbt has no ROS: '
                    "use a path relative to this file"
                )
                self._report(error("XML023", msg, ros_attr.span if ros_attr else span))
                return Include(value, span, ros_pkg, None, None, comments)
        joined = os.path.normpath(value if os.path.isabs(value) else os.path.join(self.base_dir, value))
        document = self.load_include(joined, path_attr.span)
        return Include(value, span, ros_pkg, os.path.abspath(joined), document, comments)

    # ----------------------------------------------------------------- models

    def _models(self, models_el: etree._Element) -> list[NodeModel]:
        out: list[NodeModel] = []
        pending: list[str] = []
        self._stray_text(models_el, "<TreeNodesModel>")
        for child in models_el:
            if _is_comment(child):
                pending.append(child.text or "")
                continue
            if not _is_element(child):
                continue
            name = self.name_of(child)
            if ":" in name:
                continue
            span = self.element_span(child)
            kind = _MODEL_KINDS.get(name)
            if kind is None:
                msg = (
                    f"<{name}> in <TreeNodesModel> is ignored (expected Action, Condition, Control, Decorator, SubTree)"
                )
                self._report(warning("XML041", msg, span))
                continue
            attributes = self.attributes(child)
            id_attr = next((a for a in attributes if a.name == "ID"), None)
            if id_attr is None:
                self._report(error("XML040", f'<{name}> in <TreeNodesModel> has no ID attribute; add ID="…"', span))
                pending = []
                continue
            editable_attr = next((a for a in attributes if a.name == "editable"), None)
            ports, metadata = self._model_body(child)
            out.append(
                NodeModel(
                    kind=kind,
                    id=id_attr.value,
                    ports=tuple(ports),
                    span=span,
                    editable=editable_attr is not None and editable_attr.value.strip() in _TRUE_TEXTS,
                    metadata=tuple(metadata),
                    attributes=tuple(a for a in attributes if a is not id_attr and a is not editable_attr),
                    comments_before=tuple(pending),
                )
            )
            pending = []
        return out

    def _model_body(self, model_el: etree._Element) -> tuple[list[PortModel], list[tuple[str, str]]]:
        ports: list[PortModel] = []
        metadata: list[tuple[str, str]] = []
        for child in model_el:
            if not _is_element(child):
                continue
            name = self.name_of(child)
            if ":" in name:
                continue
            span = self.element_span(child)
            if name == "MetadataFields":
                for entry in child:
                    if _is_element(entry):
                        metadata.extend((a.name, a.value) for a in self.attributes(entry))
                continue
            direction = _PORT_TAGS.get(name)
            if direction is None:
                msg = (
                    f"<{name}> in a <TreeNodesModel> entry is ignored (expected input_port, output_port or inout_port)"
                )
                self._report(warning("XML041", msg, span))
                continue
            attributes = {a.name: a for a in self.attributes(child)}
            port_name = attributes.get("name")
            if port_name is None:
                self._report(error("XML042", f'<{name}> has no name attribute; add name="…"', span))
                continue
            description = (child.text or "").strip()
            if not description and "description" in attributes:
                description = attributes["description"].value
            type_attr = attributes.get("type")
            default_attr = attributes.get("default")
            ports.append(
                PortModel(
                    name=port_name.value,
                    direction=direction,
                    type=type_attr.value if type_attr is not None else None,
                    default=default_attr.value if default_attr is not None else None,
                    description=description,
                    span=span,
                )
            )
        return ports, metadata

    # ----------------------------------------------------------------- trees

    def _tree(self, el: etree._Element, comments: tuple[str, ...], root_element_count: int) -> TreeDef:
        span = self.element_span(el)
        attributes = self.attributes(el)
        id_attr = next((a for a in attributes if a.name == "ID"), None)
        implicit = id_attr is None
        if id_attr is None:
            tree_id = f"BehaviorTree_{self.session.tree_counter}"
            self.session.tree_counter += 1
            if root_element_count > 1:
                msg = '<BehaviorTree> has no ID while <root> has several children; add ID="…"'
                self._report(error("XML030", msg, span))
        else:
            tree_id = id_attr.value
        self._stray_text(el, f'<BehaviorTree ID="{tree_id}">')
        pending: list[str] = []
        children: list[tuple[etree._Element, tuple[str, ...]]] = []
        for child in el:
            if _is_comment(child):
                pending.append(child.text or "")
            elif _is_element(child):
                children.append((child, tuple(pending)))
                pending = []
        if len(children) != 1:
            if children:
                msg = (
                    f'<BehaviorTree ID="{tree_id}"> has {len(children)} child nodes; it must have exactly one: '
                    "wrap them in a <Sequence>"
                )
            else:
                msg = f'<BehaviorTree ID="{tree_id}"> is empty; it must have exactly one child node'
            self._report(error("XML031", msg, span))
        root = self._node(children[0][0], children[0][1]) if children else None
        return TreeDef(
            id=tree_id,
            root=root,
            span=span,
            attributes=tuple(a for a in attributes if a is not id_attr),
            implicit_id=implicit,
            comments_before=comments,
        )

    def _node(self, el: etree._Element, comments_before: tuple[str, ...]) -> Node:
        # The hot path of the front end (one call per node element): the common case, a paired tag
        # without attributes, comments or text, costs a few dictionary and list look-ups.
        i = self.tag_index.get(el)
        if i is not None:
            tags = self.tags
            tag = tags.names[i] if self._plain_names else self.name_of(el)
            span = self._tag_spans[i]
            attributes = self._attributes(el, i) if tags.attributes[i] else []
        else:
            tag = self.name_of(el)
            span = self.element_span(el)
            attributes = self._lxml_attributes(el)
        id_attr: Attribute | None = None
        name_attr: Attribute | None = None
        rest = attributes
        if attributes:
            id_attr = next((a for a in attributes if a.name == "ID"), None)
            name_attr = next((a for a in attributes if a.name == "name"), None)
            rest = [a for a in attributes if a is not id_attr and a is not name_attr]
        subtree_id: str | None = None
        explicit = tag in _EXPLICIT or (self.v3 and tag == "SubTreePlus")
        if explicit:
            if id_attr is None:
                self._report(error("XML032", f'<{tag}> needs an ID attribute naming the node type; add ID="…"', span))
                node_id = ""
            else:
                node_id = id_attr.value
            if tag in ("SubTree", "SubTreePlus"):
                subtree_id = node_id if id_attr is not None else None
                node_id = "SubTree"
                if tag == "SubTreePlus":
                    msg = "v3 <SubTreePlus> is read as v4 <SubTree> (with {key} remapping)"
                    self._report(warning("XML050", msg, span))
                if self.v3:
                    rest = self._v3_subtree_attributes(tag, rest, span)
            elif self.v3 and node_id in V3_RENAMES and V3_RENAMES[node_id] != "SubTree":
                self._report(warning("XML050", f"v3 {node_id} is read as v4 {V3_RENAMES[node_id]}", span))
                node_id = V3_RENAMES[node_id]
        else:
            node_id = tag
            if id_attr is not None:
                msg = f'<{tag}> must not carry an ID attribute (BT.CPP rejects it): remove it, or write <Action ID="…">'
                self._report(error("XML033", msg, id_attr.span))
            if self.v3 and tag in V3_RENAMES and V3_RENAMES[tag] != "SubTree":
                self._report(warning("XML050", f"v3 <{tag}> is read as v4 <{V3_RENAMES[tag]}>", span))
                node_id = V3_RENAMES[tag]
        # The recursion costs one Python frame per level of nesting (no comprehension, no helper
        # in between), as before: libxml2 allows 256 levels, far below Python's recursion limit.
        built: list[Node] = []
        if self._plain_content:
            pending: list[str] = []
            for child in el:
                built.append(self._node(child, _NO_COMMENTS))
        else:
            elements, pending = self._content(el, tag)
            for child, comments in elements:
                built.append(self._node(child, comments))
        children = tuple(built)
        return _make_node(
            node_id,
            name_attr.value if name_attr is not None else None,
            tuple(rest),
            children,
            span,
            "explicit" if explicit else "compact",
            tag,
            subtree_id,
            comments_before,
            tuple(pending) if pending else _NO_COMMENTS,
        )

    def _content(self, el: etree._Element, tag: str) -> tuple[list[tuple[etree._Element, tuple[str, ...]]], list[str]]:
        """The child elements of a node element, each with the comments before it, and the comments
        after the last one.

        One pass over the children finds the stray text (reported here, so before the children's
        own diagnostics, in the order BT.CPP reads the file), the element children and the comments.
        """
        text = el.text
        stray = text if text and not text.isspace() else None
        elements: list[tuple[etree._Element, tuple[str, ...]]] = []
        pending: list[str] = []
        for child in el:
            child_tag = child.tag
            if isinstance(child_tag, str):
                if pending:
                    elements.append((child, tuple(pending)))
                    pending = []
                else:
                    elements.append((child, _NO_COMMENTS))
            elif child_tag is _COMMENT:
                pending.append(child.text or "")
            if stray is None:
                tail = child.tail
                if tail and not tail.isspace():
                    stray = tail
        if stray is not None:
            self._report_stray(el, stray, f"<{tag}>")
        return elements, pending

    def _v3_subtree_attributes(self, tag: str, attributes: list[Attribute], span: SourceSpan) -> list[Attribute]:
        """Rewrite v3 SubTree attributes as the official v3→v4 converter does (§A.14)."""
        out: list[Attribute] = []
        rewritten: list[str] = []
        for a in attributes:
            if a.name in ("__autoremap", "__shared_blackboard"):
                msg = f'v3 attribute {a.name}="{a.value}" is read as {AUTOREMAP}="{a.value}"'
                self._report(warning("XML051", msg, a.span))
                out.append(Attribute(AUTOREMAP, a.value, a.span))
            elif tag == "SubTree" and is_port_name(a.name) and a.value.strip() and not _is_bb_pointer(a.value):
                value = "{" + a.value.strip() + "}"
                rewritten.append(f'{a.name}="{value}"')
                out.append(Attribute(a.name, value, a.span))
            else:
                out.append(a)
        if rewritten:
            msg = "v3 SubTree remaps keys by name; read as " + ", ".join(rewritten)
            self._report(warning("XML052", msg, span))
        return out
