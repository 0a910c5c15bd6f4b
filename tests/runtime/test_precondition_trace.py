"""What the trace and the observers say about a node whose pre-condition decided its tick (BT.CPP parity).

BT.CPP does not call a node's ``tick()`` when ``_failureIf``, ``_successIf``, ``_skipIf`` or ``_while``
fires: the node's status is set directly. So the user's own code (a Python leaf's ``tick``,
``on_start``, a function action) is not run, and the trace's ``leaf`` event for it carries
``precondition`` (the attribute that fired); the node's ``precondition_fired`` says the same to any
observer. A ``status`` event the pre-condition caused (IDLE → SUCCESS/FAILURE, or the RUNNING → IDLE of a
``_while`` halt) and the ``halt`` of a ``_while`` halt carry it too. A post-condition that raises still
leaves the leaf's tick (which ran) and its status change in the trace before the ``error``.
"""

from __future__ import annotations

import io
import json

import pytest

from costbt_dsl import Factory, NodeStatus, Observer, VirtualClock
from costbt_dsl.api.nodes import StatefulActionNode, SyncActionNode
from costbt_dsl.runtime.node import NodeRuntimeError, RuntimeNode
from costbt_dsl.runtime.status import status_name

MODES = ("once", "exactly-once")
#: attribute, a script true at the first tick only (``x == 1``), the status it gives.
KINDS = [
    ("_failureIf", "x == 1", "FAILURE"),
    ("_successIf", "x == 1", "SUCCESS"),
    ("_skipIf", "x == 1", "SKIPPED"),
    ("_while", "x != 1", "SKIPPED"),
]

TREE = """\
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <Script code="x := x + 1"/>
      <ForceSuccess><{leaf} name="A" {attr}="{expr}"/></ForceSuccess>
    </Sequence>
  </BehaviorTree>
</root>
"""


def factory_with_counting_leaves(calls: list[str]) -> Factory:
    """A factory with three kinds of Python leaf, each recording every call of the user's code."""
    f = Factory()

    class Grab(SyncActionNode):
        def tick(self) -> bool:
            calls.append(f"{self.name}.tick")
            return True

    class Drive(StatefulActionNode):
        def on_start(self) -> NodeStatus:
            calls.append(f"{self.name}.on_start")
            return NodeStatus.SUCCESS

        def on_running(self) -> NodeStatus:
            calls.append(f"{self.name}.on_running")
            return NodeStatus.SUCCESS

    f.register(Grab)
    f.register(Drive)

    @f.action
    def Beep(node: object) -> bool:
        calls.append("A.Beep")
        return True

    return f


def run(text: str, factory: Factory, ticks: int, mode: str, **bb: object) -> list[dict[str, object]]:
    """Tick ``ticks`` root tick calls with a trace; return its events."""
    out = io.StringIO()
    with factory.create_tree_from_text(text, blackboard=dict(bb), clock=VirtualClock(), trace=out) as tree:
        for _ in range(ticks):
            tree.tick_once() if mode == "once" else tree.tick_exactly_once()
    return [json.loads(line) for line in out.getvalue().splitlines()]


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("leaf", ["Grab", "Drive", "Beep"])
@pytest.mark.parametrize(("attr", "expr", "fired"), KINDS)
def test_python_leaf_code_is_not_run_and_the_leaf_event_says_why(
    mode: str, leaf: str, attr: str, expr: str, fired: str
) -> None:
    calls: list[str] = []
    events = run(TREE.format(leaf=leaf, attr=attr, expr=expr), factory_with_counting_leaves(calls), 2, mode, x=0)
    a = [e for e in events if e["event"] == "leaf" and e["node"] == "A"]
    assert [(e["tick"], e["status"], e.get("precondition")) for e in a] == [(1, fired, attr), (2, "SUCCESS", None)]
    assert len(calls) == 1  # only the second tick ran the user's code
    assert list(a[1]) == ["event", "tick", "time", "node", "id", "path", "status"]  # a real tick: unchanged
    assert list(a[0]) == ["event", "tick", "time", "node", "id", "path", "status", "precondition"]


class Watcher(Observer):
    """A user's observer: reads ``precondition_fired`` in ``on_leaf``."""

    def __init__(self) -> None:
        self.seen: list[tuple[str, str, str | None]] = []

    def on_leaf(self, node: RuntimeNode, status: int) -> None:
        self.seen.append((node.name, status_name(status), node.precondition_fired))


@pytest.mark.parametrize(("attr", "expr", "fired"), KINDS)
def test_observers_read_precondition_fired(attr: str, expr: str, fired: str) -> None:
    calls: list[str] = []
    w = Watcher()
    text = TREE.format(leaf="Grab", attr=attr, expr=expr)
    with factory_with_counting_leaves(calls).create_tree_from_text(
        text, blackboard={"x": 0}, clock=VirtualClock(), observers=[w]
    ) as tree:
        tree.tick_exactly_once()
        tree.tick_exactly_once()
    assert [s for s in w.seen if s[0] == "A"] == [("A", fired, attr), ("A", "SUCCESS", None)]


def test_control_decided_by_precondition_ticks_no_child() -> None:
    calls: list[str] = []
    text = """\
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence name="Seq" _successIf="x == 0"><Grab name="A"/></Sequence>
  </BehaviorTree>
</root>
"""
    events = run(text, factory_with_counting_leaves(calls), 1, "once", x=0)
    assert calls == [] and not [e for e in events if e["event"] == "leaf"]
    seq = [(e["from"], e["to"], e.get("precondition")) for e in events if e["event"] == "status"]
    assert seq == [("IDLE", "SUCCESS", "_successIf"), ("SUCCESS", "IDLE", None)]


@pytest.mark.parametrize("mode", MODES)
def test_failing_post_condition_leaves_the_tick_in_the_trace(mode: str) -> None:
    # the leaf's tick ran and stored SUCCESS, then _onSuccess raised: the trace has the leaf event and
    # the status change before the error (it had neither, then a status event "from SUCCESS")
    calls: list[str] = []
    text = """\
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence><Grab name="A" _onSuccess="y := missing"/></Sequence>
  </BehaviorTree>
</root>
"""
    out = io.StringIO()
    f = factory_with_counting_leaves(calls)
    with f.create_tree_from_text(text, clock=VirtualClock(), trace=out) as tree:
        with pytest.raises(NodeRuntimeError):
            tree.tick_once() if mode == "once" else tree.tick_exactly_once()
    assert calls == ["A.tick"]
    events = [json.loads(line) for line in out.getvalue().splitlines()]
    a = [(e["event"], e.get("status"), e.get("from"), e.get("to")) for e in events if e.get("path") == "A"]
    assert a == [
        ("leaf", "SUCCESS", None, None),
        ("status", None, "IDLE", "SUCCESS"),
        ("error", None, None, None),
        ("status", None, "SUCCESS", "IDLE"),  # the halt after the error
    ]
