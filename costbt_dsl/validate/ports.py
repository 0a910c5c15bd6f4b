"""Port checks: names, literal values, blackboard references and entry types (§A.5).

For a node with a known spec (SubTree remappings are :mod:`.subtrees`' job):

* an attribute with a port name must be a port of the type (PORT201, as BT.CPP's loader);
* a literal on an int/unsigned/double/bool/NodeStatus port must convert (PORT203); like BT.CPP, only a
  value that starts with ``{`` and ends with ``}`` counts as a reference here, so ``" {n}"`` fails;
* a required input port that is not set is a warning (PORT202): BT.CPP loads the tree and the node fails
  when it ticks (``Script``/``ScriptCondition``/``Precondition`` are stricter, see :mod:`.scripts`);
* suspicious references are warnings (PORT204 ``{}``, ``{ key }``, unbalanced braces; PORT205 ``@key``
  without braces);
* two strongly typed ports of different types on one entry are an error (PORT206), as BT.CPP reports
  when it creates the entries: the first port that names a key sets its type, a ``string`` entry accepts
  any later type. Scope: one tree's own keys, and ``@key`` (root) keys across all trees (costbt does not
  follow remapping through SubTrees for this check).

Attributes that are not port names are ignored by BT.CPP; costbt warns (PORT207) unless they start with
``_`` (editor metadata) or carry a namespace prefix. ``_autoremap`` outside a SubTree is ignored (PORT208).
``<TreeNodesModel>`` port names must be valid port names (PORT209 for SubTree models, which BT.CPP
checks; PORT210 for node models).
"""

from __future__ import annotations

import re

from costbt_dsl.diagnostics import Diagnostic, error, warning
from costbt_dsl.ir.catalogue import NodeSpec, PortSpec
from costbt_dsl.ir.document import AUTOREMAP, SCRIPT_ATTRIBUTES, Attribute, is_port_name
from costbt_dsl.runtime.convert import ConversionError, convert
from costbt_dsl.validate._context import Context, TreeWalk, where
from costbt_dsl.validate.scripts import SCRIPT_PORTS
from costbt_dsl.validate.suggest import did_you_mean

#: Port types whose literals BT.CPP test-converts at load time.
CONVERTED_TYPES = frozenset({"int", "unsigned", "double", "bool", "NodeStatus"})
_RESERVED = frozenset({"name", "ID", AUTOREMAP}) | SCRIPT_ATTRIBUTES
_ROOT_KEY = re.compile(r"@[A-Za-z_][A-Za-z0-9_]*\Z")


def is_raw_reference(value: str) -> bool:
    """BT.CPP's load-time test before converting a literal: ``{`` first, ``}`` last, 3+ characters."""
    return len(value) >= 3 and value[0] == "{" and value[-1] == "}"


def remapped_key(port: str, value: str) -> str | None:
    """The blackboard key a port value refers to (``{key}`` trimmed, ``{=}``/``=`` → the port's name)."""
    if value in ("{=}", "="):
        return port
    t = value.strip(" ")
    if len(t) >= 3 and t[0] == "{" and t[-1] == "}":
        return t[1:-1]
    return None


def reference_warning(attribute: Attribute) -> Diagnostic | None:
    """A warning for a value that looks like a malformed blackboard reference, if it does."""
    value = attribute.value
    t = value.strip(" ")
    name = attribute.name
    if t.startswith("json:"):
        return None
    if t.startswith("{") and t.endswith("}") and not t[1:-1].strip():
        msg = f'{name}="{value}" is an empty blackboard reference; write {{key}} or {{=}}'
        return warning("PORT204", msg, attribute.span)
    if t.startswith("{") and t.endswith("}") and len(t) >= 3:
        key = t[1:-1]
        if key != key.strip():
            msg = f"{name}=\"{value}\" refers to the key '{key}' with spaces; write {{{key.strip()}}}"
            return warning("PORT204", msg, attribute.span)
        if "{" in key or "}" in key:
            msg = f'{name}="{value}" has nested or unbalanced braces; a reference is one {{key}}'
            return warning("PORT204", msg, attribute.span)
        if key == "@":
            return warning("PORT204", f'{name}="{value}" names no root key; write {{@key}}', attribute.span)
        return None
    if t.startswith("{") != t.endswith("}"):
        msg = f'{name}="{value}" has unbalanced braces and is read as literal text; write {{key}} for a reference'
        return warning("PORT204", msg, attribute.span)
    if _ROOT_KEY.match(t):
        msg = f'{name}="{value}" is literal text; to read the root blackboard entry write {{{t}}}'
        return warning("PORT205", msg, attribute.span)
    return None


def _required_inputs(spec: NodeSpec, node_id: str) -> tuple[PortSpec, ...]:
    """The ports of ``spec`` whose absence is PORT202 (the script nodes' script port is :mod:`.scripts`')."""
    if spec.free_ports:
        return ()
    return tuple(
        p for p in spec.ports if p.required and p.direction != "output" and SCRIPT_PORTS.get(node_id) != p.name
    )


def _port_attributes(ctx: Context) -> list[Diagnostic]:
    out: list[Diagnostic] = []
    required: dict[str, tuple[PortSpec, ...] | None] = {}  # node ID → required inputs, None: not checked
    for node in ctx.nodes():
        nid = node.id
        if nid in required:
            needed = required[nid]
        else:
            spec = ctx.specs.get(nid) if nid and nid != "SubTree" else None
            needed = required[nid] = _required_inputs(spec, nid) if spec is not None else None
        if needed is None or (not needed and not node.attributes):
            continue
        spec = ctx.specs[nid]
        written: set[str] = set()
        for a in node.attributes:
            if a.name in SCRIPT_ATTRIBUTES:
                continue
            if a.name == AUTOREMAP:
                out.append(
                    warning("PORT208", f"{AUTOREMAP} only applies to <SubTree>; it is ignored on {node.id}", a.span)
                )
                continue
            if not is_port_name(a.name):
                if not a.name.startswith("_") and ":" not in a.name:
                    msg = (
                        f"attribute '{a.name}' is not a valid port name (a letter first; no spaces, '.', ':' …), "
                        "so BT.CPP ignores it; rename it"
                    )
                    out.append(warning("PORT207", msg, a.span))
                continue
            written.add(a.name)
            port = spec.port(a.name)
            if port is None:
                if not spec.free_ports:
                    names = [p.name for p in spec.ports]
                    hint = did_you_mean(a.name, names) or (
                        "; its ports are " + ", ".join(names) if names else f"; {node.id} has no ports"
                    )
                    out.append(error("PORT201", f"{node.id} has no port named '{a.name}'{hint}", a.span))
                continue
            if port.type in CONVERTED_TYPES and not is_raw_reference(a.value):
                try:
                    convert(a.value, port.type)
                except ConversionError as exc:
                    shown = a.value if len(a.value) <= 40 else f"{a.value[:37]}..."  # a 5000-digit value, say
                    msg = f'{node.id}.{a.name}="{shown}" cannot be converted to {port.type}: {exc}'
                    if remapped_key(a.name, a.value) is not None:
                        msg += " (remove the spaces around the braces)"
                    out.append(error("PORT203", msg, a.span))
                    continue
            if (w := reference_warning(a)) is not None:
                out.append(w)
        for port in needed:
            if port.name not in written:
                msg = (
                    f"{node.id} is missing its required port '{port.name}': BT.CPP loads the tree "
                    f'but the node fails when it ticks; set {port.name}="…"'
                )
                out.append(warning("PORT202", msg, node.span))
    return out


def _type_conflicts(ctx: Context) -> list[Diagnostic]:
    out: list[Diagnostic] = []
    root_scope: dict[str, tuple[str, str, Attribute]] = {}
    for w in ctx.walks:
        out.extend(_tree_conflicts(ctx, w, root_scope))
    return out


def _tree_conflicts(ctx: Context, w: TreeWalk, root_scope: dict[str, tuple[str, str, Attribute]]) -> list[Diagnostic]:
    out: list[Diagnostic] = []
    scope: dict[str, tuple[str, str, Attribute]] = {}
    for node in w.nodes:
        if not node.attributes or node.id == "SubTree":
            continue
        spec = ctx.specs.get(node.id)
        if spec is None:
            continue
        for a in node.attributes:
            port = spec.port(a.name) if is_port_name(a.name) else None
            if port is None:
                continue
            key = remapped_key(a.name, a.value)
            if key is None:
                continue
            table = root_scope if key.startswith("@") else scope
            entry = key[1:] if key.startswith("@") else key
            previous = table.get(entry)
            if previous is None:
                table[entry] = (port.type, f"{node.id}.{a.name}", a)
                continue
            first_type, first_port, first_attr = previous
            if first_type in ("any", "string") or port.type == "any" or first_type == port.type:
                continue
            msg = (
                f"{{{key}}} is used as {port.type} by {node.id}.{a.name} but was created as {first_type} by "
                f"{first_port} at {where(first_attr.span)}; BT.CPP refuses two types on one entry: use another key"
            )
            out.append(error("PORT206", msg, a.span))
    return out


def _model_ports(ctx: Context) -> list[Diagnostic]:
    out: list[Diagnostic] = []
    for doc in ctx.documents:
        for model in doc.models:
            for port in model.ports:
                if is_port_name(port.name) and port.name not in _RESERVED:
                    continue
                reason = "is reserved" if port.name in _RESERVED else "is not a valid port name"
                msg = f"port '{port.name}' of model '{model.id}' {reason} (a letter first; no spaces, '.', ':' …)"
                if model.kind == "subtree":
                    out.append(error("PORT209", msg + "; BT.CPP refuses it: rename it", port.span))
                else:
                    out.append(warning("PORT210", msg + "; no attribute can set it: rename it", port.span))
    return out


def check_ports(ctx: Context) -> list[Diagnostic]:
    """Every port check of this module."""
    return _port_attributes(ctx) + _type_conflicts(ctx) + _model_ports(ctx)
