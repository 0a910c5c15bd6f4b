"""Tests of the example nodes, written with costbt's public API only (``from costbt_dsl import ...``).

Every tree runs under a ``VirtualClock``: time moves only when a test says so (``clock.advance``,
``tick_while_running(period)``), so a two-second docking takes no real time and every run is exact.

Run them after installing costbt and this package::

    pip install -e examples/node_package
    python -m pytest examples/node_package/tests
"""

from __future__ import annotations

import asyncio
from importlib.metadata import entry_points
from pathlib import Path

import pytest
from costbt_dsl import DiagnosticError, Factory, NodeError, NodeStatus, Observer, Tree, VirtualClock

import costbt_example_nodes
from costbt_example_nodes import NODE_IDS, DetectObject, parse_pose, register

DOCK_XML = Path(__file__).resolve().parents[1] / "trees" / "dock.xml"
DISTRIBUTION = "costbt-example-nodes"


def xml(body: str) -> str:
    """A BT.CPP v4 document whose main tree is ``body``."""
    return f'<root BTCPP_format="4"><BehaviorTree ID="Main">{body}</BehaviorTree></root>'


@pytest.fixture
def factory() -> Factory:
    f = Factory()
    register(f)
    return f


@pytest.fixture
def clock() -> VirtualClock:
    return VirtualClock()


class LeafCounter(Observer):
    """Counts leaf ticks by node name."""

    def __init__(self) -> None:
        self.ticks: dict[str, int] = {}

    def on_leaf(self, node: object, status: int) -> None:
        name = str(getattr(node, "name", "?"))
        self.ticks[name] = self.ticks.get(name, 0) + 1


# -- the package ---------------------------------------------------------------------------------


def test_register_adds_every_node_type(factory: Factory) -> None:
    kinds = {node_id: reg.kind for node_id, reg in factory.registrations.items()}
    assert kinds == {
        "BatteryOk": "condition",
        "DetectObject": "action",
        "Dock": "action",
        "NavigateTo": "action",
        "RateController": "decorator",
    }
    assert set(NODE_IDS) == set(kinds)


def test_ports_come_from_python(factory: Factory) -> None:
    ports = {p.name: p for p in factory.catalogue["NavigateTo"].ports}
    assert set(ports) == {"goal", "speed", "start", "pose", "state"}
    assert ports["speed"].default == "1.0"
    # A port the Python declaration lacks is a located diagnostic, as with a <TreeNodesModel>.
    with pytest.raises(DiagnosticError) as caught:
        factory.create_tree_from_text(xml('<Dock station="charger" speed="3"/>'), clock=VirtualClock())
    assert any("speed" in d.message for d in caught.value.diagnostics)


def test_entry_point_is_installed() -> None:
    found = [ep for ep in entry_points(group="costbt_dsl.nodes") if ep.value.startswith("costbt_example_nodes")]
    assert found, f"{DISTRIBUTION} is not installed (its entry point is missing): pip install -e examples/node_package"
    f = Factory()
    f.load_installed()
    for node_id in NODE_IDS:
        reg = f.registration(node_id)
        assert reg is not None, f"{node_id} was not registered by the installed package"
        assert reg.origin == DISTRIBUTION


def test_load_nodes_by_module_name() -> None:
    f = Factory()
    f.load_nodes("costbt_example_nodes.nodes")
    assert set(NODE_IDS) <= set(f.registrations)
    # named by module, the origin is still the distribution's name when it is installed
    installed = any(ep.value.startswith("costbt_example_nodes") for ep in entry_points(group="costbt_dsl.nodes"))
    expected = DISTRIBUTION if installed else "costbt_example_nodes"
    assert {f.registrations[i].origin for i in NODE_IDS} == {expected}


# -- BatteryOk -------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("level", "min_level", "expected"),
    [(0.5, None, NodeStatus.SUCCESS), (0.2, None, NodeStatus.SUCCESS), (0.1, None, NodeStatus.FAILURE),
     (0.5, 0.6, NodeStatus.FAILURE), (0.05, 0.05, NodeStatus.SUCCESS)],
)  # fmt: skip
def test_battery_ok_reads_the_blackboard(
    factory: Factory, level: float, min_level: float | None, expected: NodeStatus
) -> None:
    attr = "" if min_level is None else f' min_level="{min_level}"'
    with factory.create_tree_from_text(xml(f"<BatteryOk{attr}/>"), blackboard={"battery_level": level}) as tree:
        assert tree.tick_once() is expected


def test_battery_ok_port_can_be_remapped(factory: Factory) -> None:
    text = xml('<BatteryOk level="{charge}" min_level="0.3"/>')
    with factory.create_tree_from_text(text, blackboard={"charge": "0.35"}) as tree:  # strings are converted
        assert tree.tick_once() is NodeStatus.SUCCESS


def test_battery_ok_without_a_level_is_a_located_error(factory: Factory) -> None:
    with factory.create_tree_from_text(xml("<BatteryOk/>")) as tree, pytest.raises(NodeError) as caught:
        tree.tick_once()
    assert "level" in str(caught.value)


# -- DetectObject ----------------------------------------------------------------------------------


def test_detect_object_writes_the_pose(factory: Factory) -> None:
    with factory.create_tree_from_text(xml('<DetectObject label="charger" pose="{target}"/>')) as tree:
        assert tree.tick_once() is NodeStatus.SUCCESS
        assert tree.blackboard.get("target") == "2.0;1.5;0.0"


def test_detect_object_fails_when_nothing_is_seen(factory: Factory) -> None:
    with factory.create_tree_from_text(xml('<DetectObject label="unicorn" pose="{target}"/>')) as tree:
        assert tree.tick_once() is NodeStatus.FAILURE
        assert tree.blackboard.get("target", None) is None


def test_detect_object_takes_the_world_as_a_parameter() -> None:
    f = Factory()
    f.register(DetectObject, params={"objects": {"pallet": "4;2;1.57"}})
    with f.create_tree_from_text(xml('<DetectObject label="pallet" pose="{target}"/>')) as tree:
        assert tree.tick_once() is NodeStatus.SUCCESS
        assert parse_pose(str(tree.blackboard.get("target"))) == (4.0, 2.0, 1.57)


# -- Dock ------------------------------------------------------------------------------------------


def test_dock_takes_its_duration(factory: Factory, clock: VirtualClock) -> None:
    with factory.create_tree_from_text(xml('<Dock station="charger" duration="2"/>'), clock=clock) as tree:
        assert tree.tick_once() is NodeStatus.RUNNING
        assert tree.blackboard.get("docked") is False
        clock.advance(1.5)
        assert tree.tick_once() is NodeStatus.RUNNING
        clock.advance(0.5)
        assert tree.tick_once() is NodeStatus.SUCCESS
        assert tree.blackboard.get("docked") is True


def test_dock_without_a_station_fails(factory: Factory, clock: VirtualClock) -> None:
    with factory.create_tree_from_text(xml('<Dock station=""/>'), clock=clock) as tree:
        assert tree.tick_once() is NodeStatus.FAILURE


def test_dock_halted_backs_off(factory: Factory, clock: VirtualClock) -> None:
    with factory.create_tree_from_text(xml('<Dock station="charger"/>'), clock=clock) as tree:
        assert tree.tick_once() is NodeStatus.RUNNING
        assert [n.name for n in tree.running_nodes()] == ["Dock"]
        tree.halt()
        assert tree.running_nodes() == []
        assert tree.blackboard.get("docked") is False
        # Started again, it takes its whole duration (2 s by default) again.
        clock.advance(5.0)
        assert tree.tick_once() is NodeStatus.RUNNING
        clock.advance(2.0)
        assert tree.tick_once() is NodeStatus.SUCCESS


# -- NavigateTo ------------------------------------------------------------------------------------


def test_navigate_to_drives_in_simulated_time(factory: Factory, clock: VirtualClock) -> None:
    text = xml('<NavigateTo goal="3;4;1.5" speed="2.5"/>')  # 5 m at 2.5 m/s: 2 s
    with factory.create_tree_from_text(text, clock=clock) as tree:
        assert tree.tick_once() is NodeStatus.RUNNING
        assert tree.blackboard.get("nav_state") == "driving"
        clock.advance(1.0)
        assert tree.tick_once() is NodeStatus.RUNNING
        x, y, _ = parse_pose(str(tree.blackboard.get("robot_pose")))
        assert (x, y) == pytest.approx((1.5, 2.0))  # half way
        assert tree.tick_while_running(0.05) is NodeStatus.SUCCESS
        assert clock.now() == pytest.approx(2.0, abs=0.06)
        assert parse_pose(str(tree.blackboard.get("robot_pose"))) == pytest.approx((3.0, 4.0, 1.5))
        assert tree.blackboard.get("nav_state") == "arrived"


def test_navigate_to_starts_from_the_last_pose(factory: Factory, clock: VirtualClock) -> None:
    text = xml('<Sequence><NavigateTo goal="1;0"/><NavigateTo goal="1;1"/></Sequence>')
    with factory.create_tree_from_text(text, clock=clock) as tree:
        assert tree.tick_while_running(0.1) is NodeStatus.SUCCESS
        assert clock.now() == pytest.approx(2.0, abs=0.21)  # 1 m + 1 m at 1 m/s, not 1 + 1.41
        assert tree.blackboard.get("robot_pose") == "1.000;1.000;0.000"


def test_navigate_to_halted_is_cancelled_and_cleans_up(factory: Factory, clock: VirtualClock) -> None:
    with factory.create_tree_from_text(xml('<NavigateTo goal="10;0"/>'), clock=clock) as tree:
        tree.tick_once()
        for _ in range(3):
            clock.advance(0.1)
            assert tree.tick_once() is NodeStatus.RUNNING
        tree.halt()
        assert tree.running_nodes() == []
        assert tree.blackboard.get("nav_state") == "cancelled"
        x, _, _ = parse_pose(str(tree.blackboard.get("robot_pose")))
        assert 0.1 < x < 1.0  # stopped on the way
        # Time passing does not move a cancelled robot.
        clock.advance(5.0)
        tree.tick_exactly_once()
        tree.halt()
        assert tree.blackboard.get("nav_state") == "cancelled"


def test_a_failing_guard_cancels_navigation(factory: Factory, clock: VirtualClock) -> None:
    text = xml(
        '<ReactiveSequence><BatteryOk min_level="0.05"/><NavigateTo goal="10;0" pose="{pose}"/></ReactiveSequence>'
    )
    with factory.create_tree_from_text(text, clock=clock, blackboard={"battery_level": 0.5}) as tree:
        assert tree.tick_once() is NodeStatus.RUNNING
        clock.advance(0.5)
        assert tree.tick_once() is NodeStatus.RUNNING
        tree.blackboard.set("battery_level", 0.01)
        clock.advance(0.1)
        assert tree.tick_once() is NodeStatus.FAILURE
        assert tree.blackboard.get("nav_state") == "cancelled"
        assert tree.running_nodes() == []


def test_navigate_to_inside_a_running_event_loop(factory: Factory) -> None:
    """``*_async`` ticking: the coroutine runs on the caller's loop (wall time: a short trip)."""

    async def main(tree: Tree) -> NodeStatus:
        return await tree.tick_while_running_async(0.01)

    with factory.create_tree_from_text(xml('<NavigateTo goal="0.2;0" speed="2"/>')) as tree:
        assert asyncio.run(main(tree)) is NodeStatus.SUCCESS
        assert tree.blackboard.get("robot_pose") == "0.200;0.000;0.000"


def test_navigate_to_with_a_bad_goal_is_a_located_error(factory: Factory, clock: VirtualClock) -> None:
    with factory.create_tree_from_text(xml('<NavigateTo goal="north"/>'), clock=clock) as tree:
        with pytest.raises(NodeError) as caught:
            tree.tick_while_running(0.1)
        assert "north" in str(caught.value)
        assert caught.value.source is not None
        assert Path(caught.value.source.path).name == "nodes.py"


# -- RateController --------------------------------------------------------------------------------


def test_rate_controller_limits_the_child(factory: Factory, clock: VirtualClock) -> None:
    counter = LeafCounter()
    text = xml('<RateController hz="4"><BatteryOk name="check"/></RateController>')
    bb = {"battery_level": 0.9}
    with factory.create_tree_from_text(text, clock=clock, blackboard=bb, observers=[counter]) as tree:
        statuses = []
        for _ in range(11):  # 1 s of 100 ms ticks: the child runs at 0, 0.3, 0.6 and 0.9 s
            statuses.append(tree.tick_once())
            clock.advance(0.1)
        assert counter.ticks == {"check": 4}
        assert set(statuses) == {NodeStatus.SUCCESS}  # the last answer, in between


def test_rate_controller_returns_the_last_answer_until_it_may_tick(factory: Factory, clock: VirtualClock) -> None:
    text = xml('<RateController hz="1"><BatteryOk/></RateController>')
    with factory.create_tree_from_text(text, clock=clock, blackboard={"battery_level": 0.9}) as tree:
        assert tree.tick_once() is NodeStatus.SUCCESS
        tree.blackboard.set("battery_level", 0.1)
        clock.advance(0.5)
        assert tree.tick_once() is NodeStatus.SUCCESS  # not asked again yet
        clock.advance(0.5)
        assert tree.tick_once() is NodeStatus.FAILURE


def test_rate_controller_keeps_a_running_child(factory: Factory, clock: VirtualClock) -> None:
    counter = LeafCounter()
    text = xml('<RateController hz="2"><Dock name="dock" station="charger" duration="1"/></RateController>')
    with factory.create_tree_from_text(text, clock=clock, observers=[counter]) as tree:
        assert tree.tick_once() is NodeStatus.RUNNING
        clock.advance(0.25)
        assert tree.tick_once() is NodeStatus.RUNNING  # throttled: the dock is not ticked
        assert counter.ticks == {"dock": 1}
        assert [n.name for n in tree.running_nodes()] == ["RateController", "dock"]
        tree.halt()  # a halt reaches the child, and the decorator forgets the RUNNING answer
        assert tree.running_nodes() == []
        assert tree.tick_once() is NodeStatus.RUNNING
        assert counter.ticks == {"dock": 2}


def test_rate_controller_rejects_a_bad_rate(factory: Factory) -> None:
    text = xml('<RateController hz="0"><AlwaysSuccess/></RateController>')
    with factory.create_tree_from_text(text) as tree, pytest.raises(NodeError, match="hz must be > 0"):
        tree.tick_once()


# -- the example tree ------------------------------------------------------------------------------


def test_dock_tree_recharges(factory: Factory, clock: VirtualClock) -> None:
    counter = LeafCounter()
    with factory.create_tree(DOCK_XML, clock=clock, observers=[counter]) as tree:
        assert tree.tick_while_running(0.01) is NodeStatus.SUCCESS
        bb = tree.blackboard
        assert bb.get("robot_pose") == "2.000;1.500;0.000"
        assert bb.get("nav_state") == "arrived"
        assert bb.get("docked") is True
    # 2.5 m at 1.25 m/s, then 1.5 s of docking.
    assert clock.now() == pytest.approx(3.5, abs=0.02)
    assert counter.ticks["battery_ok"] == 1
    assert counter.ticks["find_charger"] == 1
    assert counter.ticks["battery_not_critical"] == 5  # at 2 Hz over 2 s: 0, 0.5, 1, 1.5, 2 s
    assert counter.ticks["navigate"] > 100  # every 10 ms tick


def test_package_version() -> None:
    assert costbt_example_nodes.__version__ == "0.1.0"
