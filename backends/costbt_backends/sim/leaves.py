"""The sim backend's leaves: robot actions that drive the :class:`~costbt_backends.sim.cell.Cell`, and conditions on it.

=================== ========= ===================================================================
``PickAndPlace``    action    port ``task``: move to the object, pick, move to the box, place.
``MoveTo``          action    port ``target``: a task id (its object) or a named location (``box``).
``Pick``            action    port ``object``: a task id; fails if the object is not there (a
                              worker took it) or out of reach.
``Place``           action    port ``object``: a task id; fails unless the robot holds it at the box.
``IsHumanDoing``    condition port ``task``: a worker claimed the task and has not finished it.
``IsTaskDone``      condition port ``task``: someone finished the task.
``IsHumanPresent``  condition a worker is in the cell.
=================== ========= ===================================================================

An action starts its cell action when first ticked and is RUNNING until the cell says it
succeeded or failed. Halting it stops the robot where it is; a task the robot was working on is
abandoned (``task`` ``abandon`` event, the object put down where the robot stands, and the
robot's ``agent`` event with ``carrying: null`` in the same tick). Every leaf
finds the cell's :class:`SimWorld` in ``ctx.services["sim"]``.

The leaves are written with the public node API (:class:`costbt_dsl.StatefulActionNode`,
:class:`costbt_dsl.ConditionNode`), as a user writes theirs; the backend registers :data:`NODE_TYPES`,
which win over a user's node package implementing the same IDs (``NODE004``).
"""

from __future__ import annotations

from typing import ClassVar

from costbt_backends.sim.cell import FAILED, RUNNING, SUCCEEDED, Cell, CellError
from costbt_backends.sim.scenario import ROBOT_ID
from costbt_backends.sim.world import WorldPublisher
from costbt_dsl import ConditionNode, InputPort, NodeStatus, StatefulActionNode, TreeNode
from costbt_dsl.compile.build import leaf_service, required_port

#: The key of the sim world in ``TreeContext.services``.
SERVICE = "sim"


class SimWorld:
    """What the sim leaves share: the cell and the publisher that mirrors it on the blackboard."""

    def __init__(self, cell: Cell, publisher: WorldPublisher) -> None:
        self.cell = cell
        self.publisher = publisher

    def report(self) -> None:
        """Publish the cell on the blackboard and send the ``agent`` events now due (through ``cell.sink``).

        Called after the cell moved on and after every leaf's start or halt, so a robot that puts
        an object down when halted reports ``carrying: null`` in the tick of its ``abandon`` event.
        """
        self.publisher.publish()
        sink = self.cell.sink
        if sink is not None:
            for change in self.cell.agent_changes():
                sink("agent", **change)


def _world(node: TreeNode) -> SimWorld:
    return leaf_service(node, SERVICE, SimWorld, "sim")


class _SimAction(StatefulActionNode):
    """A robot action of the cell: ``action_kind`` with the target read from port ``port_name``."""

    action_kind: ClassVar[str] = "move"
    port_name: ClassVar[str] = "target"

    def setup(self) -> None:
        """Find the world and the target port."""
        self.world = _world(self)
        self.target_port = required_port(self, self.port_name)
        self.action = 0

    def on_start(self) -> NodeStatus:
        """Start the cell action; SUCCESS/FAILURE at once when it cannot run or has nothing to do."""
        target = str(self.target_port.get())
        try:
            self.action = self.world.cell.start_action(self.action_kind, target)
        except CellError as exc:
            raise self.fail(str(exc)) from None
        self.world.report()
        return self._poll()

    def on_running(self) -> NodeStatus:
        """RUNNING until the cell action ends."""
        return self._poll()

    def on_halted(self) -> None:
        """Stop the robot; abandon its task."""
        self.world.cell.cancel(self.action)
        self.world.report()

    def _poll(self) -> NodeStatus:
        s = self.world.cell.action_status(self.action)
        if s == RUNNING:
            return NodeStatus.RUNNING
        if s == SUCCEEDED:
            return NodeStatus.SUCCESS
        if s == FAILED:
            return NodeStatus.FAILURE
        return NodeStatus.FAILURE  # cancelled: another action replaced it


_TASK = "a task id"


class PickAndPlaceNode(_SimAction):
    """Move to the task's object, pick it, move to the box, place it (one action)."""

    node_id = "PickAndPlace"
    provided_ports = (InputPort("task", str, description=_TASK),)
    action_kind = "pick_and_place"
    port_name = "task"


class MoveToNode(_SimAction):
    """Drive to a task's object or a named location (``box``)."""

    node_id = "MoveTo"
    provided_ports = (InputPort("target", str, description="a task id (its object) or a named location"),)
    action_kind = "move"
    port_name = "target"


class PickNode(_SimAction):
    """Pick a task's object (fails when it is not there or out of reach)."""

    node_id = "Pick"
    provided_ports = (InputPort("object", str, description=_TASK),)
    action_kind = "pick"
    port_name = "object"


class PlaceNode(_SimAction):
    """Put the held object into the box (fails unless the robot holds it at the box)."""

    node_id = "Place"
    provided_ports = (InputPort("object", str, description=_TASK),)
    action_kind = "place"
    port_name = "object"


class _TaskCondition(ConditionNode):
    """A condition about the task named by port ``task``."""

    provided_ports = (InputPort("task", str, description=_TASK),)

    def setup(self) -> None:
        """Find the world and the task port."""
        self.world = _world(self)
        self.task_port = required_port(self, "task")


class IsHumanDoingNode(_TaskCondition):
    """SUCCESS while a worker holds a claim on the task (claimed, not finished)."""

    node_id = "IsHumanDoing"

    def tick(self) -> bool:
        """Read the cell's claims."""
        agent = self.world.cell.claims.get(str(self.task_port.get()))
        return agent is not None and agent != ROBOT_ID


class IsTaskDoneNode(_TaskCondition):
    """SUCCESS once someone finished the task."""

    node_id = "IsTaskDone"

    def tick(self) -> bool:
        """Read the cell's done list."""
        return str(self.task_port.get()) in self.world.cell.done


class IsHumanPresentNode(ConditionNode):
    """SUCCESS while a worker is in the cell."""

    node_id = "IsHumanPresent"

    def setup(self) -> None:
        """Find the world."""
        self.world = _world(self)

    def tick(self) -> bool:
        """Read the cell's presence."""
        return self.world.cell.human_present


#: The sim backend's node types, written with the public API.
NODE_TYPES: tuple[type[TreeNode], ...] = (
    PickAndPlaceNode,
    MoveToNode,
    PickNode,
    PlaceNode,
    IsHumanDoingNode,
    IsTaskDoneNode,
    IsHumanPresentNode,
)
#: Leaf type ID → node class.
LEAVES: dict[str, type[TreeNode]] = {cls.node_id or cls.__name__: cls for cls in NODE_TYPES}
