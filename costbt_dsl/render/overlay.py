"""A trace's state at one root tick, to draw on a diagram (``costbt diagram --trace T --at TICK``).

What is drawn, for tick N (the N-th root tick call, after it ended):

* **status**: every ``status`` event up to and including tick N replayed, so a node shows the status
  it had when tick N returned; but a node reset from SUCCESS, FAILURE or SKIPPED to IDLE during tick N
  (BT.CPP resets the children of a control that completes, and the root after it completes) shows
  the status it had before that reset, so the picture of the last tick is not all IDLE. A node halted
  (RUNNING → IDLE), reset in an earlier tick, or never ticked is IDLE;
* **visits**: how often the node was ticked up to tick N. A leaf's count is exact: its ``leaf``
  events (each tick of a leaf is one, the internal re-ticks of ``once`` mode included). The trace has
  no event per tick of a control, decorator or SubTree node, so theirs is the number of root ticks
  1…N in which the node was *active*: it changed status, or some node below it did or ticked a leaf
  (a node runs only when its parent ticks it, so activity below proves a tick);
* **costs**: the task costs C_i of the last ``costs`` event up to tick N, drawn on the edges from a
  SequenceCosts node to its children.

A trace that cannot be read, is not a costbt trace, is for another tree or lacks tick N is one
located diagnostic (:data:`CODES`) in the trace file.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import networkx as nx

from costbt_dsl.diagnostics import DiagnosticError, SourceSpan, error
from costbt_dsl.frontends.json_depth import JsonLimit, loads_located
from costbt_dsl.frontends.text_input import read_regular_text

__all__ = ["CODES", "Overlay", "read_overlay"]

#: Diagnostic codes of ``--trace``/``--at``.
CODES: dict[str, str] = {
    "OVL001": "error: the trace file cannot be read",
    "OVL002": "error: a line of the trace is not a JSON object",
    "OVL003": "error: the file is not a costbt trace (no start event, or an event lacks its fields)",
    "OVL004": "error: the trace is of another tree than the one drawn",
    "OVL005": "error: the trace has no root tick with the number asked for",
}


@dataclass(frozen=True)
class Overlay:
    """The state at one tick: status and visit count by node path, task cost by task id."""

    tick: int
    status: dict[str, str] = field(default_factory=dict)
    visits: dict[str, int] = field(default_factory=dict)
    costs: dict[str, float] = field(default_factory=dict)


def _fail(code: str, message: str, path: str, line: int, column: int = 1) -> DiagnosticError:
    return DiagnosticError([error(code, message, SourceSpan(path, line, column))])


def _events(path: str) -> list[tuple[int, dict[str, object]]]:
    """The trace's events with their line numbers."""
    text, problem = read_regular_text(path)
    if text is None:
        raise _fail("OVL001", f"cannot read the trace: {problem}", path, 1)
    lines = text.splitlines()
    out: list[tuple[int, dict[str, object]]] = []
    for number, text in enumerate(lines, 1):
        if not text.strip():
            continue
        try:
            obj = loads_located(text)
        except json.JSONDecodeError as exc:
            raise _fail("OVL002", f"not JSON: {exc.msg}", path, number, exc.colno) from None
        except JsonLimit as exc:
            raise _fail("OVL002", f"not JSON costbt can read: {exc}", path, number, exc.column) from None
        if not isinstance(obj, dict) or not isinstance(obj.get("event"), str):
            raise _fail("OVL002", "a trace line must be a JSON object with an 'event'", path, number)
        out.append((number, obj))
    return out


def _text(obj: dict[str, object], key: str, path: str, line: int) -> str:
    value = obj.get(key)
    if not isinstance(value, str):
        raise _fail("OVL003", f"the '{obj['event']}' event lacks its '{key}' text", path, line)
    return value


def read_overlay(path: str, tick: int, graph: nx.DiGraph) -> Overlay:
    """The state of ``graph``'s tree after root tick ``tick`` of the trace at ``path``.

    Raises:
        DiagnosticError: one located OVL0xx diagnostic (see :data:`CODES`).
    """
    events = _events(path)
    if not events or events[0][1]["event"] != "start":
        raise _fail("OVL003", "not a costbt trace: the first event is not 'start'", path, events[0][0] if events else 1)
    start_line, start = events[0]
    main = str(graph.graph.get("main_tree") or "")
    traced = _text(start, "tree", path, start_line)
    if traced != main:
        raise _fail("OVL004", f"the trace is of tree '{traced}', not of '{main}'", path, start_line)
    by_path = {str(graph.nodes[u]["path"]): u for u in graph.nodes}
    ticks = 0
    status: dict[str, str] = {}
    finished: dict[str, tuple[int, str]] = {}  # path → (tick, status before) of its last reset to IDLE
    active: dict[str, set[int]] = {}
    leaf_visits: dict[str, int] = {}
    costs: dict[str, float] = {}
    for line, ev in events[1:]:
        kind = ev["event"]
        if kind == "tick":
            n = ev.get("tick")
            if not isinstance(n, int) or isinstance(n, bool):
                raise _fail("OVL003", "the 'tick' event lacks its 'tick' number", path, line)
            if n > tick:
                break
            ticks = n
        elif kind in ("status", "leaf"):
            node = _text(ev, "path", path, line)
            if node not in by_path:
                raise _fail("OVL004", f"the trace names node '{node}', which the tree drawn has not", path, line)
            active.setdefault(node, set()).add(ticks)
            if kind == "status":
                to = _text(ev, "to", path, line)
                last = status.get(node, "IDLE")
                if to == "IDLE" and last not in ("IDLE", "RUNNING"):
                    finished[node] = (ticks, last)
                status[node] = to
            else:
                leaf_visits[node] = leaf_visits.get(node, 0) + 1
        elif kind == "costs" and isinstance(ev.get("costs"), dict):
            table = ev["costs"]
            assert isinstance(table, dict)
            costs = {str(k): float(v) for k, v in table.items() if isinstance(v, (int, float))}
    if tick < 1 or ticks != tick:
        have = f"ticks 1 to {ticks}" if ticks else "no root tick"
        raise _fail("OVL005", f"the trace has no tick {tick} ({have})", path, events[-1][0])
    for node, (when, last) in finished.items():
        if when == tick and status.get(node) == "IDLE":
            status[node] = last
    return Overlay(tick, status, _visits(graph, by_path, active, leaf_visits), costs)


def _visits(
    graph: nx.DiGraph, by_path: dict[str, int], active: dict[str, set[int]], leaf_visits: dict[str, int]
) -> dict[str, int]:
    """Leaf visits as counted; for the others, the root ticks in which they or a node below were active."""
    ticks_of: dict[int, set[int]] = {}
    for node, ticks in active.items():
        uid: int | None = by_path[node]
        while uid is not None:
            seen = ticks_of.setdefault(uid, set())
            if ticks <= seen:
                break
            seen |= ticks
            parents = list(graph.pred[uid])
            uid = parents[0] if parents else None
    out: dict[str, int] = {}
    for uid, ticks in ticks_of.items():
        node = str(graph.nodes[uid]["path"])
        leaf = graph.nodes[uid]["kind"] in ("action", "condition")
        out[node] = leaf_visits.get(node, 0) if leaf else len(ticks)
    return out
