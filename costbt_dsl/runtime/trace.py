"""The trace writer: JSON Lines, version 1 (SPEC.md §7), an observer of nodes and runs.

One JSON object per line; the file is flushed after every root tick call, so a crash leaves a
valid prefix. Events inside a tick carry ``tick`` (1-based count of root tick calls) and ``time``
(the backend's clock).

Every line is strict JSON: a float that is not finite (NaN, ±infinity), wherever it is in an event,
is written as the string ``"nan"``, ``"inf"`` or ``"-inf"`` (never as ``NaN``/``Infinity``, which
JSON does not have), the same text a non-finite blackboard value has always been written as.
"""

from __future__ import annotations

import json
import math
from collections import deque
from collections.abc import Mapping
from typing import IO, Any

from costbt_dsl.runtime.blackboard import EMPTY
from costbt_dsl.runtime.engine import Tree
from costbt_dsl.runtime.node import NodeRuntimeError, RuntimeNode
from costbt_dsl.runtime.runner import RunObserver
from costbt_dsl.runtime.status import STATUS_NAMES

TRACE_VERSION = 1
#: Integers longer than this (about 4000 decimal digits) are written as a note: Python cannot print them.
_MAX_INT_BITS = 13_000


def _non_finite(value: float) -> str:
    """The trace's text for a float that is not finite: ``nan``, ``inf`` or ``-inf``."""
    return str(value)


def strict_json(value: Any) -> Any:
    """``value`` (made of dicts, lists, tuples and JSON scalars) with every non-finite float as its text.

    Used only when :func:`json.dumps` with ``allow_nan=False`` refuses an event: for such a float, or
    an integer too long to print (written as a note of its size); walks without recursion, so the
    depth of ``value`` does not matter.
    """
    root: list[Any] = [value]
    stack: list[tuple[Any, Any]] = [(root, 0)]
    seen: set[int] = set()  # a container met twice is left as it is (json.dumps then reports the cycle)
    while stack:
        parent, key = stack.pop()
        item = parent[key]
        if isinstance(item, float) and not math.isfinite(item):
            parent[key] = _non_finite(float(item))
        elif isinstance(item, int) and item.bit_length() > _MAX_INT_BITS:  # json.dumps refuses 4300 digits
            parent[key] = f"an integer of {item.bit_length()} bits"
        elif isinstance(item, dict | list | tuple) and id(item) not in seen:
            seen.add(id(item))
            copy: dict[Any, Any] | list[Any] = dict(item) if isinstance(item, dict) else list(item)
            parent[key] = copy
            stack.extend((copy, k) for k in (copy if isinstance(copy, dict) else range(len(copy))))
    return root[0]


def json_value(value: object) -> Any:
    """A JSON-ready form of a blackboard value (ints stay ints, floats floats, EMPTY → null).

    Exact built-in types take the fast branches; an object with a ``to_json()`` method (the cost
    model's :class:`~costbt_dsl.cost.model.CostView`) converts itself; any other mapping, sequence
    or numpy value is converted item by item; anything else becomes its ``str``.
    """
    t = type(value)
    if t is float:
        return value if math.isfinite(value) else _non_finite(value)  # type: ignore[arg-type]
    if t is str or t is int or t is bool:
        return value
    if value is EMPTY or value is None:
        return None
    if t is list or t is tuple:
        return [json_value(v) for v in value]  # type: ignore[attr-defined]
    if t is dict:
        return {k if type(k) is str else str(k): json_value(v) for k, v in value.items()}  # type: ignore[attr-defined]
    to_json = getattr(value, "to_json", None)
    if callable(to_json):
        return to_json()
    if isinstance(value, bool | int | str):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else _non_finite(value)
    if isinstance(value, list | tuple | deque):
        return [json_value(v) for v in value]
    if isinstance(value, Mapping):
        return {str(k): json_value(v) for k, v in value.items()}
    tolist = getattr(value, "tolist", None)
    if callable(tolist):
        return json_value(tolist())
    return str(value)


class TraceWriter(RunObserver):
    """Writes every event of a run to ``stream`` as JSON Lines.

    Args:
        stream: a text stream opened for writing.
        tree_name: the main tree's ID (``start`` event).
        backend: the backend's name.
        tick_mode: ``once`` or ``exactly-once``.
    """

    def __init__(self, stream: IO[str], tree_name: str, backend: str, tick_mode: str) -> None:
        self.stream = stream
        self.tick = 0
        self.time = 0.0
        self._lines: list[str] = []
        self._write(
            {
                "event": "start",
                "version": TRACE_VERSION,
                "tree": tree_name,
                "backend": backend,
                "tick_mode": tick_mode,
            }
        )
        self.flush()

    def _write(self, obj: dict[str, Any]) -> None:
        try:
            line = json.dumps(obj, separators=(",", ":"), allow_nan=False)
        except ValueError:  # a NaN or infinity somewhere in the event: written as its text
            line = json.dumps(strict_json(obj), separators=(",", ":"), allow_nan=False)
        self._lines.append(line)

    def _event(self, event: str, **fields: Any) -> None:
        obj: dict[str, Any] = {"event": event, "tick": self.tick, "time": self.time}
        obj.update(fields)
        self._write(obj)

    def flush(self) -> None:
        """Write buffered lines and flush the stream."""
        if self._lines:
            self.stream.write("\n".join(self._lines) + "\n")
            self._lines.clear()
        self.stream.flush()

    # -- node events ------------------------------------------------------------------------
    def on_leaf(self, node: RuntimeNode, status: int) -> None:
        """``leaf``."""
        self._event("leaf", node=node.name, id=node.id, path=node.path, status=STATUS_NAMES[status])

    def on_halt(self, node: RuntimeNode) -> None:
        """``halt``."""
        self._event("halt", node=node.name, id=node.id, path=node.path, kind=node.kind)

    def on_status(self, node: RuntimeNode, old: int, new: int) -> None:
        """``status``."""
        self._event("status", path=node.path, **{"from": STATUS_NAMES[old], "to": STATUS_NAMES[new]})

    # -- run events -------------------------------------------------------------------------
    def on_tick(self, tick: int, time: float) -> None:
        """``tick``."""
        self.tick = tick
        self.time = time
        self._event("tick")

    def on_root(self, status: int) -> None:
        """``root``."""
        self._event("root", status=STATUS_NAMES[status])

    def on_halt_tree(self) -> None:
        """``halt_tree``."""
        self._event("halt_tree")

    def on_blackboard(self, tree: Tree) -> None:
        """``blackboard`` (root blackboard), then flush."""
        values = {k: json_value(v) for k, v in tree.blackboard.snapshot().items()}
        self._event("blackboard", values=values)
        self.flush()

    def on_error(self, error: NodeRuntimeError, node: RuntimeNode | None) -> None:
        """``error`` (with ``source``, the user's file and line, when the node is Python code of theirs)."""
        span = node.span.to_json() if node is not None and node.span is not None else None
        fields: dict[str, Any] = {
            "message": error.message,
            "path": node.path if node is not None else None,
            "span": span,
        }
        source = getattr(error, "source", None)
        if source is not None:  # where in the user's own Python code (nodes written with the public API)
            fields["source"] = {"path": source.path, "line": source.line}
        self._event("error", **fields)
        self.flush()

    def on_end(self, ticks: int, status: int) -> None:
        """``end``, then flush."""
        self._write({"event": "end", "ticks": ticks, "status": STATUS_NAMES[status]})
        self.flush()

    def on_event(self, event: str, **fields: Any) -> None:
        """Another event inside the current tick (``costs``, ``plan``, ``task`` …)."""
        self._event(event, **{k: json_value(v) for k, v in fields.items()})
