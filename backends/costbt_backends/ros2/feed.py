"""What a ros2 run does before every root tick: the world on the blackboard, its task events, the scenario.

:func:`apply_scenario` reads ``--scenario`` with the sim's reader (:mod:`costbt_backends.sim.scenario`)
and applies what concerns the tree, as the sim backend does: its task positions replace the
document's (:func:`~costbt_backends.sim.backend.with_task_positions`, so the costs are those of the
robot process's cell), its ``blackboard:`` entries are written before tick 1, and its workers'
landmarks become ``human_landmarks`` while a worker is present. The rest of the scenario (robot,
workers' motion and intentions) is the robot process's to play.

:class:`WorldFeed` runs before every root tick: it takes the world reader's snapshot and the task
events that led to it, writes the snapshot on the root blackboard (the sim's keys,
:mod:`costbt_backends.sim.world`), hands it to the condition leaves, and sends the events to the
trace as ``task`` events (``task``, ``agent``, ``phase``), in the order they were heard. When the
cost model needs a world input that has not arrived (``robot_position`` for R, ``human_position``
for H while a worker is present: :meth:`~costbt_dsl.cost.model.CostEvaluator.missing_inputs`), it
waits for the world to change, up to ``input_timeout`` seconds; if the input is still missing, the
tick goes on and the cost-ordered node fails it with a run-time error naming the entry (never a
plan made on a silent zero).
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

from costbt_backends.sim.world import (
    HUMAN_LANDMARKS,
    HUMAN_POSITION,
    HUMAN_PRESENT,
    ROBOT_POSITION,
    TASK_CLAIMS,
    TASKS_DONE,
)

if TYPE_CHECKING:
    from costbt_backends.ros2.leaves import Ros2Services
    from costbt_backends.ros2.world import WorldSnapshot, WorldState
    from costbt_backends.sim.scenario import Scenario
    from costbt_dsl.backend import RunRequest
    from costbt_dsl.cost import CostEvaluator
    from costbt_dsl.loader import Loaded
    from costbt_dsl.runtime.blackboard import Blackboard

__all__ = ["DEFAULT_INPUT_TIMEOUT", "WorldFeed", "apply_scenario", "scenario_landmarks", "write_world"]

#: Seconds a tick waits for a world input the cost model needs before it fails.
DEFAULT_INPUT_TIMEOUT = 5.0


def apply_scenario(loaded: Loaded, request: RunRequest) -> tuple[Loaded, Scenario | None]:
    """``loaded`` with ``--scenario``'s task positions, and the scenario (None without ``--scenario``).

    Raises:
        DiagnosticError: the scenario file is invalid, or names tasks the document lacks (``SIM005``).
    """
    if not request.scenario:
        return loaded, None
    from costbt_backends.sim.backend import with_task_positions
    from costbt_backends.sim.scenario import check_against_tasks, load_scenario
    from costbt_dsl.diagnostics import DiagnosticError

    scenario = load_scenario(request.scenario)
    doc = loaded.document
    diagnostics = check_against_tasks(scenario, [t.id for t in doc.task_list()] if doc is not None else [])
    if diagnostics:
        raise DiagnosticError(diagnostics)
    return with_task_positions(loaded, scenario.tasks), scenario


def scenario_landmarks(scenario: Scenario | None) -> dict[str, float] | None:
    """The landmarks of the scenario's first worker as the sim writes them, or None without workers.

    The presence topic does not say which worker is in the cell, so this is exact for scenarios
    with one worker (the paper's) and the first worker's for more.
    """
    if scenario is None or not scenario.workers:
        return None
    shoulder, waist, knee = scenario.workers[0].landmarks
    return {"shoulder": shoulder, "waist": waist, "knee": knee}


def write_world(bb: Blackboard, snapshot: WorldSnapshot, landmarks: dict[str, float] | None = None) -> None:
    """The snapshot's known values on the root blackboard (fresh objects: earlier values stay intact).

    A value nobody has published yet is left unset; ``landmarks`` are written while a worker is
    present (as the sim leaves them alone while nobody is).
    """
    if snapshot.robot_position is not None:
        bb.set(ROBOT_POSITION, list(snapshot.robot_position))
    if snapshot.human_present is not None:
        bb.set(HUMAN_PRESENT, snapshot.human_present)
    if snapshot.human_position is not None:
        bb.set(HUMAN_POSITION, list(snapshot.human_position))
    if landmarks is not None and snapshot.human_present:
        bb.set(HUMAN_LANDMARKS, dict(landmarks))
    bb.set(TASK_CLAIMS, dict(snapshot.task_claims))
    bb.set(TASKS_DONE, list(snapshot.tasks_done))


class WorldFeed:
    """Before every root tick: the world on the blackboard and for the leaves, its task events (the module docstring).

    Args:
        world: the world reader.
        services: the leaves' services (their ``world`` is set to each tick's snapshot).
        bb: the root blackboard.
        tree: the built tree (its ``ctx.events`` gets the ``task`` events).
        loaded: the document (its cost model says which world inputs a tick needs).
        scenario: the ``--scenario`` (its ``blackboard:`` is written now), or None.
        input_timeout: seconds a tick waits for a missing world input the costs need.
    """

    def __init__(
        self,
        world: WorldState,
        services: Ros2Services,
        bb: Blackboard,
        tree: Any,
        loaded: Loaded,
        scenario: Scenario | None = None,
        input_timeout: float = DEFAULT_INPUT_TIMEOUT,
    ) -> None:
        self.world = world
        self.services = services
        self.bb = bb
        self.tree = tree
        self.input_timeout = input_timeout
        self.landmarks = scenario_landmarks(scenario)
        if scenario is not None:
            for key, value in scenario.blackboard.items():
                bb.set(key, value)
        self.evaluator = _evaluator(loaded)

    def update(self) -> WorldSnapshot:
        """Take the world (waiting, boundedly, for inputs the costs need), write it, report its events."""
        snapshot, events = self.world.take()
        write_world(self.bb, snapshot, self.landmarks)
        evaluator = self.evaluator
        if evaluator is not None and evaluator.missing_inputs(self.bb):
            deadline = time.monotonic() + self.input_timeout
            while evaluator.missing_inputs(self.bb):
                left = deadline - time.monotonic()
                if left <= 0:
                    break  # the cost-ordered node fails the tick, naming the entry
                self.world.wait_for_update(self.world.version(), min(left, 0.05))
                snapshot, more = self.world.take()
                events.extend(more)
                write_world(self.bb, snapshot, self.landmarks)
        self.services.world = snapshot
        sink = self.tree.ctx.events
        if sink is not None:
            for event in events:
                sink("task", **event.fields())
        return snapshot


def _evaluator(loaded: Loaded) -> CostEvaluator | None:
    """A cost evaluator of the document (only to ask which world inputs a tick needs), None without tasks."""
    doc = loaded.document
    if doc is None or not doc.task_list():
        return None
    from costbt_dsl.cost import CostEvaluator

    return CostEvaluator.from_document(doc, check=False)
