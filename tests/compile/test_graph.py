"""The executable tree graph: one node per instance, runtime paths and uids, node-link JSON + schema."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import networkx as nx
import pytest

from costbt_dsl.compile.build import build_program
from costbt_dsl.compile.graph import (
    FORMAT_VERSION,
    GraphNode,
    build_graph,
    children,
    from_node_link,
    graph_from_loaded,
    roots,
    to_node_link,
)
from costbt_dsl.compile.graph_load import dump_graph
from costbt_dsl.diagnostics import DiagnosticError, SourceSpan
from costbt_dsl.ir.catalogue import NodeSpec
from costbt_dsl.loader import Loaded, load
from costbt_dsl.runtime.blackboard import Blackboard
from costbt_dsl.runtime.node import Port, RuntimeNode, TreeContext
from costbt_dsl.testing.scripted import LeafScript, scripted_leaf

REPO = Path(__file__).resolve().parents[2]
HELLO = str(REPO / "trees" / "hello.xml")
EXPERIMENT = str(REPO / "trees" / "paper" / "experiment.xml")
SCHEMA = json.loads((REPO / "schemas" / "graph.schema.json").read_text())


def leaf_factory(
    spec: NodeSpec,
    ctx: TreeContext,
    name: str,
    path: str,
    bb: Blackboard,
    ports: dict[str, Port],
    span: SourceSpan,
) -> RuntimeNode:
    script = LeafScript.of(["SUCCESS"], "condition" if spec.kind == "condition" else "action")
    return scripted_leaf(script, ctx, name, spec.id, path, bb, ports, span)


def loaded_graph(path: str) -> tuple[Loaded, nx.DiGraph]:
    loaded = load(path)
    assert loaded.ok, loaded.diagnostics
    assert loaded.document is not None and loaded.main_tree is not None
    return loaded, graph_from_loaded(loaded.document, loaded.catalogue, loaded.main_tree)


@pytest.mark.parametrize("path", [HELLO, EXPERIMENT, str(REPO / "trees" / "paper" / "simulation.xml")])
def test_paths_uids_and_types_match_the_runtime_tree(path: str) -> None:
    loaded, graph = loaded_graph(path)
    tree = build_program(loaded, leaf_factory)
    assert {n.path for n in tree.nodes} == {graph.nodes[u]["path"] for u in graph.nodes}
    assert len(tree.nodes) == graph.number_of_nodes()
    for rt in tree.nodes:
        attrs = graph.nodes[rt.uid]
        assert attrs["path"] == rt.path
        assert attrs["name"] == rt.name
    # the runtime's parent/child structure is the graph's, in order
    for rt in tree.nodes:
        kids = [c.uid for c in getattr(rt, "children", [])]
        if kids:
            assert children(graph, rt.uid) == kids


def test_hello_nodes_edges_and_attributes() -> None:
    _, graph = loaded_graph(HELLO)
    assert graph.graph["main_tree"] == "Fetch" and graph.graph["format_version"] == FORMAT_VERSION
    assert roots(graph) == [1]
    assert nx.is_tree(graph)
    root = GraphNode.of(graph, 1)
    assert (root.type, root.kind, root.name, root.path, root.tree) == (
        "ReactiveSequence",
        "control",
        "while_safe",
        "while_safe",
        "Fetch",
    )
    assert (root.span.line, root.span.column) == (5, 5) and root.span.path.endswith("hello.xml")
    by_path = {graph.nodes[u]["path"]: u for u in graph.nodes}
    assert set(by_path) == {
        "while_safe",
        "IsCellSafe::2",
        "fetch",
        "Script::4",
        "MoveTo::5",
        "RetryUntilSuccessful::6",
        "Grasp::7",
        "Deliver::8",
        "Deliver::8/Sequence::9",
        "Deliver::8/MoveTo::10",
        "Deliver::8/Place::11",
    }
    sub = GraphNode.of(graph, by_path["Deliver::8"])
    assert (sub.kind, sub.subtree, sub.ports) == ("subtree", "Deliver", {"target": "{box_pose}"})
    grasp = GraphNode.of(graph, by_path["Grasp::7"])
    assert grasp.scripts == {"_onFailure": "attempts += 1"} and grasp.ports == {}
    assert GraphNode.of(graph, by_path["IsCellSafe::2"]).kind == "condition"
    assert GraphNode.of(graph, by_path["Deliver::8/MoveTo::10"]).tree == "Deliver"
    assert children(graph, by_path["fetch"]) == [4, 5, 6, 8]
    assert [graph.edges[3, c]["order"] for c in children(graph, 3)] == [0, 1, 2, 3]


def test_experiment_expands_each_subtree_instance() -> None:
    _, graph = loaded_graph(EXPERIMENT)
    assert graph.number_of_nodes() == 37
    subtrees = [GraphNode.of(graph, u) for u in graph.nodes if graph.nodes[u]["kind"] == "subtree"]
    assert [s.path for s in subtrees] == ["pp_gear1", "pp_gear2", "pp_rotor", "pp_stator"]
    for s in subtrees:
        (seq,) = children(graph, s.uid)
        assert graph.nodes[seq]["path"] == f"{s.path}/Sequence::{seq}"
        leaves = [graph.nodes[c]["path"] for c in children(graph, seq)]
        assert leaves == [
            f"{s.path}/approach",
            f"{s.path}/Pick::{seq + 2}",
            f"{s.path}/to_box",
            f"{s.path}/Place::{seq + 4}",
        ]
    root = GraphNode.of(graph, 1)
    assert root.type == "SequenceCosts" and root.ports["tasks"] == "gear1;gear2;rotor;stator"


@pytest.mark.parametrize("path", [HELLO, EXPERIMENT])
def test_node_link_validates_against_the_schema_and_round_trips(path: str) -> None:
    loaded, graph = loaded_graph(path)
    jsonschema.Draft7Validator.check_schema(SCHEMA)
    jsonschema.validate(json.loads(json.dumps(dump_graph(graph, loaded.document))), SCHEMA)  # the file compile writes
    data = json.loads(json.dumps(to_node_link(graph)))
    assert [n["id"] for n in data["nodes"]] == list(range(1, graph.number_of_nodes() + 1))
    back = from_node_link(data)
    assert back.graph == graph.graph
    assert dict(back.nodes(data=True)) == dict(graph.nodes(data=True))
    assert sorted(back.edges(data="order")) == sorted(graph.edges(data="order"))


def test_schema_rejects_a_broken_graph() -> None:
    loaded, graph = loaded_graph(HELLO)
    data = json.loads(json.dumps(dump_graph(graph, loaded.document)))
    jsonschema.validate(data, SCHEMA)
    kind = data["nodes"][0]["kind"]
    data["nodes"][0]["kind"] = "widget"
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(data, SCHEMA)
    data["nodes"][0]["kind"] = kind
    jsonschema.validate(data, SCHEMA)
    del data["graph"]["document"]
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(data, SCHEMA)


def test_from_node_link_refuses_other_formats() -> None:
    with pytest.raises(ValueError, match="costbt-graph"):
        from_node_link({"graph": {"format": "x"}, "nodes": [], "edges": []})


def test_undefined_and_recursive_subtrees_raise_located_diagnostics(tmp_path: Path) -> None:
    src = tmp_path / "rec.xml"
    src.write_text(
        '<root BTCPP_format="4" main_tree_to_execute="A">\n'
        '  <BehaviorTree ID="A"><Sequence><SubTree ID="B"/></Sequence></BehaviorTree>\n'
        '  <BehaviorTree ID="B"><SubTree ID="A"/></BehaviorTree>\n'
        "</root>\n"
    )
    loaded = load(str(src))
    assert loaded.document is not None
    trees = loaded.document.tree_map()
    with pytest.raises(DiagnosticError) as info:
        build_graph(trees, "A", loaded.catalogue, source=str(src))
    (diag,) = info.value.diagnostics
    assert "recursive subtree 'A'" in diag.message and diag.span.line == 3
    with pytest.raises(DiagnosticError, match="not defined"):
        build_graph(trees, "Nope", loaded.catalogue)
