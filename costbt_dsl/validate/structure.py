"""Structure checks: node types exist, child counts fit their kind, nesting stays within BT.CPP's limits.

BT.CPP checks at load time that leaves have no children, decorators exactly one, controls at least one
(``TryCatch`` two) and ``<SubTree>`` none (BT101). It checks ``IfThenElse``/``WhileDoElse`` (2–3) and
``SwitchN`` (N+1) only when they tick; costbt reports those at load time too, under their own code
(BT102). Unknown IDs are errors (BT103) unless ``allow_unknown`` (BT104, one warning per ID). Two
``ReactiveSequence`` rules of BT.CPP's loader are mirrored: at most one ``AsyncSequence`` child (BT107),
and the 4.7+ quirk that rejects an explicit ``<Action ID=…>`` child, which costbt accepts with a warning
(BT106).
"""

from __future__ import annotations

from collections.abc import Iterator

from costbt_dsl.diagnostics import Diagnostic, error, warning
from costbt_dsl.ir.catalogue import V3_RENAMES, NodeSpec
from costbt_dsl.ir.document import Node
from costbt_dsl.validate._context import Context, TreeWalk, walk
from costbt_dsl.validate.suggest import did_you_mean
from costbt_dsl.validate.unknown import V3_REMOVED, valid_type_name

#: BT.CPP's limit on how deeply nodes nest inside one tree.
MAX_NESTING_DEPTH = 256

_REMOVED_HINT = {
    "ManualSelector": "BT.CPP v4 has no ManualSelector; use a Switch or Fallback",
}


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def _arity(node: Node, spec: NodeSpec) -> Diagnostic | None:
    n = len(node.children)
    lo, hi = spec.min_children, spec.max_children
    if lo <= n and (hi is None or n <= hi):
        return None
    if spec.tick_arity and n >= 1:
        want = f"exactly {lo}" if lo == hi else f"{lo} to {hi}"
        msg = f"{node.id} needs {want} children and has {n} (BT.CPP only notices when it ticks); add or remove children"
        return error("BT102", msg, node.span)
    if spec.kind in ("action", "condition"):
        msg = f"{node.id} is a leaf ({spec.kind}) and takes no children, but has {n}; move them under a control node"
    elif spec.kind == "decorator":
        msg = f"{node.id} is a decorator and takes exactly one child, but has {n}"
        msg += "; wrap them in a <Sequence>" if n > 1 else "; add the node it decorates"
    elif spec.kind == "subtree":
        msg = f"<SubTree> takes no children, but has {n}; put them in the tree it calls"
    else:
        want = f"at least {_plural(lo, 'child')}" if hi is None else f"{lo} to {hi} children"
        msg = f"{node.id} needs {want}, but has {n}"
    return error("BT101", msg, node.span)


def _unknown(ctx: Context, node: Node) -> Diagnostic:
    nid = node.id
    if nid in ctx.trees and node.syntax == "compact":
        msg = f"'{nid}' is a BehaviorTree ID, not a node type; call it with <SubTree ID=\"{nid}\"/>"
        return error("BT105", msg, node.span)
    if nid in V3_REMOVED:
        hint = _REMOVED_HINT.get(nid, "use a _failureIf/_successIf script or a Precondition instead")
        return error("BT103", f"{nid} was removed in BT.CPP v4; {hint}", node.span)
    if nid in V3_RENAMES:
        new = V3_RENAMES[nid]
        return error("BT103", f"{nid} is the BT.CPP v3 name of {new}; write <{new}> in a v4 file", node.span)
    hint = did_you_mean(nid, ctx.catalogue)
    if not hint:
        hint = (
            ": implement it in Python and load it (--nodes PKG_OR_FILE, or an installed node package), "
            "declare it in <TreeNodesModel>, or pass --allow-unknown to accept unknown leaves"
        )
    return error("BT103", f"unknown node type '{nid}'{hint}", node.span)


def _reactive_sequence(node: Node) -> list[Diagnostic]:
    out: list[Diagnostic] = []
    for child in node.children:
        if child.syntax == "explicit" and child.tag != "SubTree":
            msg = (
                f'BT.CPP 4.7+ fails to load <{child.tag} ID="{child.id}"> directly under ReactiveSequence '
                f'("Unknown node type: {child.tag}"); write <{child.id}/> instead'
            )
            out.append(warning("BT106", msg, child.span))
    asyncs = sum(1 for c in node.children if c.id == "AsyncSequence")
    if asyncs > 1:
        msg = f"ReactiveSequence has {asyncs} AsyncSequence children; BT.CPP allows at most one"
        out.append(error("BT107", msg, node.span))
    return out


def _shallow_nodes(w: TreeWalk, out: list[Diagnostic]) -> Iterator[Node]:
    """The nodes of ``w`` nested at most :data:`MAX_NESTING_DEPTH` deep; BT108 goes to ``out`` when
    the first deeper node is passed (so it lands among the other diagnostics in document order)."""
    if w.depth <= MAX_NESTING_DEPTH:
        yield from w.nodes
        return
    reported = False
    for node, _parent, depth in walk(w.nodes[0]):
        if depth <= MAX_NESTING_DEPTH:
            yield node
        elif not reported:
            reported = True
            msg = f"tree '{w.tree.id}' nests nodes more than {MAX_NESTING_DEPTH} levels deep; split it into SubTrees"
            out.append(error("BT108", msg, node.span))


def _first_use(ctx: Context, node: Node, out: list[Diagnostic]) -> NodeSpec | str:
    """What ``node.id`` alone decides, worked out at its first use: its spec, or ``"invalid"`` (BT109)
    or ``"unknown"`` (BT103/BT105) for every node of that ID. BT104 is reported here, once per ID."""
    nid = node.id
    if nid == "SubTree":
        return ctx.specs.get("SubTree") or "no spec"
    if not valid_type_name(nid) and nid not in ctx.known_specs:
        return "invalid"
    spec = ctx.specs.get(nid)
    if spec is None:
        return "unknown"
    if nid in ctx.permissive and nid not in ctx.silent:
        msg = (
            f"unknown node type '{nid}' accepted as a permissive {spec.kind} (--allow-unknown); "
            "declare it in <TreeNodesModel> to check its ports"
        )
        out.append(warning("BT104", msg + did_you_mean(nid, ctx.known, 0.9), node.span))
    return spec


def check_structure(ctx: Context) -> list[Diagnostic]:
    """Node types, child counts, ReactiveSequence rules and nesting depth of every tree."""
    out: list[Diagnostic] = []
    verdicts: dict[str, NodeSpec | str] = {}  # node ID → what _first_use decided
    for w in ctx.walks:
        for node in _shallow_nodes(w, out):
            nid = node.id
            if not nid:
                continue
            verdict = verdicts.get(nid)
            if verdict is None:
                verdict = verdicts[nid] = _first_use(ctx, node, out)
            if isinstance(verdict, str):
                if verdict == "invalid":
                    msg = f"'{nid}' is not a valid node type name (no spaces, '.', ':', '/' …, not 'Root'); rename it"
                    out.append(error("BT109", msg, node.span))
                elif verdict == "unknown":
                    out.append(_unknown(ctx, node))
                continue
            n = len(node.children)
            if n < verdict.min_children or (verdict.max_children is not None and n > verdict.max_children):
                if (d := _arity(node, verdict)) is not None:
                    out.append(d)
            if nid == "ReactiveSequence":
                out.extend(_reactive_sequence(node))
    return out
