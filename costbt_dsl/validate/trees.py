"""Tree-level checks: tree IDs and which tree is the main one (§A.1, §A.2).

Tree IDs follow BT.CPP 4.8.4's model-name rule (BT121) and must not name a registered node type
(BT123). One deliberate leniency: an ID whose only offence is spaces (MoveIt Pro names its objectives
"Pick and Place") is accepted with a warning (BT122), because such files are common and nothing in
costbt depends on the name having no spaces. A tree defined twice is a warning (BT120): the later
definition replaces the earlier one, as in BT.CPP.

Main tree: ``main_tree_to_execute`` of the top-level file (included files' attributes are ignored);
without it, the only tree. With several trees and no attribute BT.CPP's ``createTreeFromFile`` fails;
costbt, like loaders that register the file and then create its first tree, picks the first tree of
the top-level file and warns (BT125).
"""

from __future__ import annotations

from costbt_dsl.diagnostics import Diagnostic, error, warning
from costbt_dsl.ir.document import Document
from costbt_dsl.validate._context import Context, where
from costbt_dsl.validate.suggest import did_you_mean

_FORBIDDEN = frozenset(" \t\r\n<>&\"'/\\:*?|.")


def forbidden_char(name: str) -> str | None:
    """The first character BT.CPP forbids in a model name, if any."""
    for c in name:
        if c in _FORBIDDEN or ord(c) < 32 or ord(c) == 127:
            return c
    return None


def _describe(c: str) -> str:
    if c == " ":
        return "a space"
    if ord(c) < 32 or ord(c) == 127:
        return f"control character {ord(c)}"
    return f"'{c}'"


def check_tree_ids(ctx: Context) -> list[Diagnostic]:
    """Duplicate, invalid and reserved tree IDs."""
    out: list[Diagnostic] = []
    first: dict[str, object] = {}
    for tree in ctx.all_trees():
        if tree.id in first:
            earlier = first[tree.id]
            msg = (
                f"tree '{tree.id}' is defined again (first at {earlier}); "
                "this later definition replaces it, as in BT.CPP: rename one of them"
            )
            out.append(warning("BT120", msg, tree.span))
        else:
            first[tree.id] = where(tree.span)
        if tree.implicit_id:
            continue
        if not tree.id or tree.id in ("Root", "root"):
            reason = "is empty" if not tree.id else "is reserved"
            out.append(error("BT121", f"tree ID '{tree.id}' {reason}; choose another ID", tree.span))
        else:
            bad = forbidden_char(tree.id)
            if bad is not None:
                stripped = tree.id.replace(" ", "")
                if forbidden_char(stripped) is None and stripped:
                    msg = (
                        f"tree ID '{tree.id}' contains spaces: BT.CPP 4.8.4+ refuses to load it "
                        "(costbt accepts it); use e.g. '" + "_".join(tree.id.split()) + "' for BT.CPP"
                    )
                    out.append(warning("BT122", msg, tree.span))
                else:
                    msg = (
                        f"tree ID '{tree.id}' contains {_describe(bad)}, which BT.CPP forbids in IDs; "
                        "use letters, digits, '_' or '-'"
                    )
                    out.append(error("BT121", msg, tree.span))
        if tree.id in ctx.known and ctx.known[tree.id].origin != "backend":  # a backend's leaf gives way
            msg = f"tree ID '{tree.id}' is the name of a node type; BT.CPP refuses it: rename the tree"
            out.append(error("BT123", msg, tree.span))
    return out


def resolve_main_tree(doc: Document) -> tuple[str | None, list[Diagnostic]]:
    """Which tree of ``doc`` runs, following BT.CPP 4.10 (§A.1), and why if that is unclear.

    Args:
        doc: the top-level document (with its includes).

    Returns:
        The main tree's ID (None if there is none or the named one does not exist) and diagnostics:
        BT124 when ``main_tree_to_execute`` names no tree, BT125 when several trees leave it open.
    """
    trees = doc.tree_map()
    if doc.main_tree is not None:
        if doc.main_tree in trees:
            return doc.main_tree, []
        span = doc.main_tree_span or doc.span
        hint = did_you_mean(doc.main_tree, trees) or (
            "; defined trees: " + ", ".join(f"'{t}'" for t in trees) if trees else "; the file defines no tree"
        )
        return None, [error("BT124", f"main_tree_to_execute='{doc.main_tree}' names no tree{hint}", span)]
    if not trees:
        return None, []
    if len(doc.trees) == 1:
        return doc.trees[0].id, []
    if len(trees) == 1:
        return next(iter(trees)), []
    chosen = doc.trees[0].id if doc.trees else next(iter(trees))
    msg = (
        f"{len(trees)} trees and no main_tree_to_execute: costbt runs the first, '{chosen}' "
        f'(BT.CPP\'s createTreeFromFile would fail); add main_tree_to_execute="{chosen}" to <root>'
    )
    return chosen, [warning("BT125", msg, doc.span)]
