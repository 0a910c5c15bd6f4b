"""Diagrams in the textbook notation: golden DOT and Mermaid text, symbols, order, rendering with dot.

Regenerate the golden files with ``COSTBT_REGEN=1 pytest tests/render``.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest
from render_goldens import EXPERIMENT, HELLO, check_golden, graph_of

from costbt_dsl.compile.graph import graph_from_loaded
from costbt_dsl.loader import load
from costbt_dsl.render.dot import RenderError, render_dot, to_dot
from costbt_dsl.render.mermaid import to_mermaid

needs_dot = pytest.mark.skipif(shutil.which("dot") is None, reason="graphviz's dot is not installed")


@pytest.mark.parametrize("collapse", [False, True])
def test_experiment_dot_matches_golden(collapse: bool) -> None:
    text = to_dot(graph_of(EXPERIMENT), collapse=collapse)
    check_golden(f"experiment{'.collapsed' if collapse else ''}.dot", text)


@pytest.mark.parametrize("collapse", [False, True])
def test_experiment_mermaid_matches_golden(collapse: bool) -> None:
    text = to_mermaid(graph_of(EXPERIMENT), collapse=collapse)
    check_golden(f"experiment{'.collapsed' if collapse else ''}.mmd", text)


def test_output_is_deterministic() -> None:
    assert to_dot(graph_of(EXPERIMENT)) == to_dot(graph_of(EXPERIMENT))
    assert to_mermaid(graph_of(HELLO)) == to_mermaid(graph_of(HELLO))


def _labels(text: str) -> dict[str, str]:
    return dict(re.findall(r'^  (n\d+) \[label="([^"]*)"', text, re.M))


def test_textbook_symbols_and_shapes() -> None:
    dot = to_dot(graph_of(EXPERIMENT))
    labels = _labels(dot)
    assert labels["n1"] == "→$"
    assert labels["n2"] == "R?" and labels["n6"] == "→" and labels["n4"] == "↻"
    assert 'n3 [label="human_does_gear1", shape=ellipse]' in dot
    assert 'n7 [label="approach", shape=box]' in dot
    assert re.search(r"n4 \[.*shape=diamond", dot) and re.search(r"n5 \[.*shape=folder", dot)
    assert re.search(r"n1 \[.*shape=square", dot)
    assert "ordering=out" in dot
    hello = to_dot(graph_of(HELLO))
    assert _labels(hello)["n1"] == "R→" and _labels(hello)["n6"] == "RetryUntilSuccessful"


def test_sequence_costs_children_are_labelled_with_their_tasks() -> None:
    dot = to_dot(graph_of(EXPERIMENT))
    edges = re.findall(r'^  n1 -> (n\d+) \[label="(\w+)"\];', dot, re.M)
    assert edges == [("n2", "gear1"), ("n11", "gear2"), ("n20", "rotor"), ("n29", "stator")]


def test_children_are_emitted_left_to_right_in_order() -> None:
    dot = to_dot(graph_of(HELLO))
    assert re.findall(r"^  n3 -> (n\d+);", dot, re.M) == ["n4", "n5", "n6", "n8"]
    mmd = to_mermaid(graph_of(HELLO))
    assert re.findall(r"^  n3 --- (n\d+)$", mmd, re.M) == ["n4", "n5", "n6", "n8"]


def test_collapse_hides_subtree_contents() -> None:
    full = to_dot(graph_of(HELLO))
    folded = to_dot(graph_of(HELLO), collapse=True)
    assert "n9" in full and "n9" not in folded
    assert re.search(r"n8 \[.*shape=folder.*peripheries=2", folded)


def test_mermaid_shapes_and_escaping() -> None:
    mmd = to_mermaid(graph_of(EXPERIMENT))
    assert mmd.startswith("flowchart TD\n")
    assert '  n1["→$"]:::control' in mmd
    assert '  n3(["human_does_gear1"])' in mmd
    assert '  n4{"↻"}' in mmd
    assert '  n5[["pp_gear1<br/>PickAndPlace"]]' in mmd
    assert '  n1 ---|"gear1"| n2' in mmd


def test_dot_labels_are_escaped(tmp_path: Path) -> None:
    src = tmp_path / "q.xml"
    src.write_text(
        '<root BTCPP_format="4"><BehaviorTree ID="T"><AlwaysSuccess name="say_\\hi"/></BehaviorTree></root>\n'
    )
    loaded = load(str(src))
    assert loaded.document is not None and loaded.main_tree is not None
    dot = to_dot(graph_from_loaded(loaded.document, loaded.catalogue, loaded.main_tree))
    assert 'label="say_\\\\hi"' in dot


@needs_dot
@pytest.mark.parametrize("fmt", ["svg", "png", "pdf"])
def test_dot_renders(tmp_path: Path, fmt: str) -> None:
    out = tmp_path / f"experiment.{fmt}"
    render_dot(to_dot(graph_of(EXPERIMENT)), fmt, out)
    data = out.read_bytes()
    assert data
    if fmt == "svg":
        text = data.decode("utf-8")
        assert "<svg" in text and "→$" in text and "human_does_gear1" in text


@needs_dot
def test_dot_failure_is_one_line(tmp_path: Path) -> None:
    with pytest.raises(RenderError) as info:
        render_dot("digraph { n1 -> }", "svg", tmp_path / "x.svg")
    assert "\n" not in str(info.value) and "failed" in str(info.value)


def test_missing_dot_is_a_clear_error(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(shutil, "which", lambda _name: None)
    with pytest.raises(RenderError, match="graphviz"):
        render_dot("digraph {}", "svg", tmp_path / "x.svg")
    with pytest.raises(RenderError, match="cannot render"):
        render_dot("digraph {}", "gif", tmp_path / "x.gif")
