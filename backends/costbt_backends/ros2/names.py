"""ROS 2 names without ROS: validation, expansion and remapping as rcl does them (pure Python).

The rules (ROS 2's "Topic and Service name mapping" design, as rcl implements them):

- A **node name** is letters, digits and ``_``, not starting with a digit (``talker``, ``boxer_2``).
- A **namespace** is ``/`` or ``/``-separated tokens of the same characters, absolute, without a
  trailing ``/`` (``/robot1``, ``/fleet/robot1``).
- A **name** (topic, service, action) is absolute (``/chatter``), relative (``chatter``, resolved
  in the node's namespace), or private (``~/status``, resolved under the node:
  ``<namespace>/<node>/status``); ``{node}`` and ``{ns}`` (or ``{namespace}``) are replaced by the
  node's name and namespace. Its tokens are letters, digits and ``_``, not starting with a digit;
  no ``//``, no trailing ``/``; the resolved name is at most 255 characters.
- A **remapping** ``from:=to`` replaces a name whose resolved form equals ``from``'s resolved form
  by ``to`` (resolved); the first rule that matches wins, and only one rule applies.

Every problem is a :class:`RosNameError` (a ValueError) whose message names the offending text and
the rule it breaks, in one line.
"""

from __future__ import annotations

import re
from collections.abc import Iterable

__all__ = [
    "MAX_NAME_LENGTH",
    "RosNameError",
    "expand_name",
    "normalize_namespace",
    "remap_name",
    "validate_full_name",
    "validate_name",
    "validate_namespace",
    "validate_node_name",
]

#: rmw's limit on a fully qualified topic or service name.
MAX_NAME_LENGTH = 255

_TOKEN = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_SUBSTITUTION = re.compile(r"\{([^{}]*)\}")
_TOKEN_RULE = "letters, digits and '_', not starting with a digit"


class RosNameError(ValueError):
    """A node name, namespace, ROS name or remapping that ROS 2 would refuse."""


def _token_problem(token: str) -> str | None:
    """Why ``token`` is not a valid name token, or None."""
    if not token:
        return "an empty token ('//' or a trailing '/')"
    if token[0].isdigit():
        return f"the token {token!r} starts with a digit"
    bad = sorted({c for c in token if not (c.isascii() and (c.isalnum() or c == "_"))})
    if bad:
        return f"{', '.join(repr(c) for c in bad)} is not allowed ({_TOKEN_RULE})"
    return None


def validate_node_name(name: str) -> str:
    """``name`` when it is a valid ROS 2 node name.

    Raises:
        RosNameError: it is empty, has a character other than letters, digits and ``_``, or starts
            with a digit.
    """
    if not name:
        raise RosNameError("the node name is empty")
    problem = _token_problem(name) if "/" not in name else "'/' is not allowed (a node name is one token)"
    if problem is not None:
        raise RosNameError(f"node name {name!r} is invalid: {problem}")
    if len(name) > MAX_NAME_LENGTH:
        raise RosNameError(f"node name {name!r} is longer than {MAX_NAME_LENGTH} characters")
    return name


def normalize_namespace(namespace: str) -> str:
    """``namespace`` made absolute as rclcpp does (``robot1`` → ``/robot1``; empty → ``/``), then validated.

    Raises:
        RosNameError: see :func:`validate_namespace`.
    """
    if not namespace:
        return "/"
    return validate_namespace(namespace if namespace.startswith("/") else "/" + namespace)


def validate_namespace(namespace: str) -> str:
    """``namespace`` when it is a valid absolute ROS 2 namespace (``/`` or ``/a/b``).

    Raises:
        RosNameError: it is not absolute, ends with ``/``, or has a bad token.
    """
    if namespace == "/":
        return namespace
    if not namespace.startswith("/"):
        raise RosNameError(f"namespace {namespace!r} is invalid: it must be absolute (start with '/')")
    if namespace.endswith("/"):
        raise RosNameError(f"namespace {namespace!r} is invalid: it must not end with '/'")
    for token in namespace[1:].split("/"):
        problem = _token_problem(token)
        if problem is not None:
            raise RosNameError(f"namespace {namespace!r} is invalid: {problem}")
    if len(namespace) > MAX_NAME_LENGTH:
        raise RosNameError(f"namespace {namespace!r} is longer than {MAX_NAME_LENGTH} characters")
    return namespace


def validate_name(name: str) -> str:
    """``name`` when it is a valid ROS 2 topic/service/action name as written (absolute, relative or ``~``).

    Raises:
        RosNameError: it is empty, ends with ``/``, has ``//``, a ``~`` elsewhere than first
            (and then followed by ``/`` or nothing), an unbalanced or unknown ``{}``, or a bad token.
    """
    if not name:
        raise RosNameError("the name is empty")
    body = name
    if body.startswith("~"):
        if len(body) > 1 and body[1] != "/":
            raise RosNameError(f"name {name!r} is invalid: '~' must be followed by '/' (as in '~/status')")
        body = body[2:] if len(body) > 1 else ""
        if not body:
            return name
    elif "~" in body:
        raise RosNameError(f"name {name!r} is invalid: '~' is allowed only as its first character")
    if body.startswith("/"):
        body = body[1:]
        if not body:
            raise RosNameError(f"name {name!r} is invalid: '/' alone names nothing")
    if body.endswith("/"):
        raise RosNameError(f"name {name!r} is invalid: it must not end with '/'")
    for token in body.split("/"):
        stripped = _SUBSTITUTION.sub(lambda m: _substitution(name, m.group(1)), token)
        if "{" in stripped or "}" in stripped:
            raise RosNameError(f"name {name!r} is invalid: unbalanced '{{' or '}}'")
        problem = _token_problem(stripped)
        if problem is not None:
            raise RosNameError(f"name {name!r} is invalid: {problem}")
    return name


def _substitution(name: str, key: str) -> str:
    """A placeholder token for a known ``{key}`` (validation only)."""
    if key not in ("node", "ns", "namespace"):
        raise RosNameError(f"name {name!r} is invalid: unknown substitution {{{key}}} (known: {{node}}, {{ns}})")
    return "x"


def validate_full_name(name: str) -> str:
    """``name`` when it is a valid fully qualified (resolved) ROS 2 name.

    Raises:
        RosNameError: it is not absolute, has a bad token, or is longer than 255 characters.
    """
    problem: str | None = None
    if not name.startswith("/") or name == "/":
        problem = "it must start with '/' and name something (e.g. /costbt/human/present); resolve it first"
    elif name.endswith("/"):
        problem = "it must not end with '/'"
    elif len(name) > MAX_NAME_LENGTH:
        problem = f"it is longer than {MAX_NAME_LENGTH} characters"
    else:
        problem = next((p for p in map(_token_problem, name[1:].split("/")) if p is not None), None)
    if problem is not None:
        raise RosNameError(f"{name!r} is not an absolute ROS 2 name: {problem}")
    return name


def expand_name(name: str, node: str, namespace: str) -> str:
    """``name`` fully qualified for node ``node`` in ``namespace`` (no remapping): rcl's expansion.

    Raises:
        RosNameError: ``name`` is invalid (:func:`validate_name`), or its expansion is.
    """
    validate_name(name)
    subs = {"node": node, "ns": namespace, "namespace": namespace}
    text = _SUBSTITUTION.sub(lambda m: subs[m.group(1)], name)
    base = namespace.rstrip("/")
    if text == "~" or text.startswith("~/"):
        text = f"{base}/{node}{text[1:]}"
    elif not text.startswith("/"):
        text = f"{base}/{text}"
    return validate_full_name(text)


def remap_name(resolved: str, rules: Iterable[tuple[str, str]], node: str, namespace: str) -> str:
    """``resolved`` after the first of ``rules`` (``(from, to)``, as written) whose expanded ``from`` equals it.

    Raises:
        RosNameError: a rule's name is invalid.
    """
    for source, target in rules:
        if expand_name(source, node, namespace) == resolved:
            return expand_name(target, node, namespace)
    return resolved
