"""The groot and pytrees styles, ports, trace overlays and big trees: goldens and structure.

Regenerate the golden files with ``COSTBT_REGEN=1 pytest tests/render``. The overlay goldens use
``tests/golden/experiment.trace.jsonl``, a dry run of the paper's experiment
(``costbt run trees/paper/experiment.xml --backend dry-run --script trees/paper/experiment.script.yaml``).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import networkx as nx
import pytest
from render_goldens import EXPERIMENT, GOLDEN, HELLO, check_golden, graph_of

from costbt_dsl.compile.graph import build_graph
from costbt_dsl.diagnostics import DiagnosticError, SourceSpan
from costbt_dsl.ir.catalogue import Catalogue
from costbt_dsl.ir.document import Attribute, Node, TreeDef
from costbt_dsl.render.dot import to_dot
from costbt_dsl.render.layout import COLLAPSE_THRESHOLD, Style, layout, should_collapse
from costbt_dsl.render.mermaid import to_mermaid
from costbt_dsl.render.overlay import CODES, Overlay, read_overlay

TRACE = GOLDEN / "experiment.trace.jsonl"


def golden_name(style: Style, collapse: bool, suffix: str, extra: str = "") -> str:
    base = "experiment" if style is Style.textbook else f"experiment.{style.value}"
    return f"{base}{'.collapsed' if collapse else ''}{extra}.{suffix}"


@pytest.mark.parametrize("collapse", [False, True])
@pytest.mark.parametrize("style", [Style.groot, Style.pytrees])
def test_style_goldens(style: Style, collapse: bool) -> None:
    graph = graph_of(EXPERIMENT)
    check_golden(golden_name(style, collapse, "dot"), to_dot(graph, collapse=collapse, style=style))
    check_golden(golden_name(style, collapse, "mmd"), to_mermaid(graph, collapse=collapse, style=style))


@pytest.mark.parametrize("style", list(Style))
def test_overlay_goldens(style: Style) -> None:
    graph = graph_of(EXPERIMENT)
    overlay = read_overlay(str(TRACE), 7, graph)
    dot = to_dot(graph, style=style, ports=True, overlay=overlay)
    mmd = to_mermaid(graph, style=style, ports=True, overlay=overlay)
    check_golden(golden_name(style, False, "dot", ".tick7"), dot)
    check_golden(golden_name(style, False, "mmd", ".tick7"), mmd)
    assert "tick 7: " in dot and "tick 7: " in mmd


def test_groot_boxes_have_the_id_on_top_and_the_name_below() -> None:
    dot = to_dot(graph_of(EXPERIMENT), style=Style.groot, ports=True)
    assert 'n3 [label=<<B>IsHumanDoing</B><BR/>human_does_gear1<BR/><FONT POINT-SIZE="9">task: gear1</FONT>>' in dot
    assert re.search(r'n5 \[label=<<B>PickAndPlace</B><BR/>pp_gear1<BR/>.*object: gear1.*fillcolor="#f2e2b6"', dot)
    assert 'style="rounded,filled"' in dot
    mmd = to_mermaid(graph_of(EXPERIMENT), style=Style.groot)
    assert '  n7("<b>MoveTo</b><br/>approach"):::action' in mmd
    assert '  n3("<b>IsHumanDoing</b><br/>human_does_gear1"):::condition' in mmd


def test_pytrees_shapes_and_colours_follow_py_trees() -> None:
    dot = to_dot(graph_of(HELLO), style=Style.pytrees)
    assert "ordering=out" in dot and "fontsize=9" in dot
    lines = {m[0]: m[1:] for m in re.findall(r'^  (n\d+) \[label="([^"]*)", shape=(\w+), fillcolor=(\w+)', dot, re.M)}
    assert lines["n1"][1:] == ("box", "orange")  # ReactiveSequence: a sequence without memory
    assert not lines["n1"][0].startswith("Ⓜ")
    assert lines["n3"][0].startswith("Ⓜ ") and lines["n3"][1:] == ("box", "orange")  # Sequence: with memory
    assert lines["n6"][1:] == ("ellipse", "ghostwhite")  # a decorator
    assert lines["n4"][1:] == ("ellipse", "gray")  # a behaviour
    folded = to_dot(graph_of(HELLO), style=Style.pytrees, collapse=True)
    assert re.search(r"n8 \[.*shape=ellipse, fillcolor=gray20, fontcolor=white", folded)  # a black box
    exp = to_dot(graph_of(EXPERIMENT), style=Style.pytrees)
    assert re.search(r'n2 \[label="gear1", shape=octagon, fillcolor=cyan', exp)  # ReactiveFallback: a selector


def test_ports_are_optional() -> None:
    graph = graph_of(HELLO)
    for style in Style:
        plain, with_ports = to_dot(graph, style=style), to_dot(graph, style=style, ports=True)
        assert "goal: {object_pose}" not in plain and "goal: {object_pose}" in with_ports, style
        assert "goal: {object_pose}" in to_mermaid(graph, style=style, ports=True)


@pytest.mark.parametrize("style", list(Style))
def test_sequence_costs_edges_carry_task_ids_and_costs(style: Style) -> None:
    graph = graph_of(EXPERIMENT)
    edges = re.findall(r'^  n1 -> (n\d+) \[label="(\w+)"\];', to_dot(graph, style=style), re.M)
    assert edges == [("n2", "gear1"), ("n11", "gear2"), ("n20", "rotor"), ("n29", "stator")]
    overlay = read_overlay(str(TRACE), 1, graph)
    with_costs = to_dot(graph, style=style, overlay=overlay)
    assert 'n1 -> n11 [label="gear2\\nC=0.453"];' in with_costs
    link = "-->" if style is Style.pytrees else "---"  # py_trees draws arrows
    assert f'n1 {link}|"gear2<br/>C=0.453"| n11' in to_mermaid(graph, style=style, overlay=overlay)


@pytest.mark.parametrize("style", list(Style))
def test_output_is_deterministic(style: Style) -> None:
    overlay = read_overlay(str(TRACE), 12, graph_of(EXPERIMENT))
    first = to_dot(graph_of(EXPERIMENT), style=style, overlay=overlay, ports=True)
    assert first == to_dot(graph_of(EXPERIMENT), style=style, overlay=overlay, ports=True)
    assert to_mermaid(graph_of(HELLO), style=style) == to_mermaid(graph_of(HELLO), style=style)


# --- the overlay ----------------------------------------------------------------------------------


def test_overlay_replays_statuses_counts_visits_and_takes_the_last_costs() -> None:
    graph = graph_of(EXPERIMENT)
    events = [json.loads(line) for line in TRACE.read_text().splitlines()]
    tick = 7
    upto = [e for e in events if e.get("tick", 0) <= tick and e["event"] != "start"]
    overlay = read_overlay(str(TRACE), tick, graph)
    expected_status: dict[str, str] = {}
    for e in upto:
        if e["event"] == "status":
            expected_status[e["path"]] = e["to"]
    for e in upto:  # reset from a final status to IDLE in tick 7: shows the status before the reset
        reset = e["event"] == "status" and e["tick"] == tick and e["to"] == "IDLE"
        if reset and e["from"] != "RUNNING" and expected_status[e["path"]] == "IDLE":
            expected_status[e["path"]] = e["from"]
    assert overlay.status == expected_status
    leaf_paths = {e["path"] for e in upto if e["event"] == "leaf"}
    for path in leaf_paths:
        assert overlay.visits[path] == sum(1 for e in upto if e["event"] == "leaf" and e["path"] == path)
    root_path = graph.nodes[1]["path"]
    assert overlay.visits[root_path] == tick  # the root is active in every root tick
    last_costs = [e["costs"] for e in upto if e["event"] == "costs"][-1]
    assert overlay.costs == last_costs
    items, _ = layout(graph, overlay=overlay)
    by_uid = {i.uid: i for i in items}
    assert by_uid[1].status == expected_status.get(root_path, "IDLE")
    never = [i for i in items if graph.nodes[i.uid]["path"] not in overlay.visits]
    assert never and all(i.visits == 0 and i.status == "IDLE" for i in never)


def test_overlay_at_the_last_tick_shows_how_nodes_finished_in_it() -> None:
    graph = graph_of(EXPERIMENT)
    overlay = read_overlay(str(TRACE), 20, graph)
    assert overlay.status["boxing"] == "SUCCESS"  # the trace resets it to IDLE in tick 20 after it succeeds
    assert overlay.status["stator"] == "SUCCESS" and overlay.status["gear2"] == "SUCCESS"
    assert overlay.status["gear1"] == "IDLE"  # halted in tick 15
    at15 = read_overlay(str(TRACE), 15, graph)
    assert at15.status["gear1"] == "IDLE" and at15.status["pp_gear1/to_box"] == "IDLE"  # halted: RUNNING → IDLE
    assert at15.status["pp_gear1/approach"] == "SUCCESS"  # reset in tick 15: shows what it had returned


def _trace(tmp_path: Path, text: str) -> str:
    path = tmp_path / "t.jsonl"
    path.write_text(text)
    return str(path)


def _code_at(tmp_path: Path, text: str | None, tick: int) -> tuple[str, int, int]:
    path = _trace(tmp_path, text) if text is not None else str(tmp_path / "missing.jsonl")
    with pytest.raises(DiagnosticError) as info:
        read_overlay(path, tick, graph_of(EXPERIMENT))
    [d] = info.value.diagnostics
    assert d.span.path == path and "\n" not in d.message
    return d.code, d.span.line, d.span.column


START = '{"event":"start","version":1,"tree":"Boxing","backend":"dry-run","tick_mode":"once"}\n'
TICK1 = '{"event":"tick","tick":1,"time":0.0}\n'


def test_every_overlay_code_is_emitted_at_its_line_and_column(tmp_path: Path) -> None:
    seen = {
        _code_at(tmp_path, None, 1),
        _code_at(tmp_path, START + TICK1 + '{"event":"leaf", oops}\n', 1),
        _code_at(tmp_path, '{"event":"tick","tick":1}\n', 1),
        _code_at(tmp_path, START.replace("Boxing", "Fetch"), 1),
        _code_at(
            tmp_path, START + TICK1 + '{"event":"status","tick":1,"path":"nowhere","from":"IDLE","to":"RUNNING"}\n', 1
        ),
        _code_at(tmp_path, START + TICK1 + '{"event":"root","tick":1,"status":"RUNNING"}\n', 2),
    }
    assert seen == {
        ("OVL001", 1, 1),
        ("OVL002", 3, 18),
        ("OVL003", 1, 1),
        ("OVL004", 1, 1),
        ("OVL004", 3, 1),
        ("OVL005", 3, 1),
    }
    assert {code for code, _, _ in seen} == set(CODES)


def test_tick_zero_is_not_in_any_trace(tmp_path: Path) -> None:
    assert _code_at(tmp_path, TRACE.read_text(), 0)[0] == "OVL005"


# --- big trees ------------------------------------------------------------------------------------


def _wide_tree(subtrees: int, leaves_each: int) -> nx.DiGraph:
    """A main tree calling ``subtrees`` SubTrees of ``leaves_each`` leaves: 2 + subtrees*(2+leaves) nodes."""
    span = SourceSpan("<big>", 1, 1)
    leaf = Node("AlwaysSuccess", None, (), (), span)
    inner = TreeDef("Part", Node("Sequence", None, (), (leaf,) * leaves_each, span), span)
    calls = tuple(
        Node("SubTree", f"part{i}", (Attribute("_autoremap", "true", span),), (), span, subtree_id="Part")
        for i in range(subtrees)
    )
    main = TreeDef("Big", Node("Sequence", "root", (), calls, span), span)
    return build_graph({"Big": main, "Part": inner}, "Big", Catalogue.builtin())


def test_ten_thousand_nodes_are_collapsed_beyond_the_threshold() -> None:
    graph = _wide_tree(100, 98)
    assert graph.number_of_nodes() == 1 + 100 * 100 > COLLAPSE_THRESHOLD
    assert should_collapse(graph, collapse=False, expand=False)
    assert not should_collapse(graph, collapse=False, expand=True)
    assert not should_collapse(_wide_tree(3, 3), collapse=False, expand=False)
    for style in Style:
        folded = to_dot(graph, collapse=True, style=style)
        assert len(re.findall(r"^  n\d+ \[", folded, re.M)) == 101
        assert len(re.findall(r"^  n\d+ -> n\d+", folded, re.M)) == 100
    full = to_dot(graph, style=Style.textbook)
    assert len(re.findall(r"^  n\d+ \[", full, re.M)) == 10_001
    assert len(re.findall(r"^  n\d+ -> n\d+", full, re.M)) == 10_000
    mmd = to_mermaid(graph, style=Style.groot)
    assert len(re.findall(r"^  n\d+ --- n\d+$", mmd, re.M)) == 10_000


def test_overlay_dataclass_defaults_are_empty() -> None:
    assert Overlay(3) == Overlay(3, {}, {}, {})
