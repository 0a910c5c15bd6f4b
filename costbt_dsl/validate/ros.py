"""Checks of the ROS leaves a document declares (``docs/ros2-leaves.md``; codes ``ROS1xx``).

What can be checked without the interface files is checked here: the kind, the ID (valid, declared
once, not a built-in or registered node, a tree or a ``<TreeNodesModel>`` entry), the ROS name and
interface type syntax, each option (known for the kind, a number of seconds, a QoS profile), each
port mapping (a valid port name, mapped once, a role the kind has, a field path) and the interface
settings. The checks against the interface types (a field that does not exist, a field of the wrong
type) need the types: they are the ros2 backend's ``costbt_backends.ros2.declared.check_types``, called
when that module is installed, with the settings' folders and the ``--interfaces`` folders.
"""

from __future__ import annotations

import importlib
import math
import os
import re
from collections.abc import Sequence
from typing import Any

from costbt_dsl.diagnostics import Diagnostic, SourceSpan, error
from costbt_dsl.ir.document import Document, is_model_name, is_port_name
from costbt_dsl.ir.ros import (
    DISTROS,
    NAME_KEYS,
    NUMBER_OPTIONS,
    QOS_PROFILES,
    ROS_KINDS,
    ROS_OPTIONS,
    RosLeaf,
    RosSettings,
)
from costbt_dsl.validate._context import Context, where
from costbt_dsl.validate.suggest import did_you_mean

__all__ = ["check_ros", "check_ros_types", "field_path_problem", "ros_name_problem", "type_problem"]

#: The module holding the type checks (in the ros2 backend); absent, they are skipped.
TYPE_CHECKS_MODULE = "costbt_backends.ros2.declared"

_TOKEN = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_FIELD_SEGMENT = re.compile(r"[A-Za-z][A-Za-z0-9_]*(?:\[[0-9]+\])?\Z")
_PACKAGE = re.compile(r"[a-z][a-z0-9_]*\Z")
_TYPE_NAME = re.compile(r"[A-Z][A-Za-z0-9]*\Z")
_TYPE_FOLDER = {"action": "action", "service": "srv", "publisher": "msg", "subscriber": "msg"}
_RESERVED_PORTS = frozenset({"name", "ID"})
#: Which roles each kind allows.
_ROLES = {
    "action": ("input", "output", "feedback"),
    "service": ("input", "output"),
    "publisher": ("input",),
    "subscriber": ("output",),
}
_ROLE_WORDS = {"input": "an input", "output": "an output", "feedback": "a feedback"}


def ros_name_problem(name: str) -> str | None:
    """Why ``name`` is not a ROS 2 topic, service or action name (None when it is one).

    ROS 2's rules: tokens of letters, digits and underscores separated by ``/``, a token does not
    start with a digit, no empty token (``//``), no ``__``, no trailing ``/``; ``/`` first makes it
    absolute, ``~/`` first private; otherwise it is relative to the node's namespace.
    """
    if not name:
        return "is empty"
    if name != name.strip():
        return "has blanks around it"
    body = name
    if body.startswith("~"):
        if body == "~":
            return None
        if not body.startswith("~/"):
            return "may have '~' only as '~/' at its start"
        body = body[2:]
    elif body.startswith("/"):
        body = body[1:]
    if not body:
        return None if name == "/" else "ends with '/'"
    if body.endswith("/"):
        return "ends with '/'"
    if "__" in body:
        return "has '__' (ROS 2 does not allow a double underscore)"
    for token in body.split("/"):
        if not token:
            return "has an empty part ('//')"
        if token[0].isdigit():
            return f"has the part '{token}', which starts with a digit"
        if not _TOKEN.match(token):
            return f"has the part '{token}' (letters, digits and '_' only)"
    return None


def type_problem(kind: str, type_text: str) -> str | None:
    """Why ``type_text`` is not an interface type of a ``kind`` leaf (None when its syntax is right)."""
    folder = _TYPE_FOLDER.get(kind, "msg")
    want = f"'pkg/{folder}/Name' or 'pkg/Name'"
    parts = type_text.split("/")
    if len(parts) not in (2, 3) or not all(parts):
        return f"is not an interface type (write {want})"
    if not _PACKAGE.match(parts[0]):
        return f"has the package '{parts[0]}' (lower case letters, digits and '_', a letter first)"
    if not _TYPE_NAME.match(parts[-1]):
        return f"has the type name '{parts[-1]}' (CamelCase: a capital letter first, letters and digits)"
    if len(parts) == 3 and parts[1] != folder:
        article = "an" if kind[:1] in "aeiou" else "a"
        return f"is a '{parts[1]}' type; {article} {kind} leaf needs {_quoted_article(folder)} type ({want})"
    return None


def _quoted_article(word: str) -> str:
    """``an 'action'``, ``a 'srv'``, ``a 'msg'``."""
    return f"{'an' if word[:1] in 'aeiou' else 'a'} '{word}'"


def field_path_problem(path: str) -> str | None:
    """Why ``path`` is not a dotted field path (``pose.pose.position.x``, ``poses[0].header``)."""
    if not path:
        return "is empty"
    for segment in path.split("."):
        if not _FIELD_SEGMENT.match(segment):
            return f"has the part '{segment}' (a field name: letters, digits and '_', optionally '[index]')"
    return None


def _number_problem(text: str) -> str | None:
    try:
        value = float(text.strip())
    except ValueError:
        return "is not a number of seconds"
    if not math.isfinite(value) or value < 0:
        return "must be a number of seconds, at least 0"
    return None


class _Checker:
    def __init__(self, ctx: Context) -> None:
        self.ctx = ctx
        self.out: list[Diagnostic] = []

    def report(self, code: str, message: str, span: SourceSpan | None) -> None:
        self.out.append(error(code, message, span if span is not None else self.ctx.document.span))

    def run(self) -> list[Diagnostic]:
        first: dict[str, RosLeaf] = {}
        for doc in self.ctx.documents:
            if doc.ros_settings is not None:
                self.settings(doc.ros_settings)
            for leaf in doc.ros_leaves:
                self.leaf(leaf, first)
        return self.out

    def settings(self, settings: RosSettings) -> None:
        if settings.distro is not None and settings.distro not in DISTROS:
            hint = did_you_mean(settings.distro, DISTROS, 0.5)
            msg = f"distro '{settings.distro}' is not one costbt knows (known: {', '.join(DISTROS)}){hint}"
            self.report("ROS408", msg, settings.field_span("distro"))
        for folder in settings.interfaces:
            if not folder.strip():
                self.report("ROS408", "an interface folder in path is empty", settings.field_span("path"))

    def leaf(self, leaf: RosLeaf, first: dict[str, RosLeaf]) -> None:
        self.identity(leaf, first)
        if leaf.kind not in ROS_KINDS:
            hint = did_you_mean(leaf.kind, ROS_KINDS, 0.5)
            msg = f"'{leaf.kind}' is not a ROS leaf kind (known: {', '.join(ROS_KINDS)}){hint}"
            self.report("ROS401", msg, leaf.span)
            return
        what = f"ROS {leaf.kind} '{leaf.id}'"
        name_key = NAME_KEYS[leaf.kind]
        problem = ros_name_problem(leaf.ros_name)
        if problem is not None:
            self.report("ROS405", f"{name_key} '{leaf.ros_name}' of {what} {problem}", leaf.field_span("ros_name"))
        problem = type_problem(leaf.kind, leaf.type)
        if problem is not None:
            self.report("ROS406", f"type '{leaf.type}' of {what} {problem}", leaf.field_span("type"))
        self.options(leaf, what)
        self.ports(leaf, what, name_key)

    def identity(self, leaf: RosLeaf, first: dict[str, RosLeaf]) -> None:
        span = leaf.field_span("id")
        if not is_model_name(leaf.id):
            self.report("ROS402", f"'{leaf.id}' is not a valid node ID for a declared ROS leaf", span)
            return
        earlier = first.get(leaf.id)
        if earlier is not None:
            at = f" (first at {where(earlier.span)})" if earlier.span is not None else ""
            self.report("ROS403", f"ROS leaf '{leaf.id}' is declared twice{at}; keep one", span)
            return
        first[leaf.id] = leaf
        given = self.ctx.given
        if given is not None and leaf.id in given and given[leaf.id].origin != "backend":
            spec = given[leaf.id]
            what = "a built-in node" if spec.origin in ("builtin", "costbt") else f"a node type ({spec.origin})"
            self.report("ROS404", f"ROS leaf '{leaf.id}' has the ID of {what}; choose another ID", span)
        elif leaf.id in self.ctx.trees:
            tree = self.ctx.trees[leaf.id]
            msg = f"ROS leaf '{leaf.id}' has the ID of a tree (at {where(tree.span)}); choose another ID"
            self.report("ROS404", msg, span)
        else:
            model = next((m for m in self.ctx.document.model_list() if m.id == leaf.id), None)
            if model is not None:
                msg = (
                    f"ROS leaf '{leaf.id}' is also a <TreeNodesModel> entry (at {where(model.span)}); "
                    "the declaration is the model: remove the entry"
                )
                self.report("ROS404", msg, span)

    def options(self, leaf: RosLeaf, what: str) -> None:
        known = ROS_OPTIONS[leaf.kind]
        for name, value in leaf.options:
            span = leaf.field_span(name)
            if name not in known:
                hint = did_you_mean(name, known, 0.6)
                others = [kind for kind, opts in ROS_OPTIONS.items() if name in opts]
                elsewhere = f"; it is an option of {' and '.join(others)} leaves" if others else ""
                msg = f"{what} has no option '{name}' (known: {', '.join(known)}){hint}{elsewhere}"
                self.report("ROS407", msg, span)
                continue
            problem: str | None = None
            if name in NUMBER_OPTIONS:
                problem = _number_problem(value)
            elif name == "qos":
                if value not in QOS_PROFILES:
                    problem = f"is not a QoS profile (known: {', '.join(QOS_PROFILES)})" + did_you_mean(
                        value, QOS_PROFILES, 0.5
                    )
            elif name == "success_field":
                problem = field_path_problem(value)
            if problem is not None:
                self.report("ROS408", f"{name} '{value}' of {what} {problem}", span)

    def ports(self, leaf: RosLeaf, what: str, name_key: str) -> None:
        seen: dict[str, SourceSpan | None] = {}
        allowed = _ROLES[leaf.kind]
        for m in leaf.ports:
            port_span = m.field_span("port")
            if not is_port_name(m.port) or m.port in _RESERVED_PORTS:
                reason = "is reserved" if m.port in _RESERVED_PORTS else "is not a valid port name"
                msg = f"port '{m.port}' of {what} {reason} (BT.CPP: a letter first, no blanks or <>&\"'/\\:*?|.)"
                self.report("ROS409", msg, port_span)
            elif m.port == name_key:
                msg = f"port '{m.port}' of {what} is the port that names the {leaf.kind}'s ROS name; map another port"
                self.report("ROS410", msg, port_span)
            elif m.port in seen:
                earlier = seen[m.port]
                at = f" (first at {where(earlier)})" if earlier is not None else ""
                self.report("ROS410", f"port '{m.port}' of {what} is mapped twice{at}; keep one", port_span)
            else:
                seen[m.port] = port_span
            if m.role not in allowed:
                roles = ", ".join(allowed)
                article = "an" if leaf.kind[:1] in "aeiou" else "a"
                role_word = _ROLE_WORDS.get(m.role, m.role)
                msg = f"{what} cannot have {role_word} port ('{m.port}'): {article} {leaf.kind} has {roles}"
                self.report("ROS411", msg, m.span)
            elif m.default is not None and m.role != "input":
                msg = f"port '{m.port}' of {what} is {_ROLE_WORDS[m.role]} port: only an input has a default"
                self.report("ROS411", msg, m.field_span("default"))
            problem = field_path_problem(m.field)
            if problem is not None:
                self.report("ROS412", f"field '{m.field}' of port '{m.port}' ({what}) {problem}", m.field_span("field"))


def check_ros(ctx: Context) -> list[Diagnostic]:
    """The syntax-level checks of every declared ROS leaf and interface setting (see the module docstring)."""
    if not any(doc.ros_leaves or doc.ros_settings is not None for doc in ctx.documents):
        return []
    return _Checker(ctx).run()


def check_ros_types(document: Document, extra_interfaces: Sequence[str] = ()) -> list[Diagnostic]:
    """The checks against the interface types, by the ros2 backend when it is installed.

    Calls ``costbt_backends.ros2.declared.check_types(leaves, settings, base_dir)`` with every
    declared leaf (includes first), the settings (the document's, with ``extra_interfaces`` added to
    its folders) and the document's folder; returns ``[]`` when the module is not there or the
    document declares no leaf.
    """
    leaves = document.ros_leaf_list()
    if not leaves:
        return []
    try:
        module: Any = importlib.import_module(TYPE_CHECKS_MODULE)
    except ModuleNotFoundError:
        return []
    settings = _settings_of(document)
    if settings is not None and settings.distro is not None and settings.distro not in DISTROS:
        # Reported by check_ros (ROS408); the types are read for the default distribution meanwhile.
        settings = RosSettings(settings.interfaces, None, settings.span, settings.field_spans)
    if extra_interfaces:
        base = settings or RosSettings()
        # Extra folders are given on the command line: absolute, so the base directory does not move them.
        folders = tuple(os.path.abspath(f) for f in extra_interfaces)
        settings = RosSettings(base.interfaces + folders, base.distro, base.span, base.field_spans)
    base_dir = os.path.dirname(document.path) or "."
    found: list[Diagnostic] = module.check_types(leaves, settings, base_dir)
    return list(found)


def _settings_of(document: Document) -> RosSettings | None:
    """The document's interface settings, else those of the first included document that has some.

    An included document's folders are relative to its own folder: they are made absolute here, so
    the base directory (the top document's folder) does not move them.
    """
    if document.ros_settings is not None:
        return document.ros_settings
    for doc in document.all_documents():
        settings = doc.ros_settings
        if settings is not None:
            here = os.path.dirname(os.path.abspath(doc.path))
            folders = tuple(os.path.join(here, f) for f in settings.interfaces)
            return RosSettings(folders, settings.distro, settings.span, settings.field_spans)
    return None
