"""The BehaviorTree.CPP XML front end: files and strings to the IR, with located diagnostics.

>>> text = '<root BTCPP_format="4"><BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree></root>'
>>> doc, diagnostics = parse_xml_string(text)
>>> doc.trees[0].root.id, diagnostics
('AlwaysSuccess', [])

Reading is safe for untrusted input (see :mod:`costbt_dsl.frontends._xmlsafe`) and never raises: every
problem, including an unexpected internal one, comes back as a :class:`~costbt_dsl.diagnostics.Diagnostic`.
``<include path>`` elements are followed recursively (relative to the including file; for a string,
relative to ``base_dir`` or the current directory, as BT.CPP does), cycles are reported (also those
through files of other syntaxes), and a file reached twice is read once. An included ``.yaml``,
``.yml`` or ``.cbt`` file is read by its own front end, as the YAML and DSL front ends do.

The ``<TreeNodesModel>`` entries costbt's XML writer adds (its own node types and the declared ROS
leaves, :func:`~costbt_dsl.ir.palette.generated_models`) are recognised and left out of the
document (:func:`~costbt_dsl.ir.palette.strip_generated_models`): an entry is the user's only when
it differs from the one costbt would write. A file costbt wrote that lost its ``costbt:`` elements (an
editor dropped them: a cost node names tasks none declares, or a ROS leaf's model outlived its
declaration) gets an XML053 warning.
"""

from __future__ import annotations

import os

from costbt_dsl.diagnostics import Diagnostic, SourceSpan, error, warning
from costbt_dsl.frontends._construct import paused_gc
from costbt_dsl.frontends._xmlbuild import DocumentBuilder, Session
from costbt_dsl.frontends._xmlsafe import MAX_INPUT_BYTES, parse_bytes
from costbt_dsl.frontends.includes import LOADING, cycle_message
from costbt_dsl.frontends.sources import remember_source
from costbt_dsl.frontends.text_input import internal_error, read_regular_file
from costbt_dsl.ir.document import Document, NodeModel, subtree_nodes
from costbt_dsl.ir.palette import strip_generated_models

__all__ = ["parse_xml_file", "parse_xml_string"]


def _read(path: str) -> tuple[bytes | None, str | None]:
    """The file's bytes (a regular file only: :func:`~costbt_dsl.frontends.text_input.read_regular_file`)."""
    return read_regular_file(path, MAX_INPUT_BYTES + 1)


def _parse(session: Session, data: bytes, path: str, base_dir: str, real: str | None) -> Document | None:
    parsed, diagnostics = parse_bytes(data, path)
    session.diagnostics.extend(diagnostics)
    if parsed is None:
        return None
    remember_source(path, parsed.text)
    if real is not None:
        session.stack.append(real)
        session.stack_paths.append(path)
    try:

        def load_include(joined: str, span: SourceSpan) -> Document | None:
            return _load_include(session, joined, span)

        with paused_gc(), LOADING.loading(real, path):
            document = DocumentBuilder(session, path, parsed, base_dir, load_include).build()
        if document is None:
            return None
        stripped = strip_generated_models(document)
        if document.models:
            session.diagnostics.extend(_lost_costbt_elements(document, stripped))
        return stripped
    finally:
        if real is not None:
            session.stack.pop()
            session.stack_paths.pop()


#: costbt's nodes that order their children by the tasks' costs.
_COST_NODES = frozenset({"SequenceCosts", "FallbackCosts"})
#: The port naming the ROS name in costbt's generated model of a declared ROS leaf, and its description.
_ROS_NAME_PORTS = {"action_name": "the action name", "service_name": "the service name", "topic_name": "the topic name"}
_LOST_HINT = (
    "an editor that keeps only BT.CPP elements (Groot2) may have dropped the costbt: elements (tasks, cost "
    "model, schedule, ROS leaves); restore them from version control or from the .yaml/.cbt source (costbt convert)"
)


def _looks_like_ros_leaf_model(model: NodeModel) -> bool:
    """True for an entry as costbt writes it for a declared ROS leaf (a port naming the ROS name, in its words)."""
    if model.kind not in ("action", "condition"):
        return False
    return any(
        p.direction == "input" and p.type == "std::string" and _ROS_NAME_PORTS.get(p.name) == p.description
        for p in model.ports
    )


def _lost_costbt_elements(read: Document, stripped: Document) -> list[Diagnostic]:
    """XML053 for a file costbt wrote whose ``costbt:`` elements are gone (an editor dropped them on save).

    Two signs: costbt's generated model of ``SequenceCosts``/``FallbackCosts`` is there (costbt writes
    it only into a document that uses the node) but no ``<costbt:Task>`` is declared (here or in an
    include) while such a node names tasks; or an entry is the one costbt writes for a declared ROS leaf
    and no leaf of that ID is declared. A hand-written file has neither, so it is never warned about.
    """
    out: list[Diagnostic] = []
    leaves = {leaf.id for leaf in stripped.ros_leaf_list()}
    for model in stripped.models:
        if model.id not in leaves and _looks_like_ros_leaf_model(model):
            msg = f"'{model.id}' has the model costbt writes for a declared ROS leaf, but no such leaf is declared: "
            out.append(warning("XML053", msg + _LOST_HINT, model.span))
    dropped = {m.id for m in read.models} - {m.id for m in stripped.models}
    if not dropped & _COST_NODES or stripped.task_list():
        return out
    for tree in stripped.trees:
        if tree.root is None:
            continue
        for node in subtree_nodes(tree.root)[0]:
            if node.id in _COST_NODES and node.attribute("tasks") is not None and node.attribute("costs") is None:
                msg = f"{node.id} '{node.instance_name}' names tasks but no <costbt:Task> is declared: "
                out.append(warning("XML053", msg + _LOST_HINT, node.span))
                return out
    return out


#: Included files with these extensions are read by their own front end, not as XML.
_OTHER_SYNTAXES = frozenset({".yaml", ".yml", ".cbt"})


def _load_include(session: Session, joined: str, span: SourceSpan) -> Document | None:
    real = os.path.realpath(joined)
    if real in LOADING.paths():  # every front end's files: a cycle may pass through YAML or DSL files
        session.report(error("XML022", cycle_message(LOADING.chain(real), joined), span))
        return None
    if real in session.loaded:
        return session.loaded[real]
    if os.path.splitext(joined)[1].lower() in _OTHER_SYNTAXES and os.path.isfile(joined):
        from costbt_dsl.frontends import load_document  # late: the package imports this module

        other, diagnostics = load_document(joined)
        session.diagnostics.extend(diagnostics)
        session.loaded[real] = other
        return other
    data, problem = _read(joined)
    if data is None:
        msg = f"cannot read included file '{joined}' ({problem}); the path is relative to the including file"
        session.report(error("XML021", msg, span))
        session.loaded[real] = None
        return None
    document = _parse(session, data, joined, os.path.dirname(joined) or ".", real)
    session.loaded[real] = document
    return document


def parse_xml_string(
    text: str | bytes, path: str = "<string>", base_dir: str | None = None
) -> tuple[Document | None, list[Diagnostic]]:
    """Parse BT.CPP XML given as text.

    Args:
        text: the document (bytes are read as UTF-8).
        path: the name diagnostics and spans use.
        base_dir: directory for relative ``<include path>``; default the current directory.

    Returns:
        The document (None when nothing usable could be read) and every diagnostic found.
    """
    session = Session()
    try:
        data = text.encode("utf-8", errors="surrogatepass") if isinstance(text, str) else bytes(text)
        directory = base_dir if base_dir is not None else os.getcwd()
        document = _parse(session, data, path, directory, None)
    except Exception as exc:  # noqa: BLE001 - a user's file must never crash the reader
        session.report(internal_error(path, exc))
        document = None
    return document, session.diagnostics


def parse_xml_file(path: str) -> tuple[Document | None, list[Diagnostic]]:
    """Parse a BT.CPP XML file and every file it includes.

    Args:
        path: the file; diagnostics use it as given.

    Returns:
        The document (None when the file could not be read or parsed) and every diagnostic found.
    """
    session = Session()
    try:
        data, problem = _read(path)
        if data is None:
            session.report(error("SRC001", f"cannot read file: {problem}", SourceSpan(path, 1, 1)))
            return None, session.diagnostics
        real = os.path.realpath(path)
        document = _parse(session, data, path, os.path.dirname(path) or ".", real)
        session.loaded[real] = document
    except Exception as exc:  # noqa: BLE001 - a user's file must never crash the reader
        session.report(internal_error(path, exc))
        document = None
    return document, session.diagnostics
