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
abandoned (``task`` ``abandon`` event, the object put down where the robot stands). Every leaf
finds the cell's :class:`SimWorld` in ``ctx.services["sim"]``.
"""

from __future__ import annotations

from typing import ClassVar

from costbt_backends.sim.cell import FAILED, RUNNING, SUCCEEDED, Cell, CellError
from costbt_backends.sim.scenario import ROBOT_ID
from costbt_backends.sim.world import WorldPublisher
from costbt_dsl.compile.build import leaf_service, required_port
from costbt_dsl.runtime import status as st
from costbt_dsl.runtime.node import ConditionNode, RuntimeNode, StatefulActionNode

#: The key of the sim world in ``TreeContext.services``.
SERVICE = "sim"


class SimWorld:
    """What the sim leaves share: the cell and the publisher that mirrors it on the blackboard."""

    def __init__(self, cell: Cell, publisher: WorldPublisher) -> None:
        self.cell = cell
        self.publisher = publisher


def _world(node: RuntimeNode) -> SimWorld:
    return leaf_service(node, SERVICE, SimWorld, "sim")


class _SimAction(StatefulActionNode):
    """A robot action of the cell: ``action_kind`` with the target read from port ``port_name``."""

    action_kind: ClassVar[str] = "move"
    port_name: ClassVar[str] = "target"

    def setup(self) -> None:
        """Find the world and the target port."""
        super().setup()
        self.world = _world(self)
        self.target_port = required_port(self, self.port_name)
        self.action = 0

    def on_start(self) -> int:
        """Start the cell action; SUCCESS/FAILURE at once when it cannot run or has nothing to do."""
        target = str(self.target_port.get())
        try:
            self.action = self.world.cell.start_action(self.action_kind, target)
        except CellError as exc:
            raise self.fail(str(exc)) from None
        self.world.publisher.publish()
        return self._poll()

    def on_running(self) -> int:
        """RUNNING until the cell action ends."""
        return self._poll()

    def on_halted(self) -> None:
        """Stop the robot; abandon its task."""
        self.world.cell.cancel(self.action)
        self.world.publisher.publish()

    def _poll(self) -> int:
        s = self.world.cell.action_status(self.action)
        if s == RUNNING:
            return st.RUNNING
        if s == SUCCEEDED:
            return st.SUCCESS
        if s == FAILED:
            return st.FAILURE
        return st.FAILURE  # cancelled: another action replaced it


class PickAndPlaceNode(_SimAction):
    """``PickAndPlace task=…``: the whole move-pick-move-place as one action."""

    action_kind = "pick_and_place"
    port_name = "task"


class MoveToNode(_SimAction):
    """``MoveTo target=…``: drive to a task's object or a named location."""

    action_kind = "move"
    port_name = "target"


class PickNode(_SimAction):
    """``Pick object=…``: pick a task's object (fails when it is not there)."""

    action_kind = "pick"
    port_name = "object"


class PlaceNode(_SimAction):
    """``Place object=…``: put the held object into the box."""

    action_kind = "place"
    port_name = "object"


class _TaskCondition(ConditionNode):
    """A condition about the task named by port ``task``."""

    def setup(self) -> None:
        """Find the world and the task port."""
        super().setup()
        self.world = _world(self)
        self.task_port = required_port(self, "task")


class IsHumanDoingNode(_TaskCondition):
    """SUCCESS while a worker holds a claim on the task (claimed, not finished)."""

    def execute_tick(self) -> int:
        """Read the cell's claims."""
        agent = self.world.cell.claims.get(str(self.task_port.get()))
        result = st.SUCCESS if agent is not None and agent != ROBOT_ID else st.FAILURE
        self.status = result
        return result


class IsTaskDoneNode(_TaskCondition):
    """SUCCESS once someone finished the task."""

    def execute_tick(self) -> int:
        """Read the cell's done list."""
        result = st.SUCCESS if str(self.task_port.get()) in self.world.cell.done else st.FAILURE
        self.status = result
        return result


class IsHumanPresentNode(ConditionNode):
    """SUCCESS while a worker is in the cell."""

    def setup(self) -> None:
        """Find the world."""
        super().setup()
        self.world = _world(self)

    def execute_tick(self) -> int:
        """Read the cell's presence."""
        result = st.SUCCESS if self.world.cell.human_present else st.FAILURE
        self.status = result
        return result


#: Leaf type ID → runtime class.
LEAVES: dict[str, type[RuntimeNode]] = {
    "PickAndPlace": PickAndPlaceNode,
    "MoveTo": MoveToNode,
    "Pick": PickNode,
    "Place": PlaceNode,
    "IsHumanDoing": IsHumanDoingNode,
    "IsTaskDone": IsTaskDoneNode,
    "IsHumanPresent": IsHumanPresentNode,
}
