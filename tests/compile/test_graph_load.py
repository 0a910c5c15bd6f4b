"""Graph files run as their sources do: the embedded document round trip, byte-identical traces, GRAPH0xx.

For the example, the paper's trees and random trees (SubTrees with remapped and auto-remapped ports,
scripts, pre/post-conditions, blackboard events), the dry-run trace of the compiled graph must be the
same bytes as the trace of the source.
"""

from __future__ import annotations

import io
import json
import os
import random
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from costbt_dsl.backend import RunRequest
from costbt_dsl.backend import load as load_backend
from costbt_dsl.compile.graph import graph_from_loaded
from costbt_dsl.compile.graph_load import CODES, decode_document, dump_graph, encode_document, load_graph
from costbt_dsl.diagnostics import Diagnostic
from costbt_dsl.loader import Loaded, load
from costbt_dsl.runtime.runner import RunOptions
from costbt_dsl.runtime.trace import TraceWriter

REPO = Path(__file__).resolve().parents[2]
TREES = REPO / "trees"
PAIRS = [
    (TREES / "hello.xml", TREES / "hello.script.yaml"),
    (TREES / "paper" / "experiment.xml", TREES / "paper" / "experiment.script.yaml"),
    (TREES / "paper" / "simulation.xml", TREES / "paper" / "simulation.script.yaml"),
]


def trace_of(path: str, script: str | None, tick_mode: str = "once") -> str:
    """The dry-run trace of ``path``, loaded exactly as ``costbt run`` loads it."""
    backend = load_backend("dry-run")
    request = RunRequest(options=RunOptions(ticks=None, until_done=False, tick_mode=tick_mode), script=script)
    scripted = backend.leaf_names(request)
    loaded = load(path, allow_unknown=bool(scripted), known_leaves=scripted, warn_unknown=False)
    assert loaded.ok, [str(d) for d in loaded.diagnostics]
    stream = io.StringIO()
    writer = TraceWriter(stream, loaded.main_tree or "", "dry-run", tick_mode)
    backend.run(loaded, request, writer)
    return stream.getvalue()


def compile_to(source: Path, out: Path, loaded: Loaded | None = None) -> Path:
    """Write ``source``'s graph file into ``out`` as ``costbt compile`` does."""
    loaded = loaded or load(str(source), allow_unknown=True)
    assert loaded.document is not None and loaded.main_tree is not None
    graph = graph_from_loaded(loaded.document, loaded.catalogue, loaded.main_tree)
    target = out / (source.name.split(".")[0] + ".graph.json")
    target.write_text(json.dumps(dump_graph(graph, loaded.document), indent=1, ensure_ascii=False) + "\n")
    return target


@pytest.mark.parametrize(("source", "script"), PAIRS, ids=lambda p: Path(p).name)
def test_graph_trace_is_byte_identical_to_the_source_trace(tmp_path: Path, source: Path, script: Path) -> None:
    graph_file = compile_to(source, tmp_path)
    expected = trace_of(str(source), str(script))
    assert expected.count("\n") > 10
    assert trace_of(str(graph_file), str(script)) == expected


@pytest.mark.parametrize("path", sorted(TREES.rglob("*.xml")), ids=lambda p: p.name)
def test_embedded_document_decodes_to_an_equal_document(path: Path) -> None:
    loaded = load(str(path))
    assert loaded.document is not None
    data = json.loads(json.dumps(encode_document(loaded.document)))
    assert decode_document(data) == loaded.document


def test_corpus_documents_round_trip(shared_dir: Path) -> None:
    files = sorted((shared_dir / "corpus").rglob("*.xml"))
    assert len(files) > 20
    for path in files:
        loaded = load(str(path), allow_unknown=True)
        if loaded.document is None:
            continue
        data = json.loads(json.dumps(encode_document(loaded.document)))
        assert decode_document(data) == loaded.document, path


# --- random trees ---------------------------------------------------------------------------------

CONTROLS = ("Sequence", "Fallback", "ReactiveSequence", "ReactiveFallback", "SequenceWithMemory", "Parallel")
DECORATORS = ("Inverter", 'Repeat num_cycles="2"', 'RetryUntilSuccessful num_attempts="2"', "ForceSuccess")


class RandomDocument:
    """A random document with SubTrees (remapped and auto-remapped), scripts and scripted leaves."""

    def __init__(self, seed: int) -> None:
        self.rng = random.Random(seed)
        self.leaves: dict[str, object] = {}
        self.trees: dict[str, str] = {}

    def _attrs(self) -> str:
        r = self.rng.random()
        out = ""
        if r < 0.15:
            out += ' _skipIf="flag == 1"'
        elif r < 0.25:
            out += ' _while="flag == 0"'
        if self.rng.random() < 0.25:
            out += ' _onHalted="halts := halts + 1"'
        if self.rng.random() < 0.2:
            out += ' _onSuccess="count := count + 1"'
        return out

    def _leaf(self) -> str:
        name = f"L{len(self.leaves)}"
        pool = ["SUCCESS", "FAILURE", "RUNNING"]
        if self.rng.random() < 0.3:
            self.leaves[name] = {"kind": "condition", "returns": self.rng.choices(pool[:2], k=6), "cycle": True}
        else:
            self.leaves[name] = self.rng.choices(pool, k=self.rng.randint(1, 6))
        return f'<Step{self.rng.randint(0, 2)} name="{name}"{self._attrs()}/>'

    def _subtree(self, depth: int) -> str:
        tree_id = f"Sub{len(self.trees)}"
        self.trees[tree_id] = ""  # reserved: no recursion into itself
        body = self.node(depth - 1, allow_subtree=depth > 1)
        self.trees[tree_id] = f'<Sequence><Script code="x := x + 1"/>{body}</Sequence>'
        if self.rng.random() < 0.5:
            remap = 'x="{counter}" flag="{flag}" halts="{halts}" count="{count}"'
            return f'<SubTree ID="{tree_id}" name="call_{tree_id}" {remap}/>'
        return f'<SubTree ID="{tree_id}" _autoremap="true"/>'

    def node(self, depth: int, allow_subtree: bool = True) -> str:
        r = self.rng.random()
        if depth == 0 or r < 0.2:
            return self._leaf()
        if allow_subtree and r < 0.45:
            return self._subtree(depth)
        if r < 0.4:
            deco = self.rng.choice(DECORATORS)
            return f"<{deco}{self._attrs()}>{self.node(depth - 1, allow_subtree)}</{deco.split()[0]}>"
        kind = self.rng.choice(CONTROLS)
        kids = "".join(self.node(depth - 1, allow_subtree) for _ in range(self.rng.randint(1, 4)))
        extra = ' success_count="1" failure_count="1"' if kind == "Parallel" else ""
        return f"<{kind}{extra}{self._attrs()}>{kids}</{kind}>"

    def write(self, folder: Path) -> tuple[Path, Path]:
        main = self.node(self.rng.randint(2, 4))
        body = f'<BehaviorTree ID="Main"><Sequence><Script code="x := 0"/>{main}</Sequence></BehaviorTree>'
        body += "".join(f'<BehaviorTree ID="{t}">{xml}</BehaviorTree>' for t, xml in self.trees.items())
        source = folder / "random.xml"
        source.write_text(f'<root BTCPP_format="4" main_tree_to_execute="Main">{body}</root>\n')
        script = {
            "ticks": 25,
            "tick_mode": self.rng.choice(["once", "exactly-once"]),
            "blackboard": {"flag": 0, "halts": 0, "count": 0, "counter": 0},
            "leaves": self.leaves,
            "events": [{"before_tick": 5, "set": {"flag": 1}}, {"before_tick": 9, "set": {"flag": 0}}]
            + ([{"after_tick": 12, "halt_tree": True}] if self.rng.random() < 0.5 else []),
        }
        script_path = folder / "random.script.yaml"
        script_path.write_text(yaml.safe_dump(script, sort_keys=True))
        return source, script_path


@pytest.mark.parametrize("seed", range(25))
def test_random_tree_graph_trace_is_byte_identical(tmp_path: Path, seed: int) -> None:
    source, script = RandomDocument(seed).write(tmp_path)
    scripted = load_backend("dry-run").leaf_names(RunRequest(options=RunOptions(), script=str(script)))
    loaded = load(str(source), allow_unknown=True, known_leaves=scripted, warn_unknown=False)
    assert loaded.ok, [str(d) for d in loaded.diagnostics]
    graph_file = compile_to(source, tmp_path, loaded)
    expected = trace_of(str(source), str(script))
    assert '"event":"leaf"' in expected and '"event":"blackboard"' in expected
    assert trace_of(str(graph_file), str(script)) == expected


def test_a_raising_node_traces_the_same_error_and_span(tmp_path: Path) -> None:
    source = tmp_path / "raises.xml"
    source.write_text(
        '<root BTCPP_format="4" main_tree_to_execute="T">\n'
        '  <BehaviorTree ID="T">\n'
        '    <Sequence><Work name="w"/><SubTree ID="S"/></Sequence>\n'
        "  </BehaviorTree>\n"
        '  <BehaviorTree ID="S">\n'
        '    <Script code="y := missing + 1"/>\n'
        "  </BehaviorTree>\n"
        "</root>\n"
    )
    script = tmp_path / "raises.script.yaml"
    script.write_text("leaves: {w: [RUNNING, SUCCESS]}\n")
    graph_file = compile_to(source, tmp_path)
    expected = trace_of(str(source), str(script))
    assert '"event":"error"' in expected and '"line":6' in expected
    assert trace_of(str(graph_file), str(script)) == expected


def test_costbt_run_accepts_the_graph_file(tmp_path: Path) -> None:
    source, script = PAIRS[1]
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    out = tmp_path / "out"
    compile_cmd = [sys.executable, "-m", "costbt_dsl", "compile", str(source), "-o", str(out)]
    subprocess.run(compile_cmd, check=True, capture_output=True, env=env)
    traces = []
    for i, path in enumerate([str(source), str(out / "experiment.graph.json")]):
        trace = tmp_path / f"t{i}.jsonl"
        run = [sys.executable, "-m", "costbt_dsl", "run", path, "--backend", "dry-run", "--script", str(script)]
        proc = subprocess.run([*run, "--trace", str(trace)], capture_output=True, text=True, env=env)
        assert proc.returncode == 0, proc.stderr
        assert proc.stdout.startswith("SUCCESS after ")
        traces.append((proc.stdout, trace.read_bytes()))
    assert traces[0] == traces[1]


# --- GRAPH0xx diagnostics -------------------------------------------------------------------------


def _good(tmp_path: Path) -> dict[str, object]:
    return json.loads(compile_to(TREES / "hello.xml", tmp_path).read_text())


def _write(tmp_path: Path, data: object) -> Path:
    path = tmp_path / "case.graph.json"
    path.write_text(json.dumps(data, indent=1) + "\n")
    return path


def _line_col(path: Path, needle: str, nth: int = 0) -> tuple[int, int]:
    """The 1-based line and column where the ``nth`` occurrence of ``needle`` starts."""
    text = path.read_text()
    at = -1
    for _ in range(nth + 1):
        at = text.index(needle, at + 1)
    line = text.count("\n", 0, at) + 1
    return line, at - (text.rfind("\n", 0, at) + 1) + 1


def _only(loaded: Loaded) -> Diagnostic:
    assert not loaded.ok and loaded.document is None
    assert len(loaded.diagnostics) == 1, loaded.diagnostics
    return loaded.diagnostics[0]


def _mutated(tmp_path: Path, change: str) -> tuple[Path, tuple[int, int]]:
    """A graph file broken as ``change`` says, and the line:col its diagnostic must name."""
    data = _good(tmp_path)
    graph = data["graph"]
    assert isinstance(graph, dict)
    nodes = data["nodes"]
    assert isinstance(nodes, list)
    if change == "version":
        graph["format_version"] = 99
        path = _write(tmp_path, data)
        line, col = _line_col(path, '"format_version"')
        return path, (line, col + len('"format_version": '))
    if change == "format":
        graph["format"] = "other"
        path = _write(tmp_path, data)
        line, col = _line_col(path, '"other"')
        return path, (line, col)
    if change == "no-document":
        del graph["document"]
        path = _write(tmp_path, data)
        line, col = _line_col(path, '"graph"')
        return path, (line, col + len('"graph": '))
    if change == "bad-field":
        doc = graph["document"]
        assert isinstance(doc, dict)
        doc["trees"][0]["root"]["name"] = 42
        path = _write(tmp_path, data)
        line, col = _line_col(path, "42")
        return path, (line, col)
    if change == "edited-node":
        nodes[3]["name"] = "renamed"
        path = _write(tmp_path, data)
        line, col = _line_col(path, '"renamed"')
        return path, (line, col)
    if change == "main-tree":
        graph["main_tree"] = "Other"
        path = _write(tmp_path, data)
        line, col = _line_col(path, '"Other"')
        return path, (line, col)
    raise AssertionError(change)


@pytest.mark.parametrize(
    ("change", "code"),
    [
        ("version", "GRAPH004"),
        ("format", "GRAPH003"),
        ("no-document", "GRAPH003"),
        ("bad-field", "GRAPH005"),
        ("edited-node", "GRAPH006"),
        ("main-tree", "GRAPH007"),
    ],
)
def test_malformed_graphs_are_located(tmp_path: Path, change: str, code: str) -> None:
    path, (line, col) = _mutated(tmp_path, change)
    d = _only(load_graph(str(path)))
    assert (d.code, d.span.path, d.span.line, d.span.column) == (code, str(path), line, col), str(d)
    assert "\n" not in d.message


def test_not_json_and_unreadable(tmp_path: Path) -> None:
    path = tmp_path / "broken.graph.json"
    path.write_text('{\n "graph": {\n  "format": "costbt-graph",,\n')
    d = _only(load(str(path)))
    assert (d.code, d.span.line, d.span.column) == ("GRAPH002", 3, 28)
    d = _only(load(str(tmp_path / "missing.graph.json")))
    assert (d.code, d.span.line, d.span.column) == ("GRAPH001", 1, 1)
    top = tmp_path / "list.graph.json"
    top.write_text("[1, 2]\n")
    d = _only(load(str(top)))
    assert (d.code, d.span.line, d.span.column) == ("GRAPH003", 1, 1)


def test_unknown_class_and_missing_field_are_located(tmp_path: Path) -> None:
    data = _good(tmp_path)
    doc = data["graph"]["document"]  # type: ignore[index]
    doc["trees"][0]["root"]["$"] = "Evil"
    path = _write(tmp_path, data)
    d = _only(load_graph(str(path)))
    line, col = _line_col(path, '"Evil"')
    assert (d.code, d.span.line, d.span.column) == ("GRAPH005", line, col) and "Evil" in d.message
    doc["trees"][0]["root"]["$"] = "Node"
    del doc["trees"][0]["root"]["id"]
    path = _write(tmp_path, data)
    d = _only(load_graph(str(path)))
    assert d.code == "GRAPH005" and "lacks its field 'id'" in d.message


def test_edited_edges_are_refused(tmp_path: Path) -> None:
    data = _good(tmp_path)
    edges = data["edges"]
    assert isinstance(edges, list)
    edges[0]["order"] = 5
    path = _write(tmp_path, data)
    d = _only(load_graph(str(path)))
    text = path.read_text()
    brace = text.rfind("{", 0, text.index('"order": 5'))  # the edge object's opening brace
    line = text.count("\n", 0, brace) + 1
    col = brace - text.rfind("\n", 0, brace)
    assert (d.code, d.span.line, d.span.column) == ("GRAPH006", line, col), str(d)


MUTATIONS = ("version", "format", "no-document", "bad-field", "edited-node", "main-tree")


def test_every_graph_code_is_emitted_with_its_line_and_column(tmp_path: Path) -> None:
    emitted: set[str] = set()
    for change in MUTATIONS:
        case = tmp_path / change
        case.mkdir()
        path, (line, col) = _mutated(case, change)
        d = _only(load_graph(str(path)))
        assert (d.span.line, d.span.column) == (line, col), str(d)
        emitted.add(d.code)
    broken = tmp_path / "broken.graph.json"
    broken.write_text("{\n  ]\n")
    d = _only(load_graph(str(broken)))
    assert (d.span.line, d.span.column) == (2, 3)
    emitted.add(d.code)
    d = _only(load_graph(str(tmp_path / "absent.graph.json")))
    assert (d.span.line, d.span.column) == (1, 1)
    emitted.add(d.code)
    assert emitted == set(CODES)


def test_cli_run_of_a_bad_graph_is_one_located_line(tmp_path: Path) -> None:
    path, (line, col) = _mutated(tmp_path, "version")
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    cmd = [sys.executable, "-m", "costbt_dsl", "run", str(path), "--backend", "dry-run"]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    assert proc.returncode == 1
    message = "graph format version 99 is not supported: this costbt reads version 1; compile the source again"
    assert proc.stderr == f"{path}:{line}:{col}: error[GRAPH004]: {message}\n"
