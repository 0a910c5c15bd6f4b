"""SubTree checks: the called tree exists, no recursion, remappings are well formed (§A.2, §A.7).

* ``<SubTree ID>`` must name a defined tree (SUB301, with the closest ID suggested) and not a node type
  (SUB308, as BT.CPP);
* no tree may call itself, directly or through others (SUB302, the cycle in the message), and calls may
  nest at most 256 deep (SUB303, costbt's own limit: BT.CPP bounds only a tree's node nesting);
* remapping attributes must be valid port names (SUB304; BT.CPP silently drops them, which loses the
  remapping, so costbt refuses them; ``_``-prefixed editor attributes such as ``_collapsed`` are fine);
* ``_autoremap`` must be a bool (SUB305);
* a port of the tree's ``<TreeNodesModel><SubTree>`` model that has no default must be remapped unless
  ``_autoremap`` is on (SUB306, as BT.CPP);
* two SubTree calls with the same ``name`` in one tree give the same instance path (SUB307, as BT.CPP);
* a tree may expand to at most 100,000 node instances, its SubTree calls expanded as the runtime expands
  them (SUB309, costbt's own limit: 31 trees each calling the next four times are a small file that
  expands to 4^30 instances, which no run or compile could finish). The error is located at the
  SubTree call whose expansion crosses the limit, in the innermost tree that crosses it.
"""

from __future__ import annotations

from costbt_dsl.diagnostics import Diagnostic, error
from costbt_dsl.ir.document import AUTOREMAP, SCRIPT_ATTRIBUTES, Node, TreeDef, is_port_name
from costbt_dsl.runtime.convert import ConversionError, parse_bool
from costbt_dsl.validate._context import Context, where
from costbt_dsl.validate.ports import reference_warning
from costbt_dsl.validate.suggest import did_you_mean

#: How deeply SubTree calls may nest.
MAX_SUBTREE_DEPTH = 256
#: How many node instances one tree may expand to, SubTree calls expanded (the SubTree nodes count too).
MAX_TREE_INSTANCES = 100_000


def _check_call(ctx: Context, tree_id: str, node: Node) -> list[Diagnostic]:
    out: list[Diagnostic] = []
    sid = node.subtree_id or ""
    if sid in ctx.known and ctx.known[sid].origin != "backend":  # a backend's leaf gives way to a tree
        msg = f'<SubTree ID="{sid}"> uses the name of the node type {sid}, which BT.CPP refuses; call a tree'
        out.append(error("SUB308", msg, node.span))
    elif sid not in ctx.trees:
        hint = (
            did_you_mean(sid, (t for t in ctx.trees if t != tree_id))
            or ": define it here or <include> the file that does"
        )
        out.append(error("SUB301", f"SubTree calls tree '{sid}', which is not defined{hint}", node.span))
    autoremap = False
    remapped: set[str] = set()
    for a in node.attributes:
        if a.name == AUTOREMAP:
            try:
                autoremap = parse_bool(a.value)
            except ConversionError:
                msg = f'{AUTOREMAP}="{a.value}" is not a bool; write {AUTOREMAP}="true" or "false"'
                out.append(error("SUB305", msg, a.span))
            continue
        if a.name in SCRIPT_ATTRIBUTES or a.name.startswith("_") or ":" in a.name:
            continue
        if not is_port_name(a.name):
            msg = (
                f"remapping '{a.name}' is not a valid port name (a letter first; no spaces, '.', ':' …); "
                "BT.CPP would silently drop it: rename the port"
            )
            out.append(error("SUB304", msg, a.span))
            continue
        remapped.add(a.name)
        if (w := reference_warning(a)) is not None:
            out.append(w)
    model = ctx.subtree_models.get(sid)
    if model and not autoremap:
        for port in model.values():
            if port.name not in remapped and not port.default:
                msg = (
                    f"SubTree '{sid}' declares the port '{port.name}' without a default in <TreeNodesModel> "
                    f'({where(port.span)}), so it must be remapped: add {port.name}="{{…}}" or _autoremap="true"'
                )
                out.append(error("SUB306", msg, node.span))
    return out


def _duplicate_paths(tree: TreeDef, calls: list[Node]) -> list[Diagnostic]:
    out: list[Diagnostic] = []
    seen: dict[str, Node] = {}
    for node in calls:
        if node.name is None:
            continue
        if node.name in seen:
            msg = (
                f"two SubTree calls in tree '{tree.id}' are named '{node.name}' (the other at "
                f"{where(seen[node.name].span)}), so their paths collide; give each a unique name"
            )
            out.append(error("SUB307", msg, node.span))
        else:
            seen[node.name] = node
    return out


def _recursion_and_depth(ctx: Context) -> list[Diagnostic]:
    """Cycles among trees (each reported once, where it closes) and chains of calls deeper than allowed."""
    out: list[Diagnostic] = []
    calls_of = {id(w.tree): w.calls for w in ctx.walks}
    calls = {tid: [n for n in calls_of[id(tree)] if n.subtree_id in ctx.trees] for tid, tree in ctx.trees.items()}
    height: dict[str, int] = {}
    on_stack: set[str] = set()
    called = {n.subtree_id for nodes in calls.values() for n in nodes}
    for start in ctx.trees:
        if start in height:
            continue
        path: list[str] = [start]
        on_stack.add(start)
        iterators = [iter(calls[start])]
        best = {start: 0}
        while iterators:
            current = path[-1]
            node = next(iterators[-1], None)
            if node is None:
                iterators.pop()
                path.pop()
                on_stack.discard(current)
                height[current] = best[current] + 1
                if path:
                    best[path[-1]] = max(best[path[-1]], height[current])
                continue
            target = node.subtree_id or ""
            if target in on_stack:
                cycle = path[path.index(target) :] + [target]
                msg = f"recursive SubTree: {' → '.join(cycle)}; a tree cannot call itself, directly or indirectly"
                out.append(error("SUB302", msg, node.span))
                continue
            if target in height:
                best[current] = max(best[current], height[target])
                continue
            path.append(target)
            on_stack.add(target)
            best[target] = 0
            iterators.append(iter(calls[target]))
    for tid, tree in ctx.trees.items():
        if height.get(tid, 0) > MAX_SUBTREE_DEPTH and tid not in called:
            msg = f"tree '{tid}' nests SubTree calls {height[tid]} deep; costbt allows {MAX_SUBTREE_DEPTH}"
            out.append(error("SUB303", msg, tree.span))
    return out


def _expanded_sizes(ctx: Context) -> dict[str, int]:
    """Every tree's node count with its SubTree calls expanded, saturated at ``MAX_TREE_INSTANCES + 1``.

    A call that closes a cycle (SUB302) or names no tree (SUB301) counts as its one SubTree node. Each
    tree is sized once, after the trees it calls, without recursion.
    """
    walks = {id(w.tree): w for w in ctx.walks}
    cap = MAX_TREE_INSTANCES + 1
    size: dict[str, int] = {}
    on_stack: set[str] = set()
    for start in ctx.trees:
        stack = [start]
        while stack:
            tid = stack[-1]
            if tid in size:
                stack.pop()
                continue
            on_stack.add(tid)
            w = walks[id(ctx.trees[tid])]
            pending = [
                t for n in w.calls if (t := n.subtree_id or "") in ctx.trees and t not in size and t not in on_stack
            ]
            if pending:
                stack.extend(dict.fromkeys(pending))
                continue
            total = len(w.nodes)
            for n in w.calls:
                total = min(cap, total + size.get(n.subtree_id or "", 0))
            size[tid] = total
            on_stack.discard(tid)
            stack.pop()
    return size


def _instance_limit(ctx: Context) -> list[Diagnostic]:
    """SUB309 at the call that makes a tree cross the instance limit, for the innermost trees that cross it."""
    out: list[Diagnostic] = []
    size = _expanded_sizes(ctx)
    walks = {id(w.tree): w for w in ctx.walks}
    for tid, tree in ctx.trees.items():
        w = walks[id(tree)]
        inner = (size.get(n.subtree_id or "", 0) for n in w.calls)
        if size[tid] <= MAX_TREE_INSTANCES or max(inner, default=0) > MAX_TREE_INSTANCES:
            continue  # within the limit, or a tree it calls crosses it already (reported there)
        total = len(w.nodes)
        for node in w.calls:
            total += size.get(node.subtree_id or "", 0)
            if total > MAX_TREE_INSTANCES:
                msg = (
                    f"tree '{tid}' expands to more than {MAX_TREE_INSTANCES:,} node instances once its SubTree "
                    f"calls are expanded (this call of '{node.subtree_id}' crosses the limit); costbt allows "
                    f"{MAX_TREE_INSTANCES:,}: call fewer trees, or fewer times"
                )
                out.append(error("SUB309", msg, node.span))
                break
    return out


def check_subtrees(ctx: Context) -> list[Diagnostic]:
    """Every SubTree check of this module."""
    out: list[Diagnostic] = []
    for w in ctx.walks:
        for node in w.calls:
            out.extend(_check_call(ctx, w.tree.id, node))
        out.extend(_duplicate_paths(w.tree, w.calls))
    recursion = _recursion_and_depth(ctx)
    out.extend(recursion)
    if not recursion:  # a cycle has no finite expansion: SUB302 says so
        out.extend(_instance_limit(ctx))
    return out
