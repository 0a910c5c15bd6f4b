"""Regression tests for defects found by reviewing the public API (each failed before its fix)."""

from __future__ import annotations

import asyncio
import functools
import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from costbt_dsl import (
    AsyncActionNode,
    DiagnosticError,
    Factory,
    InputPort,
    NodeError,
    NodeStatus,
    StatefulActionNode,
    SyncActionNode,
    VirtualClock,
    WallClock,
)

COSTBT = str(Path(sys.executable).parent / "costbt")


def xml(body: str) -> str:
    return f'<root BTCPP_format="4" main_tree_to_execute="M"><BehaviorTree ID="M">{body}</BehaviorTree></root>'


def test_a_numpy_bool_from_a_condition_is_success_or_failure() -> None:
    factory = Factory()
    distance = [0.5]

    @factory.condition
    def Near(node):  # type: ignore[no-untyped-def]  # noqa: N802
        return np.linalg.norm(np.array([distance[0], 0.0])) < 1.0  # a numpy.bool_, equal to 1 when true

    assert factory.create_tree_from_text(xml("<Near/>")).tick_once() is NodeStatus.SUCCESS  # not RUNNING
    distance[0] = 2.0
    assert factory.create_tree_from_text(xml("<Near/>")).tick_once() is NodeStatus.FAILURE


def test_parallel_thresholds_read_from_the_blackboard_are_tested_every_tick() -> None:
    body = '<Parallel success_count="{need}"><AlwaysSuccess/><Sleep msec="10000"/><Sleep msec="10000"/></Parallel>'
    tree = Factory().create_tree_from_text(xml(body), blackboard={"need": 3}, clock=VirtualClock())
    assert tree.tick_exactly_once() is NodeStatus.RUNNING
    tree.blackboard.set("need", 1)  # one child succeeded already
    assert tree.tick_exactly_once() is NodeStatus.SUCCESS


class Stubborn(StatefulActionNode):
    """RUNNING for ever; its halt raises (``boom``) or records it."""

    def setup(self, log: list[str] | None = None) -> None:
        self.log = log if log is not None else []

    def on_start(self) -> NodeStatus:
        return NodeStatus.RUNNING

    def on_running(self) -> NodeStatus:
        return NodeStatus.RUNNING

    def on_halted(self) -> None:
        self.log.append(self.name)
        if self.name == "boom":
            raise RuntimeError("brake stuck")


def test_a_halt_that_raises_does_not_stop_the_other_halts() -> None:
    log: list[str] = []
    factory = Factory()
    factory.register(Stubborn, params={"log": log})
    tree = factory.create_tree_from_text(
        xml('<Parallel><Stubborn name="boom"/><Stubborn name="arm"/><Stubborn name="drive"/></Parallel>')
    )
    assert tree.tick_once() is NodeStatus.RUNNING
    with pytest.raises(NodeError, match="brake stuck"):
        tree.halt()
    assert sorted(log) == ["arm", "boom", "drive"] and tree.running_nodes() == []


def test_a_node_error_halts_every_running_node_even_when_a_halt_raises() -> None:
    log: list[str] = []
    factory = Factory()
    factory.register(Stubborn, params={"log": log})

    @factory.action
    def Crash(node):  # type: ignore[no-untyped-def]  # noqa: N802
        raise ValueError("sensor fault")

    tree = factory.create_tree_from_text(
        xml('<Parallel><Stubborn name="boom"/><Stubborn name="arm"/><Crash/></Parallel>')
    )
    with pytest.raises(NodeError, match="sensor fault"):
        tree.tick_once()
    assert sorted(log) == ["arm", "boom"] and tree.running_nodes() == []


class Pause(AsyncActionNode):
    async def run(self) -> NodeStatus:
        await asyncio.sleep(30)
        return NodeStatus.SUCCESS


def test_sync_ticks_inside_a_running_loop_are_refused_clearly() -> None:
    factory = Factory()
    factory.register(Pause)

    async def main() -> None:
        tree = factory.create_tree_from_text(xml("<Pause/>"), clock=VirtualClock())
        with pytest.raises(RuntimeError, match="use the \\*_async methods"):
            tree.tick_while_running()

    asyncio.run(main())


def test_async_ticks_of_tasks_on_the_trees_own_loop_are_refused_clearly() -> None:
    factory = Factory()
    factory.register(Pause)
    tree = factory.create_tree_from_text(xml("<Pause/>"), clock=VirtualClock())
    assert tree.tick_once() is NodeStatus.RUNNING  # the task is on the tree's own loop

    async def main() -> None:
        with pytest.raises(RuntimeError, match="run on the tree's own loop"):
            await tree.tick_once_async()

    asyncio.run(main())
    tree.close()


def test_a_task_cancelled_outside_the_tree_is_an_error_not_a_failure() -> None:
    factory = Factory()
    factory.register(Pause)
    tree = factory.create_tree_from_text(xml("<Pause/>"))

    async def start() -> None:
        assert await tree.tick_once_async() is NodeStatus.RUNNING

    asyncio.run(start())  # asyncio.run cancels the task when its loop ends
    with pytest.raises(NodeError, match="cancelled outside the tree"):
        tree.tick_once()


def test_an_error_in_a_cancelled_coroutines_clean_up_is_raised_by_halt_async() -> None:
    factory = Factory()

    class Arm(AsyncActionNode):
        async def run(self) -> NodeStatus:
            try:
                await asyncio.sleep(30)
            finally:
                raise RuntimeError("motor controller did not stop")
            return NodeStatus.SUCCESS  # never reached

    factory.register(Arm)

    async def main() -> None:
        tree = factory.create_tree_from_text(xml("<Arm/>"))
        await tree.tick_once_async()
        await asyncio.sleep(0)
        with pytest.raises(NodeError, match="motor controller did not stop"):
            await tree.halt_async()

    asyncio.run(main())


def test_an_async_error_is_not_lost_when_the_node_is_halted_first() -> None:
    factory = Factory()
    go = [True, False]

    @factory.condition
    def Go(node):  # type: ignore[no-untyped-def]  # noqa: N802
        return go.pop(0)

    @factory.action
    async def Fly(node):  # type: ignore[no-untyped-def]  # noqa: N802
        await asyncio.sleep(0.5)
        raise RuntimeError("no wings")

    clock = VirtualClock()
    tree = factory.create_tree_from_text(xml("<ReactiveSequence><Go/><Fly/></ReactiveSequence>"), clock=clock)
    assert tree.tick_once() is NodeStatus.RUNNING
    clock.advance(1.0)  # the coroutine raises before the next tick, whose condition then fails: Fly is halted
    with pytest.raises(NodeError, match="no wings"):
        tree.tick_once()
    assert go == []


def test_setup_errors_and_wrong_params_are_located() -> None:
    class NeedsRobot(SyncActionNode):
        def setup(self, robot: str | None = None) -> None:
            if robot is None:
                raise ConnectionError("robot client unreachable")  # the line reported

        def tick(self) -> NodeStatus:
            return NodeStatus.SUCCESS

    factory = Factory()
    with pytest.raises(DiagnosticError, match="does not take the params given \\(robbot\\)"):
        factory.register(NeedsRobot, params={"robbot": "base"})
    factory.register(NeedsRobot)
    with pytest.raises(DiagnosticError) as info:
        factory.create_tree_from_text(xml("<NeedsRobot/>"))
    [d] = info.value.diagnostics
    assert d.code == "BLD001" and "ConnectionError: robot client unreachable" in d.message
    assert f"(at {__file__}:" in d.message
    with pytest.raises(DiagnosticError, match="params are for node classes"):
        factory.register(lambda node: True, "Quick", params={"x": 1})


def test_tick_while_running_wakes_for_a_timer_under_a_wall_clock(monkeypatch: pytest.MonkeyPatch) -> None:
    from costbt_dsl.api import tree as tree_module

    waits: list[float] = []
    real_sleep = tree_module.time.sleep

    def sleep(seconds: float) -> None:
        waits.append(seconds)
        real_sleep(seconds)

    monkeypatch.setattr(tree_module.time, "sleep", sleep)
    tree = Factory().create_tree_from_text(xml('<Sleep msec="50"/>'), clock=WallClock())
    assert tree.tick_while_running(1.0) is NodeStatus.SUCCESS
    assert waits and max(waits) <= 0.05  # woken by the Sleep's deadline, not after the 1 s period


def test_an_error_inside_a_library_call_names_the_users_line() -> None:
    factory = Factory()

    @factory.action
    def Parse(node):  # type: ignore[no-untyped-def]  # noqa: N802
        json.loads("{not json")  # the user's line, not json/decoder.py's
        return NodeStatus.SUCCESS

    with pytest.raises(NodeError) as info:
        factory.create_tree_from_text(xml("<Parse/>")).tick_once()
    assert info.value.source is not None
    assert (info.value.source.path, info.value.source.line) == (__file__, Parse.__code__.co_firstlineno + 2)


def write(path: Path, text: str) -> Path:
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


def test_a_package_named_by_file_and_by_module_loads_once(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    write(tmp_path / "helpers_for_beep.py", "MESSAGE = 'beep'\n")
    package = write(
        tmp_path / "beep_nodes.py",
        """
        import helpers_for_beep  # a module beside the package file

        def register(factory):
            factory.register(lambda node: helpers_for_beep.MESSAGE == "beep", "Beep", kind="condition")
        """,
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    factory = Factory()
    assert [r.id for r in factory.load_nodes(str(package))] == ["Beep"]
    assert factory.load_nodes("beep_nodes") == []  # the same register function: not again, no NODE002
    assert factory.create_tree_from_text(xml("<Beep/>")).tick_once() is NodeStatus.SUCCESS


def test_a_failing_tree_leaves_an_existing_trace_alone(tmp_path: Path) -> None:
    trace = tmp_path / "run.jsonl"
    trace.write_text("the last good run\n")
    factory = Factory()

    class Broken(SyncActionNode):
        def setup(self) -> None:
            raise OSError("no camera")

    factory.register(Broken)
    with pytest.raises(DiagnosticError):
        factory.create_tree_from_text(xml("<Broken/>"), trace=trace)
    assert trace.read_text() == "the last good run\n"


def test_odd_callables_and_observers() -> None:
    factory = Factory()

    def ok(node, value):  # type: ignore[no-untyped-def]
        """Docstring of ok."""
        return value

    class Mover:
        async def __call__(self, node):  # type: ignore[no-untyped-def]
            await asyncio.sleep(0.1)
            return NodeStatus.SUCCESS

    part = factory.register(functools.partial(ok, value=True), "Partial")
    assert part.spec.doc == ""  # not functools.partial's own docstring
    mover = factory.register(Mover())
    assert mover.id == "Mover" and mover.kind == "action"
    tree = factory.create_tree_from_text(xml("<Sequence><Partial/><Mover/></Sequence>"), clock=VirtualClock())
    assert tree.tick_while_running(0.05) is NodeStatus.SUCCESS
    with pytest.raises(TypeError, match="is not an observer"):
        factory.create_tree_from_text(xml("<Partial/>"), observers=[object()])
    spec = factory.register(lambda node: True, "Limit", ports=[InputPort("limit", float, default=None)]).spec
    assert spec.ports[0].default is None  # default=None is no default, not the text "None"


def test_sweep_takes_nodes_and_reports_a_broken_package(tmp_path: Path) -> None:
    write(tmp_path / "broken.py", "def register(factory):\n    raise OSError('no robot')\n")
    r = subprocess.run(
        [COSTBT, "sweep", "x.xml", "--grid", "eta=0:1:0.5", "-o", "out", "--nodes", "broken.py"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert r.returncode == 1 and "error[NODE001]" in r.stderr and "no robot" in r.stderr, r.stderr


def test_the_apis_trace_file_is_guarded_as_the_commands_is(tmp_path: Path) -> None:
    """Issue 13, item 19 in the library: one writer per trace, never the tree's own file, a full disk said."""
    from costbt_dsl import DiagnosticError, Factory

    tree_file = tmp_path / "t.xml"
    tree_file.write_text(
        '<root BTCPP_format="4"><BehaviorTree ID="M"><AlwaysSuccess/></BehaviorTree></root>', encoding="utf-8"
    )
    factory = Factory()
    first = factory.create_tree(str(tree_file), trace=tmp_path / "run.jsonl")
    try:
        with pytest.raises(DiagnosticError) as locked:
            factory.create_tree(str(tree_file), trace=tmp_path / "run.jsonl")
        assert [d.code for d in locked.value.diagnostics] == ["RUN005"]
    finally:
        first.close()
    with pytest.raises(DiagnosticError) as clash:
        factory.create_tree(str(tree_file), trace=tree_file)
    assert [d.code for d in clash.value.diagnostics] == ["RUN004"]
    assert "AlwaysSuccess" in tree_file.read_text(encoding="utf-8")
    with pytest.raises(DiagnosticError) as full:
        factory.create_tree(str(tree_file), trace="/dev/full")
    assert [d.code for d in full.value.diagnostics] == ["RUN006"]
