"""The Factory as a user drives it: registering, ports, validation, node packages, observers, traces, costs.

Only ``from costbt_dsl import ...`` is used (``test_public_only.py`` checks that).
"""

from __future__ import annotations

import io
import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from costbt_dsl import (
    BidirectionalPort,
    DiagnosticError,
    Factory,
    InputPort,
    NodeError,
    NodeStatus,
    Observer,
    OutputPort,
    StatefulActionNode,
    SyncActionNode,
    VirtualClock,
)

REPO = Path(__file__).resolve().parents[2]
COSTBT = str(Path(sys.executable).parent / "costbt")


def xml(body: str, models: str = "") -> str:
    """A BT.CPP v4 document whose main tree ``Main`` is ``body``."""
    return (
        f'<root BTCPP_format="4" main_tree_to_execute="Main">\n<BehaviorTree ID="Main">\n{body}\n</BehaviorTree>\n'
        f"{models}</root>\n"
    )


def codes(exc: pytest.ExceptionInfo[DiagnosticError]) -> list[str]:
    """``CODE line:col`` of each diagnostic."""
    return [f"{d.code} {d.span.line}:{d.span.column}" for d in exc.value.diagnostics]


class Measure(SyncActionNode):
    """Reads typed inputs, writes outputs."""

    provided_ports = (
        InputPort("count", int),
        InputPort("gain", float, default=0.5),
        InputPort("enabled", bool, default=True),
        InputPort("label", str, default="none"),
        OutputPort("reading"),
        BidirectionalPort("total", int, default="{total}"),
    )

    def tick(self) -> NodeStatus:
        count = self.get_input("count")
        gain = self.get_input("gain")
        assert type(count) is int and type(gain) is float and type(self.get_input("enabled")) is bool
        self.set_output("reading", f"{self.get_input('label')}:{count * gain}")
        self.set_output("total", self.get_input("total", 0) + count)
        return NodeStatus.SUCCESS


# ------------------------------------------------------------------------------------------
# Ports
# ------------------------------------------------------------------------------------------


def test_ports_convert_like_btcpp_and_write_the_blackboard() -> None:
    factory = Factory()
    factory.register(Measure)
    tree = factory.create_tree_from_text(
        xml('<Sequence><Measure count="3" gain="2" enabled="true" reading="{r}"/><Measure count="{n}"/></Sequence>'),
        blackboard={"n": "4"},  # a string on the blackboard converts as BT.CPP converts it
    )
    assert tree.tick_once() is NodeStatus.SUCCESS
    assert tree.blackboard.get("r") == "none:6.0"
    assert tree.blackboard.get("total") == 7  # both write the default entry {total}


def test_an_unmapped_output_writes_nothing_and_a_missing_input_stops_the_run() -> None:
    factory = Factory()
    factory.register(Measure)

    @factory.action("Peek", ports=[InputPort("key")])
    def peek(node):  # type: ignore[no-untyped-def]
        node.get_input("key")
        return NodeStatus.SUCCESS

    assert factory.create_tree_from_text(xml('<Measure count="1"/>')).tick_once() is NodeStatus.SUCCESS
    tree = factory.create_tree_from_text(xml('<Peek key="{missing}"/>'))
    with pytest.raises(NodeError, match="blackboard entry 'missing' is not set") as info:
        tree.tick_once()
    assert info.value.source is not None and info.value.source.path == __file__


def test_the_python_declaration_gives_the_same_located_diagnostics_as_a_model() -> None:
    factory = Factory()
    factory.register(Measure)
    body = '<Sequence>\n<Measure count="x"/>\n<Measure colour="red" count="1"/>\n<Measure/>\n</Sequence>'
    loaded = factory.load_text(xml(body), path="cell.xml")
    found = [(d.code, str(d.span)) for d in loaded.diagnostics]
    assert ("PORT203", "cell.xml:4:10") in found  # count="x" is not an int
    assert ("PORT201", "cell.xml:5:10") in found  # colour is not a port
    assert ("PORT202", "cell.xml:6:1") in found  # count is required (a warning, as BT.CPP loads it)
    model = '<TreeNodesModel><Action ID="Measure"><input_port name="count" type="int"/></Action></TreeNodesModel>\n'
    as_model = Factory().load_text(xml(body, model), path="cell.xml")
    same = [(d.code, str(d.span)) for d in as_model.diagnostics if d.code in ("PORT201", "PORT202", "PORT203")]
    assert sorted(same) == sorted(f for f in found if f[0] in ("PORT201", "PORT202", "PORT203"))
    with pytest.raises(DiagnosticError) as info:
        factory.create_tree(loaded)
    assert "PORT203 4:10" in codes(info)


def test_python_ports_win_over_a_tree_nodes_model_of_the_same_id() -> None:
    factory = Factory()
    factory.register(Measure)
    model = '<TreeNodesModel><Action ID="Measure"><input_port name="colour"/></Action></TreeNodesModel>\n'
    loaded = factory.load_text(xml('<Measure count="1" colour="red"/>', model))
    assert [d.code for d in loaded.diagnostics] == ["PORT201"]


# ------------------------------------------------------------------------------------------
# Registering
# ------------------------------------------------------------------------------------------


def test_registration_mistakes_are_located_at_the_users_code() -> None:
    factory = Factory()
    factory.register(Measure)
    with pytest.raises(DiagnosticError) as info:
        factory.register(Measure)
    [d] = info.value.diagnostics
    assert d.code == "NODE002" and "registered already" in d.message and d.span.path == __file__
    with pytest.raises(DiagnosticError, match="built-in node type"):
        factory.register(Measure, "Sequence")

    class NotANode:
        pass

    with pytest.raises(DiagnosticError, match="is not a node class"):
        factory.register(NotANode)
    with pytest.raises(DiagnosticError, match="'bad name' is not a valid port name"):
        factory.register(Measure, "Other", ports=[InputPort("bad name")])
    with pytest.raises(DiagnosticError, match="declared twice"):
        factory.register(Measure, "Other", ports=[InputPort("a"), OutputPort("a")])
    with pytest.raises(DiagnosticError, match="is a action, not a condition"):
        factory.register(Measure, "Other", kind="condition")
    assert factory.register(Measure, "Measure", replace=True).id == "Measure"


def test_catalogue_carries_the_registered_specs() -> None:
    factory = Factory()
    reg = factory.register(Measure, description="take a measurement")
    spec = factory.catalogue["Measure"]
    assert spec is reg.spec and spec.kind == "action" and spec.doc == "take a measurement"
    assert [(p.name, p.direction, p.type, p.default) for p in spec.ports] == [
        ("count", "input", "int", None),
        ("gain", "input", "double", "0.5"),
        ("enabled", "input", "bool", "true"),
        ("label", "input", "string", "none"),
        ("reading", "output", "any", None),
        ("total", "inout", "int", "{total}"),
    ]
    assert reg.origin == "python" and reg.source is not None and reg.source.path == __file__


# ------------------------------------------------------------------------------------------
# Node packages
# ------------------------------------------------------------------------------------------


def write(path: Path, text: str) -> str:
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return str(path)


def test_a_node_package_file_registers_its_nodes(tmp_path: Path) -> None:
    package = write(
        tmp_path / "my_nodes.py",
        """
        from costbt_dsl import NodeStatus

        def register(factory):
            @factory.condition("DoorOpen")
            def door_open(node):
                return NodeStatus.SUCCESS
        """,
    )
    factory = Factory()
    [reg] = factory.load_nodes(package)
    assert reg.id == "DoorOpen" and reg.origin == "my_nodes.py"
    assert factory.create_tree_from_text(xml("<DoorOpen/>")).tick_once() is NodeStatus.SUCCESS


@pytest.mark.parametrize(
    ("text", "line", "message"),
    [
        ("x = 1\ndef register(factory):\n    1/0\n", 3, "ZeroDivisionError: division by zero"),
        ("import no_such_module_here\n", 1, "ModuleNotFoundError"),
        ("def register(factory)\n", 1, "SyntaxError"),
        ("x = 1\n", 1, "defines no register(factory) function"),
    ],
)
def test_a_broken_node_package_is_one_located_diagnostic(tmp_path: Path, text: str, line: int, message: str) -> None:
    package = write(tmp_path / "broken.py", text)
    with pytest.raises(DiagnosticError) as info:
        Factory().load_nodes(package)
    [d] = info.value.diagnostics
    assert d.code == "NODE001" and message in d.message
    assert (Path(d.span.path).resolve(), d.span.line) == (Path(package).resolve(), line)


# ------------------------------------------------------------------------------------------
# Observers, traces, the cost model
# ------------------------------------------------------------------------------------------


def test_a_users_observer_and_the_trace_writer_see_the_same_run(tmp_path: Path) -> None:
    factory = Factory()

    class Wait(StatefulActionNode):
        def on_start(self) -> NodeStatus:
            return NodeStatus.RUNNING

        def on_running(self) -> NodeStatus:
            return NodeStatus.SUCCESS

    factory.register(Wait)

    class Count(Observer):
        def __init__(self) -> None:
            self.leaves = 0
            self.roots: list[int] = []

        def on_leaf(self, node, status):  # type: ignore[no-untyped-def]
            self.leaves += 1

        def on_root(self, status: int) -> None:
            self.roots.append(status)

    count = Count()
    trace = tmp_path / "deep" / "run.jsonl"
    with factory.create_tree_from_text(
        xml("<Sequence><Wait/><Wait/></Sequence>"), observers=[count], trace=trace, clock=VirtualClock()
    ) as tree:
        assert tree.tick_while_running() is NodeStatus.SUCCESS
    events = [json.loads(line) for line in trace.read_text().splitlines()]
    assert events[0]["event"] == "start" and events[-1] == {"event": "end", "ticks": 3, "status": "SUCCESS"}
    assert count.leaves == sum(e["event"] == "leaf" for e in events) == 4
    assert count.roots == [NodeStatus.RUNNING, NodeStatus.RUNNING, NodeStatus.SUCCESS]


def test_the_error_event_names_the_users_line() -> None:
    factory = Factory()

    @factory.action
    def Crash(node):  # type: ignore[no-untyped-def]  # noqa: N802
        raise KeyError("gripper")

    stream = io.StringIO()
    tree = factory.create_tree_from_text(xml("<Crash/>"), trace=stream)
    with pytest.raises(NodeError):
        tree.tick_once()
    [error] = [json.loads(x) for x in stream.getvalue().splitlines() if '"error"' in x]
    assert error["source"] == {"path": __file__, "line": Crash.__code__.co_firstlineno + 2}
    assert error["message"].startswith("KeyError: 'gripper'")


class Move(StatefulActionNode):
    """Plays trees/paper/experiment.script.yaml's MoveTo scripts: ``approach`` RUNNING ×3 then SUCCESS,
    ``to_box`` RUNNING ×2 then SUCCESS; like a script, a halt neither consumes nor rewinds it."""

    provided_ports = (InputPort("target", str),)

    def setup(self) -> None:
        self.played = 0
        self.length = 4 if self.name == "approach" else 3

    def on_start(self) -> NodeStatus:
        return self.on_running()

    def on_running(self) -> NodeStatus:
        self.played += 1
        return NodeStatus.SUCCESS if self.played >= self.length else NodeStatus.RUNNING


def experiment_factory() -> Factory:
    factory = Factory()
    factory.register(Move, "MoveTo")

    @factory.condition("IsHumanDoing", ports=[InputPort("task", str)])
    def is_human_doing(node):  # type: ignore[no-untyped-def]
        return False

    for name in ("Pick", "Place"):
        factory.register(lambda node: NodeStatus.SUCCESS, name, ports=[InputPort("object", str)])
    return factory


def test_sequence_costs_plans_exactly_as_costbt_run_does(tmp_path: Path) -> None:
    tree_file = REPO / "trees" / "paper" / "experiment.xml"
    script = REPO / "trees" / "paper" / "experiment.script.yaml"
    cli_trace = tmp_path / "cli.jsonl"
    subprocess.run(
        [COSTBT, "run", str(tree_file), "--script", str(script), "--ticks", "24", "--trace", str(cli_trace)],
        check=True,
        capture_output=True,
    )
    clock = VirtualClock()
    bb = {
        "robot_position": [0.5, 1.2, 0.0],
        "human_present": False,
        "human_position": [-1.0, 1.0, 0.0],
        "task_claims": {},
        "tasks_done": [],
    }
    events = {
        5: {"human_present": True, "human_position": [-0.3, 1.0, 0.0]},
        8: {"task_claims": {"rotor": "human"}},
        14: {"tasks_done": ["rotor"], "task_claims": {}},
        15: {"task_claims": {"gear1": "human"}},
        20: {"tasks_done": ["rotor", "gear1"], "task_claims": {}},
    }
    api_trace = io.StringIO()
    tree = experiment_factory().create_tree(str(tree_file), blackboard=bb, clock=clock, trace=api_trace)
    for k in range(1, 25):
        if k > 1:
            clock.advance(1.0)
        for key, value in events.get(k, {}).items():
            tree.blackboard.set(key, value)
        tree.tick_once()
    tree.close()

    def cost_events(lines: list[str]) -> list[dict[str, object]]:
        return [e for e in map(json.loads, lines) if e["event"] in ("costs", "plan", "leaf", "root")]

    expected = cost_events(cli_trace.read_text().splitlines())
    assert any(e["event"] == "plan" for e in expected) and any(e["event"] == "costs" for e in expected)
    assert cost_events(api_trace.getvalue().splitlines()) == expected


# ------------------------------------------------------------------------------------------
# Documents
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["hello.xml", "hello.yaml", "hello.cbt"])
def test_every_syntax_loads_from_a_path_or_text(name: str) -> None:
    path = REPO / "trees" / name
    factory = Factory()
    by_path = factory.load(path, allow_unknown=True)
    by_text = factory.load_text(path.read_text(encoding="utf-8"), path.suffix[1:], allow_unknown=True)
    assert by_path.ok and by_text.ok and by_path.main_tree == by_text.main_tree


def test_a_bad_document_raises_every_diagnostic_at_once() -> None:
    with pytest.raises(DiagnosticError) as info:
        Factory().create_tree_from_text(xml("<Sequence><Nope/><Inverter/></Sequence>"))
    assert sorted(d.code for d in info.value.diagnostics) == ["BT101", "BT103"]
    with pytest.raises(DiagnosticError, match="no tree 'Other'"):
        Factory().create_tree_from_text(xml("<AlwaysSuccess/>"), main_tree="Other")
    with pytest.raises(DiagnosticError, match="unknown syntax"):
        Factory().create_tree_from_text("x", syntax="json")


def test_a_compiled_graph_json_builds_the_same_tree(tmp_path: Path) -> None:
    source = tmp_path / "cell.xml"
    source.write_text(xml('<Sequence><Measure count="2" reading="{r}"/><Measure count="{n}"/></Sequence>'))
    nodes = tmp_path / "measure_nodes.py"
    write(
        nodes,
        """
        from costbt_dsl import InputPort, NodeStatus, OutputPort

        def register(factory):
            @factory.action("Measure", ports=[InputPort("count", int), OutputPort("reading")])
            def measure(node):
                node.set_output("reading", node.get_input("count") * 10)
                return NodeStatus.SUCCESS
        """,
    )
    done = subprocess.run(
        [COSTBT, "compile", str(source), "--nodes", str(nodes), "-o", str(tmp_path)], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    factory = Factory()
    factory.load_nodes(str(nodes))
    results = []
    for path in (source, tmp_path / "cell.graph.json"):
        tree = factory.create_tree(path, blackboard={"n": 3})
        results.append((tree.tick_once(), tree.blackboard.get("r"), [n.path for n in tree.nodes]))
    assert results[0] == results[1] and results[0][:2] == (NodeStatus.SUCCESS, 20)
