"""Script checks: every script BT.CPP parses when it creates the tree must parse (§A.10, §A.11).

Scripts are the pre/post-condition attributes of any node (``_failureIf`` … ``_post``), ``Script code``,
``ScriptCondition code`` and ``Precondition if``. A syntax error is SCR401, located inside the attribute
value at the parser's offset; a script node without its script is SCR402 (BT.CPP throws while
constructing it); an empty script is SCR403 ("Empty Script"); a script longer than 100,000 characters is
SCR404 (costbt's own limit, see :mod:`costbt_dsl.scripting.parser`). A port value that is a ``{key}``
reference is read at run time and not checked here.
"""

from __future__ import annotations

from collections.abc import Callable

from costbt_dsl.diagnostics import Diagnostic, error
from costbt_dsl.frontends.sources import value_span
from costbt_dsl.ir.document import Attribute
from costbt_dsl.validate._context import Context

#: Script-valued ports of the built-in script nodes.
SCRIPT_PORTS: dict[str, str] = {"Script": "code", "ScriptCondition": "code", "Precondition": "if"}


def _parser() -> tuple[Callable[[str], object], type[Exception]] | None:
    try:
        from costbt_dsl.scripting import ScriptSyntaxError, parse_script
    except ImportError:
        return None
    return parse_script, ScriptSyntaxError


def _is_reference(value: str) -> bool:
    t = value.strip(" ")
    return len(t) >= 3 and t[0] == "{" and t[-1] == "}"


def _check(
    attribute: Attribute, where: str, parser: tuple[Callable[[str], object], type[Exception]] | None
) -> list[Diagnostic]:
    value = attribute.value
    if not value.strip():
        return [error("SCR403", f"{where} is an empty script; write a script or remove the attribute", attribute.span)]
    if parser is None:
        return []
    parse, syntax_error = parser
    try:
        parse(value)
    except syntax_error as exc:
        offset = int(getattr(exc, "offset", 0) or 0)
        message = str(getattr(exc, "message", exc))
        code = str(getattr(exc, "code", "SCR401"))  # SCR404: longer than the parser accepts
        return [error(code, f"script error in {where}: {message}", value_span(attribute, offset))]
    except Exception as exc:  # noqa: BLE001 - a bug in the script parser must not hide other diagnostics
        msg = f"internal error while parsing the script of {where} ({type(exc).__name__}: {exc}); please report it"
        return [error("INT001", " ".join(msg.split()), attribute.span)]
    return []


def check_scripts(ctx: Context) -> list[Diagnostic]:
    """Parse every script of every tree."""
    parser = _parser()
    out: list[Diagnostic] = []
    for node in ctx.nodes():
        if node.attributes:
            for a in node.scripts():
                out.extend(_check(a, a.name, parser))
        port = SCRIPT_PORTS.get(node.id)
        if port is None:
            continue
        attribute = node.attribute(port)
        if attribute is None:
            msg = f'{node.id} needs its script: add {port}="…" (BT.CPP refuses to create the node without it)'
            out.append(error("SCR402", msg, node.span))
        elif not _is_reference(attribute.value):
            out.extend(_check(attribute, f"{node.id} {port}", parser))
    return out
