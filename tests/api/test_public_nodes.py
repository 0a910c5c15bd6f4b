"""The public API's node kinds, written as a user writes them: only ``from costbt_dsl import ...``.

Every contract of BT.CPP 4.10 that a user's node relies on: what each kind may return, the stateful
lifecycle, asyncio actions (cancelled exactly once on halt, in both tick modes, owned and joined
loops), custom decorators and controls with the halting discipline the base classes enforce, and
errors in user code located at the user's line.
"""

from __future__ import annotations

import asyncio

import pytest

from costbt_dsl import (
    AsyncActionNode,
    ControlNode,
    DecoratorNode,
    Factory,
    InputPort,
    NodeError,
    NodeStatus,
    Observer,
    StatefulActionNode,
    SyncActionNode,
    VirtualClock,
)

MODES = ("once", "exactly-once")


def xml(body: str, *trees: str) -> str:
    """A BT.CPP v4 document whose main tree ``Main`` is ``body``."""
    extra = "".join(trees)
    head = '<root BTCPP_format="4" main_tree_to_execute="Main">'
    return f'{head}<BehaviorTree ID="Main">{body}</BehaviorTree>{extra}</root>'


def tick(tree: object, mode: str) -> NodeStatus:
    """One root tick call in ``mode``."""
    return tree.tick_once() if mode == "once" else tree.tick_exactly_once()  # type: ignore[attr-defined]


class Leaves(Observer):
    """Records ``name:STATUS`` per leaf tick and the halted names."""

    def __init__(self) -> None:
        self.ticks: list[str] = []
        self.halts: list[str] = []

    def on_leaf(self, node, status):  # type: ignore[no-untyped-def]
        self.ticks.append(f"{node.name}:{NodeStatus(status).name}")

    def on_halt(self, node):  # type: ignore[no-untyped-def]
        self.halts.append(node.name)

    def take(self) -> tuple[list[str], list[str]]:
        out = (list(self.ticks), list(self.halts))
        self.ticks.clear()
        self.halts.clear()
        return out


# ------------------------------------------------------------------------------------------
# Functions and sync classes
# ------------------------------------------------------------------------------------------


def test_function_condition_and_action_with_bools_and_statuses() -> None:
    factory = Factory()
    calls: list[str] = []

    @factory.condition("BatteryOk", ports=[InputPort("level", float)])
    def battery_ok(node):  # type: ignore[no-untyped-def]
        return node.get_input("level") > 0.2

    @factory.action
    def Beep(node):  # type: ignore[no-untyped-def]  # noqa: N802 - a node ID
        calls.append(node.name)
        return NodeStatus.SUCCESS

    tree = factory.create_tree_from_text(xml('<Sequence><BatteryOk level="0.5"/><Beep name="b"/></Sequence>'))
    assert tree.tick_once() is NodeStatus.SUCCESS and calls == ["b"]
    tree = factory.create_tree_from_text(xml('<Sequence><BatteryOk level="0.1"/><Beep/></Sequence>'))
    assert tree.tick_once() is NodeStatus.FAILURE and calls == ["b"]


@pytest.mark.parametrize(
    ("result", "shown"),
    [(None, "None (a missing return statement?)"), ("ok", "'ok'"), (NodeStatus.RUNNING, "RUNNING"), (7, "7")],
)
def test_a_sync_action_returning_a_wrong_value_is_a_located_error(result: object, shown: str) -> None:
    factory = Factory()

    def Wrong(node):  # type: ignore[no-untyped-def]  # noqa: N802
        return result

    factory.register(Wrong)
    line = Wrong.__code__.co_firstlineno
    tree = factory.create_tree_from_text(xml("<Wrong/>"))
    with pytest.raises(NodeError) as info:
        tree.tick_once()
    err = info.value
    assert f"returned {shown}" in err.message and "expected SUCCESS or FAILURE" in err.message
    assert err.source is not None and err.source.path == __file__ and err.source.line == line
    assert f"registered at {__file__}:{line}" in err.message
    assert err.node is not None and err.node.name == "Wrong"


def test_an_exception_in_user_code_names_the_line_and_halts_every_running_node() -> None:
    factory = Factory()
    halted: list[str] = []

    class Slow(StatefulActionNode):
        def on_start(self) -> NodeStatus:
            return NodeStatus.RUNNING

        def on_running(self) -> NodeStatus:
            return NodeStatus.RUNNING

        def on_halted(self) -> None:
            halted.append(self.name)

    class Boom(SyncActionNode):
        def tick(self) -> NodeStatus:
            raise ValueError("sensor unplugged")  # the line the error names

    factory.register(Slow)
    factory.register(Boom)
    tree = factory.create_tree_from_text(xml('<Parallel success_count="2"><Slow name="s"/><Boom/></Parallel>'))
    with pytest.raises(NodeError) as info:
        tree.tick_once()
    err = info.value
    assert err.message.startswith("ValueError: sensor unplugged (at ")
    assert err.source is not None and err.source.path == __file__
    with open(__file__, encoding="utf-8") as f:
        assert "the line the error names" in f.read().splitlines()[err.source.line - 1]
    assert halted == ["s"] and tree.running_nodes() == []
    assert isinstance(err.__cause__, ValueError)


# ------------------------------------------------------------------------------------------
# Stateful actions
# ------------------------------------------------------------------------------------------


class Countdown(StatefulActionNode):
    """RUNNING for ``ticks`` ticks, then SUCCESS; records its lifecycle."""

    provided_ports = (InputPort("ticks", int, default=2),)

    def setup(self, log: list[str] | None = None) -> None:
        self.log = log if log is not None else []
        self.left = 0

    def on_start(self) -> NodeStatus:
        self.left = self.get_input("ticks")
        self.log.append(f"start {self.name}")
        return NodeStatus.RUNNING

    def on_running(self) -> NodeStatus:
        self.left -= 1
        return NodeStatus.SUCCESS if self.left <= 0 else NodeStatus.RUNNING

    def on_halted(self) -> None:
        self.log.append(f"halted {self.name}")


@pytest.mark.parametrize("mode", MODES)
def test_stateful_action_lifecycle_and_halt_by_a_reactive_parent(mode: str) -> None:
    log: list[str] = []
    factory = Factory()
    factory.register(Countdown, params={"log": log})
    ok = [True, True, False]

    @factory.condition
    def Ok(node):  # type: ignore[no-untyped-def]  # noqa: N802
        return ok.pop(0)

    rec = Leaves()
    tree = factory.create_tree_from_text(
        xml('<ReactiveSequence><Ok/><Countdown name="c" ticks="5"/></ReactiveSequence>'), observers=[rec]
    )
    assert tick(tree, mode) is NodeStatus.RUNNING
    assert rec.take() == (["Ok:SUCCESS", "c:RUNNING"], [])
    assert tick(tree, mode) is NodeStatus.RUNNING
    assert rec.take() == (["Ok:SUCCESS", "c:RUNNING"], [])
    assert tick(tree, mode) is NodeStatus.FAILURE
    assert rec.take() == (["Ok:FAILURE"], ["c"])
    assert log == ["start c", "halted c"]


def test_stateful_action_returning_idle_is_an_error() -> None:
    factory = Factory()

    class Idle(StatefulActionNode):
        def on_start(self) -> NodeStatus:
            return NodeStatus.IDLE

    factory.register(Idle)
    with pytest.raises(NodeError, match="returned IDLE, expected RUNNING, SUCCESS or FAILURE"):
        factory.create_tree_from_text(xml("<Idle/>")).tick_once()


# ------------------------------------------------------------------------------------------
# Async actions
# ------------------------------------------------------------------------------------------


class Navigate(AsyncActionNode):
    """Sleeps ``seconds`` (of the tree's clock), counting cancellations and clean-ups."""

    provided_ports = (InputPort("seconds", float, default=1.0),)

    def setup(self, events: list[str]) -> None:
        self.events = events

    async def run(self) -> NodeStatus:
        self.events.append(f"run {self.name}")
        try:
            await asyncio.sleep(self.get_input("seconds"))
        except asyncio.CancelledError:
            self.events.append(f"cancelled {self.name}")
            raise
        finally:
            self.events.append(f"cleanup {self.name}")
        return NodeStatus.SUCCESS


def test_async_action_takes_virtual_time_under_a_virtual_clock() -> None:
    events: list[str] = []
    factory = Factory()
    factory.register(Navigate, params={"events": events})
    tree = factory.create_tree_from_text(xml('<Navigate name="n" seconds="2.5"/>'), clock=VirtualClock())
    assert tree.tick_while_running(0.5) is NodeStatus.SUCCESS
    assert tree.clock.now() == pytest.approx(2.5)
    assert tree.ticks == 6  # t = 0 starts it; t = 0.5 … 2.0 RUNNING; t = 2.5 SUCCESS
    assert events == ["run n", "cleanup n"]
    tree.close()


@pytest.mark.parametrize("mode", MODES)
def test_halting_a_running_async_action_cancels_it_exactly_once(mode: str) -> None:
    events: list[str] = []
    factory = Factory()
    factory.register(Navigate, params={"events": events})
    go = [True, True, True, False]

    @factory.condition
    def Go(node):  # type: ignore[no-untyped-def]  # noqa: N802
        return go.pop(0)

    clock = VirtualClock()
    tree = factory.create_tree_from_text(
        xml('<ReactiveSequence><Go/><Navigate name="n" seconds="10"/></ReactiveSequence>'), clock=clock
    )
    for _ in range(3):
        assert tick(tree, mode) is NodeStatus.RUNNING
        clock.advance(1.0)
    assert tick(tree, mode) is NodeStatus.FAILURE  # Go fails: n is halted
    assert events == ["run n", "cancelled n", "cleanup n"]  # its clean-up ran before the tick returned
    tree.halt()
    tree.close()
    assert events.count("cancelled n") == 1


def test_async_action_in_a_joined_event_loop() -> None:
    events: list[str] = []
    factory = Factory()
    factory.register(Navigate, params={"events": events})

    async def main() -> tuple[NodeStatus, list[str]]:
        tree = factory.create_tree_from_text(xml('<Navigate name="n" seconds="0.02"/>'))
        done = await tree.tick_while_running_async(0.005)
        halted = factory.create_tree_from_text(xml('<Navigate name="m" seconds="30"/>'))
        assert await halted.tick_once_async() is NodeStatus.RUNNING
        await asyncio.sleep(0)  # the task starts on this loop
        await halted.halt_async()  # returns once the clean-up has run
        return done, list(events)

    done, seen = asyncio.run(main())
    assert done is NodeStatus.SUCCESS
    assert seen == ["run n", "cleanup n", "run m", "cancelled m", "cleanup m"]


def test_async_function_errors_carry_the_line() -> None:
    factory = Factory()

    @factory.action
    async def Fly(node):  # type: ignore[no-untyped-def]  # noqa: N802
        await asyncio.sleep(0.1)
        raise RuntimeError("no wings")

    tree = factory.create_tree_from_text(xml("<Fly/>"), clock=VirtualClock())
    with pytest.raises(NodeError, match="RuntimeError: no wings") as info:
        tree.tick_while_running(0.1)
    assert info.value.source is not None and info.value.source.path == __file__


def test_async_result_must_be_a_status() -> None:
    factory = Factory()

    @factory.action
    async def Nothing(node):  # type: ignore[no-untyped-def]  # noqa: N802
        await asyncio.sleep(0)

    with pytest.raises(NodeError, match="returned None"):
        factory.create_tree_from_text(xml("<Nothing/>"), clock=VirtualClock()).tick_while_running(0.1)


# ------------------------------------------------------------------------------------------
# Custom decorators and controls
# ------------------------------------------------------------------------------------------


class RateController(DecoratorNode):
    """Ticks its child at most once every 1 / ``hz`` seconds; in between, RUNNING (as Nav2's)."""

    provided_ports = (InputPort("hz", float, default=1.0),)

    def setup(self) -> None:
        self.last: float | None = None

    def tick(self) -> NodeStatus:
        now = self.now()
        running = self.child_status() == NodeStatus.RUNNING
        if self.last is None or running or now - self.last >= 1.0 / self.get_input("hz"):
            self.last = now
            return self.tick_child()
        return NodeStatus.RUNNING

    def on_halted(self) -> None:
        self.last = None


def test_custom_decorator_resets_its_child_and_is_halted_with_it() -> None:
    log: list[str] = []
    factory = Factory()
    factory.register(RateController)
    factory.register(Countdown, params={"log": log})
    clock = VirtualClock()
    rec = Leaves()
    tree = factory.create_tree_from_text(
        xml('<RateController hz="2"><Countdown name="c" ticks="1"/></RateController>'), clock=clock, observers=[rec]
    )
    assert tree.tick_exactly_once() is NodeStatus.RUNNING  # c starts
    assert tree.tick_exactly_once() is NodeStatus.SUCCESS  # c finishes: the decorator resets it
    assert tree.nodes[1].status == NodeStatus.IDLE
    clock.advance(0.1)
    assert tree.tick_exactly_once() is NodeStatus.RUNNING and rec.take()[0][-1] == "c:SUCCESS"  # too soon
    clock.advance(0.5)
    assert tree.tick_exactly_once() is NodeStatus.RUNNING and rec.take() == (["c:RUNNING"], [])
    tree.halt()
    assert log == ["start c", "start c", "halted c"] and rec.take()[1] == ["RateController", "c"]
    assert tree.root.last is None  # type: ignore[attr-defined]  # on_halted ran


class Reversed(ControlNode):
    """A sequence that ticks its children from the last to the first."""

    def setup(self) -> None:
        self.index = len(self.children) - 1

    def tick(self) -> NodeStatus:
        while self.index >= 0:
            st = self.tick_child(self.index)
            if st != NodeStatus.SUCCESS:
                if st == NodeStatus.FAILURE:
                    self.index = len(self.children) - 1
                return st
            self.index -= 1
        self.index = len(self.children) - 1
        return NodeStatus.SUCCESS

    def on_halted(self) -> None:
        self.index = len(self.children) - 1


@pytest.mark.parametrize("mode", MODES)
def test_custom_control_completion_resets_every_child(mode: str) -> None:
    factory = Factory()
    factory.register(Reversed)
    factory.register(Countdown, params={"log": []})
    rec = Leaves()
    tree = factory.create_tree_from_text(
        xml('<Reversed><AlwaysSuccess name="a"/><Countdown name="c" ticks="1"/></Reversed>'), observers=[rec]
    )
    assert tick(tree, mode) is NodeStatus.RUNNING and rec.take()[0] == ["c:RUNNING"]
    assert tick(tree, mode) is NodeStatus.SUCCESS and rec.take()[0] == ["c:SUCCESS", "a:SUCCESS"]
    assert [n.status for n in tree.nodes] == [NodeStatus.IDLE] * 3


def test_a_control_that_fails_with_a_running_child_halts_it() -> None:
    log: list[str] = []
    factory = Factory()
    factory.register(Countdown, params={"log": log})

    class GiveUp(ControlNode):
        def tick(self) -> NodeStatus:
            if self.tick_child(0) == NodeStatus.RUNNING:
                return NodeStatus.FAILURE  # leaves its child RUNNING: the base class halts it
            return NodeStatus.SUCCESS

    factory.register(GiveUp)
    tree = factory.create_tree_from_text(xml('<GiveUp><Countdown name="c" ticks="3"/></GiveUp>'))
    assert tree.tick_once() is NodeStatus.FAILURE
    assert log == ["start c", "halted c"] and tree.running_nodes() == []


def test_a_child_returning_idle_to_a_custom_control_is_an_error() -> None:
    factory = Factory()

    class Lazy(ControlNode):
        def tick(self) -> NodeStatus:
            return NodeStatus.IDLE

    factory.register(Lazy)
    with pytest.raises(NodeError, match="returned IDLE, expected RUNNING, SUCCESS, FAILURE or SKIPPED"):
        factory.create_tree_from_text(xml("<Lazy><AlwaysSuccess/></Lazy>")).tick_once()


def test_a_decorator_needs_exactly_one_child() -> None:
    from costbt_dsl import DiagnosticError

    factory = Factory()
    factory.register(RateController)
    with pytest.raises(DiagnosticError) as info:
        factory.create_tree_from_text(xml("<RateController><AlwaysSuccess/><AlwaysSuccess/></RateController>"))
    assert [d.code for d in info.value.diagnostics] == ["BT101"]


# ------------------------------------------------------------------------------------------
# Every way BT.CPP halts a running node, with an async action as the node
# ------------------------------------------------------------------------------------------

COSTS_DOC = """
<costbt:Tasks>
  <costbt:Task id="near" position="1;0;0" weight="1" duration="1" mean_duration="1" agents="robot"/>
  <costbt:Task id="far" position="5;0;0" weight="1" duration="1" mean_duration="1" agents="robot"/>
</costbt:Tasks>
<costbt:CostModel terms="R"/>
<costbt:WeightSchedule><costbt:Default eta="0" rho="1" xi="0" upsilon="0"/></costbt:WeightSchedule>
"""

#: name → (tree body, extra document elements, what happens before tick 3 so that ``n`` is halted)
HALTERS: dict[str, tuple[str, str, dict[str, object]]] = {
    "ReactiveSequence": (
        '<ReactiveSequence><ScriptCondition code="go"/><Navigate name="n" seconds="60"/></ReactiveSequence>',
        "",
        {"go": False},
    ),
    "ReactiveFallback": (
        '<ReactiveFallback><ScriptCondition code="!go"/><Navigate name="n" seconds="60"/></ReactiveFallback>',
        "",
        {"go": False},
    ),
    "Timeout": ('<Timeout msec="1500"><Navigate name="n" seconds="60"/></Timeout>', "", {}),
    "Parallel": (
        '<Parallel success_count="1"><Navigate name="n" seconds="60"/><Sleep msec="1500"/></Parallel>',
        "",
        {},
    ),
    "SequenceCosts replan": (
        '<SequenceCosts tasks="near;far" replan="true"><Navigate name="n" seconds="60"/>'
        '<Navigate name="m" seconds="60"/></SequenceCosts>',
        COSTS_DOC,
        {"robot_position": [6.0, 0.0, 0.0]},  # now "far" is the nearer task: the running one is halted
    ),
}


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("halter", sorted(HALTERS))
def test_every_halt_cancels_a_running_async_action_exactly_once(halter: str, mode: str) -> None:
    body, extra, change = HALTERS[halter]
    events: list[str] = []
    factory = Factory()
    factory.register(Navigate, params={"events": events})
    clock = VirtualClock()
    doc = xml(body, extra).replace("<root ", '<root xmlns:costbt="https://costbt.dev/xml/1" ', 1)
    start = {"go": True, "robot_position": [0.0, 0.0, 0.0], "task_claims": {}, "tasks_done": []}
    tree = factory.create_tree_from_text(doc, clock=clock, blackboard=start)
    assert tick(tree, mode) is NodeStatus.RUNNING
    clock.advance(1.0)
    assert tick(tree, mode) is NodeStatus.RUNNING
    assert events == ["run n"]
    clock.advance(1.0)
    for key, value in change.items():
        tree.blackboard.set(key, value)
    tick(tree, mode)
    assert events[:3] == ["run n", "cancelled n", "cleanup n"], halter
    assert events[3:] in ([], ["run m"]), halter  # SequenceCosts started the cheaper task instead
    tree.halt()
    tree.close()
    assert events.count("cancelled n") == 1
