"""Nav2's behavior-tree control nodes as a costbt node package: ``--nodes examples/nav2/nav2_nodes.py``.

Nav2's trees (``navigate_to_pose_w_replanning_and_recovery.xml`` and its relatives) use five nodes
of ``nav2_behavior_tree`` besides BehaviorTree.CPP's built-ins. This package gives them to costbt
with the public node API, behaving as Nav2 Jazzy's (BehaviorTree.CPP 4) versions do, SKIPPED
children included; Humble's (BehaviorTree.CPP 3) differ only where a child is SKIPPED, which
BehaviorTree.CPP 3 does not have:

- :class:`RecoveryNode` (``number_of_retries``): the first child, and on its failure the second (the
  recovery) before the first is tried again;
- :class:`PipelineSequence`: a sequence that keeps ticking the earlier children that are still RUNNING;
- :class:`RateController` (``hz``): ticks its child at most ``hz`` times a second, on the tree's clock;
- :class:`RoundRobin`: one child per activation, the next one each time;
- :class:`GoalUpdated`: SUCCESS when the blackboard's ``goal`` or ``goals`` changed since the last tick.

The leaves (ComputePathToPose, FollowPath, Spin, …) are ROS actions and services: the example's
tree declares them in the document (``costbt:RosNodes``), so they need no code.
"""

from __future__ import annotations

import copy
import dataclasses
from typing import Any

from costbt_dsl import ConditionNode, ControlNode, DecoratorNode, InputPort, NodeStatus

__all__ = ["GoalUpdated", "PipelineSequence", "RateController", "RecoveryNode", "RoundRobin", "register"]

RUNNING, SUCCESS, FAILURE, SKIPPED = NodeStatus.RUNNING, NodeStatus.SUCCESS, NodeStatus.FAILURE, NodeStatus.SKIPPED
#: The statuses of a node that has been ticked and not reset since (BT.CPP's ``isStatusActive``).
_ACTIVE = (RUNNING, SUCCESS, FAILURE)


class RecoveryNode(ControlNode):
    """Tick the first child; when it fails, tick the second (a recovery) and then the first again.

    Exactly two children. SUCCESS as soon as the first child succeeds. When the first child fails
    and fewer than ``number_of_retries`` recoveries have run, the second child is ticked (in the
    same tick); when the recovery succeeds, that is one retry and the first child is ticked again,
    still in the same tick. FAILURE when the first child fails with the retries used up, or when
    the recovery fails. RUNNING while the child being ticked runs: the next tick resumes with it.
    A SKIPPED first child makes the node SKIPPED; a SKIPPED recovery makes it FAILURE without
    counting a retry. The retry count starts again from 0 when the node completes or is halted.
    """

    provided_ports = (InputPort("number_of_retries", int, default=1, description="how many recoveries to try"),)

    def setup(self) -> None:
        """Check the children; start at the first child with no retry used."""
        if len(self.children) != 2:
            raise ValueError(f"RecoveryNode '{self.name}' must have exactly 2 children, it has {len(self.children)}")
        self.current = 0
        self.retries = 0

    def tick(self) -> NodeStatus:
        """One tick, as the class docstring says."""
        allowed = self.get_input("number_of_retries")
        while self.retries <= allowed:
            status = self.tick_child(self.current)
            if self.current == 0:
                if status is RUNNING:
                    return RUNNING
                if status is SUCCESS:
                    return self._done(SUCCESS)
                if status is SKIPPED:
                    return self._done(SKIPPED)
                if self.retries >= allowed:  # FAILURE with no retry left
                    return self._done(FAILURE)
                self.halt_child(0)
                self.current = 1
            else:
                if status is RUNNING:
                    return RUNNING
                if status is FAILURE:
                    return self._done(FAILURE)
                self.halt_child(1)
                self.current = 0
                if status is SKIPPED:  # no recovery possible (and not a retry)
                    return self._done(FAILURE)
                self.retries += 1
        return self._done(FAILURE)

    def _done(self, status: NodeStatus) -> NodeStatus:
        self.on_halted()
        if status is SKIPPED:  # a completed status resets the children by itself; SKIPPED does not
            self.halt_children()
        return status

    def on_halted(self) -> None:
        """Forget the retries and go back to the first child."""
        self.current = 0
        self.retries = 0


class PipelineSequence(ControlNode):
    """A sequence that re-ticks, on every tick, the earlier children that are still RUNNING.

    Each tick goes through the children from the first: a SUCCESS (or SKIPPED) child lets it go
    on to the next; a RUNNING child ends the tick with RUNNING if it is the furthest child reached
    so far, and otherwise (an earlier child still at work, such as a replanning branch under a
    RateController) lets it go on as well. FAILURE of any child halts all and is FAILURE; when
    every child has succeeded it is SUCCESS; every child SKIPPED makes it SKIPPED.
    """

    def setup(self) -> None:
        """Start with no child reached."""
        self.furthest = 0

    def tick(self) -> NodeStatus:
        """One tick, as the class docstring says."""
        skipped = 0
        for index in range(len(self.children)):
            status = self.tick_child(index)
            if status is FAILURE:
                self.furthest = 0
                return FAILURE
            if status is SKIPPED:
                skipped += 1
            elif status is RUNNING and index >= self.furthest:
                self.furthest = index
                return RUNNING
        self.furthest = 0
        if self.children and skipped == len(self.children):
            self.halt_children()
            return SKIPPED
        return SUCCESS

    def on_halted(self) -> None:
        """Start from the first child again."""
        self.furthest = 0


class RateController(DecoratorNode):
    """Tick the child at most ``hz`` times per second of the tree's clock; RUNNING in between.

    The first tick after the node was reset ticks the child at once; after that the child is
    ticked while it is RUNNING, and again once ``1/hz`` seconds have passed since the child last
    succeeded (or since the node started). Otherwise the node returns RUNNING without ticking it.
    The child's SUCCESS, FAILURE, RUNNING or SKIPPED is the node's. ``hz`` is read when the node
    starts. Time is the tree's clock (virtual under dry-run, wall time under ros2).
    """

    provided_ports = (InputPort("hz", float, default=10.0, description="the highest rate of the child's ticks"),)

    def setup(self) -> None:
        """No iteration started yet."""
        self.period = 0.1
        self.start = 0.0
        self.first_time = False

    def tick(self) -> NodeStatus:
        """One tick, as the class docstring says."""
        if self.status not in _ACTIVE:  # a new iteration: reset the timer
            hz = float(self.get_input("hz"))
            if not hz > 0:
                raise ValueError(f"hz must be a positive rate, got {hz}")
            self.period = 1.0 / hz
            self.start = self.now()
            self.first_time = True
        if self.first_time or self.child_status() is RUNNING or self.now() - self.start >= self.period:
            self.first_time = False
            status = self.tick_child()
            if status is SUCCESS:
                self.start = self.now()
            return status
        return RUNNING


class RoundRobin(ControlNode):
    """Tick one child per activation, taking the next child each time (after the last: the first).

    A tick resumes with the child whose turn it is: its SUCCESS is the node's SUCCESS, and the next
    activation starts with the child after it; its FAILURE (or SKIPPED) moves on to the next child
    in the same tick; RUNNING is RUNNING (the same child is resumed). When every child has failed
    in turn it is FAILURE (SKIPPED if all were skipped) and the turn goes back to the first child,
    as after a halt.
    """

    def setup(self) -> None:
        """The first child's turn."""
        self.current = 0
        self.failed = 0

    def tick(self) -> NodeStatus:
        """One tick, as the class docstring says."""
        count = len(self.children)
        skipped = 0
        while self.failed + skipped < count:
            status = self.tick_child(self.current)
            if status is RUNNING:
                return RUNNING
            self.current = (self.current + 1) % count
            if status is SUCCESS:
                self.failed = 0
                return SUCCESS
            if status is FAILURE:
                self.failed += 1
            else:
                skipped += 1
        all_skipped = skipped == count
        self.on_halted()
        if all_skipped:
            self.halt_children()
            return SKIPPED
        return FAILURE

    def on_halted(self) -> None:
        """The first child's turn again."""
        self.current = 0
        self.failed = 0


class GoalUpdated(ConditionNode):
    """SUCCESS when the goal (``goal``) or the goals (``goals``) changed since this node's last tick.

    The first tick after the node was reset remembers them and is FAILURE; every later tick
    compares them with what it remembers: SUCCESS (remembering the new ones) when either changed,
    else FAILURE. The ports default to the blackboard entries ``{goal}`` and ``{goals}``, as
    Nav2's; an entry that is not set counts as nothing (so setting it is a change).
    """

    provided_ports = (
        InputPort("goal", default="{goal}", description="the navigation goal (a geometry_msgs/PoseStamped)"),
        InputPort("goals", default="{goals}", description="the navigation goals (PoseStamped list)"),
    )

    def setup(self) -> None:
        """Nothing remembered yet."""
        self.goal: Any = None
        self.goals: Any = None

    def tick(self) -> bool:
        """One tick, as the class docstring says."""
        goal, goals = self.get_input("goal", None), self.get_input("goals", None)
        if self.status not in _ACTIVE:
            self.goal, self.goals = copy.deepcopy(goal), copy.deepcopy(goals)
            return False
        if same(goal, self.goal) and same(goals, self.goals):
            return False
        self.goal, self.goals = copy.deepcopy(goal), copy.deepcopy(goals)
        return True


def same(a: object, b: object) -> bool:
    """Whether two port values are equal: ROS messages field by field, numpy arrays by their elements."""
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        if type(a) is not type(b):
            return False
        return all(same(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, list | tuple) and isinstance(b, list | tuple):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    if hasattr(a, "tolist") and hasattr(b, "tolist"):  # numpy arrays and scalars
        return bool(a.tolist() == b.tolist())
    try:
        return bool(a == b)
    except (TypeError, ValueError):
        return False


def register(factory: Any) -> None:
    """Register the five nodes (costbt calls this for ``--nodes examples/nav2/nav2_nodes.py``)."""
    for node in (RecoveryNode, PipelineSequence, RateController, RoundRobin, GoalUpdated):
        factory.register(node)
