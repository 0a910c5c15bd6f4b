"""The cell's state on the root blackboard (the entries the cost model and SequenceCosts read; SPEC §5).

:class:`WorldPublisher` writes, whenever :meth:`WorldPublisher.publish` is called:

* ``robot_position`` — ``[x, y, z]`` of the robot;
* ``human_present`` — whether any worker is in the cell;
* ``human_position`` — of the first worker present (left as it was while nobody is in the
  cell: the cost model reads it only while a worker is present);
* ``human_landmarks`` — of the first worker present; while nobody is in the cell, what it held
  before anyone entered (the scenario's ``blackboard`` value, else None: the cost model's
  default landmarks). The cost model reads it whether or not anyone is present (E is the task's
  lifting risk for a worker), so E is the same before anyone entered and after everyone left,
  not computed with the landmarks of the worker who left last;
* ``task_claims`` — task id → agent id (``robot`` for the robot's current task, a worker's id for
  the tasks the worker claimed and has not finished);
* ``tasks_done`` — the tasks finished by anyone, in the order they were finished.

``task_claims`` and ``tasks_done`` are fresh objects each time they change (never mutated in
place), so a value kept from an earlier tick keeps showing that tick's state.
"""

from __future__ import annotations

from costbt_backends.sim.cell import Cell
from costbt_dsl.runtime.blackboard import Blackboard

ROBOT_POSITION = "robot_position"
HUMAN_PRESENT = "human_present"
HUMAN_POSITION = "human_position"
HUMAN_LANDMARKS = "human_landmarks"
TASK_CLAIMS = "task_claims"
TASKS_DONE = "tasks_done"


class WorldPublisher:
    """Copies the cell's state onto a blackboard (see the module docstring).

    An entry is written only when its value changed since this publisher last wrote it (a fresh
    list or dict each time), so a tick in which nothing moved costs a few comparisons.
    """

    def __init__(self, cell: Cell, bb: Blackboard) -> None:
        self.cell = cell
        self.bb = bb
        self._version = -1
        self._robot: list[float] | None = None
        self._present: bool | None = None
        self._human: list[float] | None = None
        #: What ``human_landmarks`` holds while nobody is in the cell: the scenario's ``blackboard``
        #: value, else nothing (the cost model's defaults).
        self._absent_landmarks: object = bb.get(HUMAN_LANDMARKS, None)
        self._landmarks: object = self._absent_landmarks

    def publish(self) -> None:
        """Write the cell's current state."""
        cell = self.cell
        bb = self.bb
        robot = cell.robot.position
        if robot != self._robot:
            self._robot = list(robot)
            bb.set(ROBOT_POSITION, list(robot))
        present = cell.human_present
        if present != self._present:
            self._present = present
            bb.set(HUMAN_PRESENT, present)
        if present:
            human = cell.human_position
            if human != self._human:
                self._human = human
                bb.set(HUMAN_POSITION, list(human) if human is not None else None)
        landmarks = cell.human_landmarks if present else self._absent_landmarks
        if landmarks != self._landmarks:
            self._landmarks = landmarks
            if landmarks is not None or bb.get(HUMAN_LANDMARKS, None) is not None:
                bb.set(HUMAN_LANDMARKS, dict(landmarks) if isinstance(landmarks, dict) else landmarks)
        if cell.version != self._version:
            self._version = cell.version
            bb.set(TASK_CLAIMS, dict(cell.claims))
            bb.set(TASKS_DONE, list(cell.done))
