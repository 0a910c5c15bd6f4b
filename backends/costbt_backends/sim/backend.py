"""The sim backend (SPEC.md §9): a deterministic simulated cell on a virtual clock.

``costbt run TREE --backend sim --scenario SC.yaml [--trace T.jsonl] [--seed N]`` builds the cell
of the scenario (:mod:`.scenario`), the tree with the sim leaves (:mod:`.leaves`), and runs it
with the shared run loop. Per root tick call, before the cost model is evaluated: the cell moves
on to the clock's time (the robot's action, the workers, their presence and intentions), its
state is written to the root blackboard (:mod:`.world`), and the trace gets:

* ``task`` events (``task``, ``agent``: ``robot`` or a worker's id, ``phase``: ``claim``,
  ``start``, ``done``, ``abandon``) when they happen — in the cell's step or in a leaf's tick;
* ``agent`` events (``agent``: id, ``position``: ``[x, y, z]`` rounded to 1 mm, ``carrying``:
  task id or null) for every agent whose rounded position or carrying changed since its last
  ``agent`` event, and for every agent at tick 1 — after the cell's step and after a leaf starts
  or halts a robot action (a halted robot that puts its object down says so in that tick).

The run ends when the tree finishes or after the scenario's ``duration`` (``--ticks`` and
``--until-done`` override). ``--seed`` wins over the scenario's ``seed``. Same document, scenario
and seed: byte-identical trace.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from costbt_backends.sim.cell import Cell
from costbt_backends.sim.leaves import NODE_TYPES, SERVICE, SimWorld
from costbt_backends.sim.scenario import Scenario, Vec3, check_against_tasks, load_scenario
from costbt_backends.sim.world import WorldPublisher
from costbt_dsl.backend import RunRequest, backend_factory
from costbt_dsl.diagnostics import DiagnosticError
from costbt_dsl.ir.document import Document
from costbt_dsl.runtime.blackboard import Blackboard
from costbt_dsl.runtime.clock import Clock, VirtualClock
from costbt_dsl.runtime.engine import Tree
from costbt_dsl.runtime.node import Observer
from costbt_dsl.runtime.runner import RunObserver, RunOptions, RunOutcome, run

if TYPE_CHECKING:
    from costbt_dsl import Factory, TreeNode
    from costbt_dsl.loader import Loaded


class SimClock(VirtualClock):
    """The sim's clock: a :class:`~costbt_dsl.runtime.clock.VirtualClock` (on its 1 ns grid)."""


@dataclass
class SimProgram:
    """A built sim run: the tree, the cell, and the hook that moves the world before each root tick."""

    tree: Tree
    cell: Cell
    world: SimWorld
    scenario: Scenario
    seed: int

    def sync(self) -> None:
        """Move the cell to the clock's time, publish it, and report ``agent`` events."""
        cell = self.cell
        dt = self.tree.clock.now() - cell.time
        cell.step(dt if dt > 0.0 else 0.0)
        self.world.report()

    def ticks(self) -> int:
        """Root tick calls that cover the scenario's duration (tick 1 at t = 0)."""
        return math.floor(self.scenario.duration / self.scenario.period + 1e-9) + 1


def with_task_positions(loaded: Loaded, positions: dict[str, Vec3]) -> Loaded:
    """``loaded`` with the scenario's task positions in place of the document's (every include too)."""
    doc = loaded.document
    if not positions or doc is None:
        return loaded

    def rewrite(d: Document) -> Document:
        tasks = tuple(replace(t, position=positions[t.id]) if t.id in positions else t for t in d.tasks)
        includes = tuple(
            replace(inc, document=rewrite(inc.document)) if inc.document is not None else inc for inc in d.includes
        )
        return replace(d, tasks=tasks, includes=includes)

    return replace(loaded, document=rewrite(doc))


def resolve_seed(request: RunRequest, scenario: Scenario) -> int:
    """``--seed`` when given (``request.extra["seed_given"]``, else a non-zero ``seed``), else the scenario's."""
    given = request.extra.get("seed_given")
    if given is None:
        given = request.seed != 0
    if given or scenario.seed is None:
        return request.seed
    return scenario.seed


def build_sim(
    loaded: Loaded,
    scenario: Scenario,
    seed: int,
    observers: list[Observer] | None = None,
    clock: Clock | None = None,
    factory: Factory | None = None,
) -> SimProgram:
    """Build the cell and the tree for ``scenario``.

    Node types are ``factory``'s (a user's node packages, with the sim leaves winning; see
    :func:`costbt_dsl.backend.backend_factory`); default: the sim leaves only.

    Raises:
        DiagnosticError: the scenario names tasks the document lacks, or the document cannot be built.
    """
    doc = loaded.document
    tasks = doc.task_list() if doc is not None else []
    diags = check_against_tasks(scenario, [t.id for t in tasks])
    if diags:
        raise DiagnosticError(diags)
    loaded = with_task_positions(loaded, scenario.tasks)
    doc = loaded.document
    tasks = doc.task_list() if doc is not None else []
    positions = {t.id: t.position for t in tasks}
    human_tasks = {t.id for t in tasks if "human" in t.agents}
    cell = Cell(scenario, positions, human_tasks, seed)
    root_bb = Blackboard()
    for k, v in scenario.blackboard.items():
        root_bb.set(k, v)
    world = SimWorld(cell, WorldPublisher(cell, root_bb))
    world.publisher.publish()

    nodes = factory if factory is not None else backend_factory(SimBackend())
    tree = nodes.build(
        loaded,
        clock=clock or SimClock(),
        blackboard=root_bb,
        observers=observers or [],
        services={SERVICE: world},
    )
    program = SimProgram(tree, cell, world, scenario, seed)

    def sink(event: str, **fields: object) -> None:
        events = tree.ctx.events
        if events is not None:
            events(event, **fields)

    cell.sink = sink
    return program


class SimBackend:
    """A deterministic simulated cell: robot, workers, objects, box (``--scenario SC.yaml``)."""

    name = "sim"
    description = "a simulated cell with a mobile manipulator and scripted workers (--scenario SC.yaml)"

    def check(self) -> str | None:
        """Always available."""
        return None

    def node_types(self) -> tuple[type[TreeNode], ...]:
        """The sim leaves (:mod:`.leaves`): their ports are declared in Python, so documents need no model."""
        return NODE_TYPES

    def leaf_names(self, request: RunRequest) -> set[str]:
        """The IDs of :meth:`node_types`, for a document loaded without the backend's factory.

        (With it, as ``costbt run`` loads, they are registered types and their ports are checked.)
        """
        return {cls.node_id or cls.__name__ for cls in self.node_types()}

    def scenario_for(self, request: RunRequest) -> Scenario:
        """The request's scenario (the defaults when none was given). Raises DiagnosticError."""
        return load_scenario(request.scenario) if request.scenario else Scenario("<none>")

    def tick_mode(self, request: RunRequest) -> str:
        """The scenario's ``tick_mode`` unless ``--tick-mode`` was given. Raises DiagnosticError."""
        scenario = self.scenario_for(request)
        mode = request.options.tick_mode
        return mode if request.tick_mode_given or scenario.tick_mode is None else scenario.tick_mode

    def run(self, loaded: Loaded, request: RunRequest, observer: RunObserver | None = None) -> RunOutcome:
        """Run the main tree in the scenario's cell. Raises DiagnosticError for a bad scenario."""
        scenario = self.scenario_for(request)
        node_observers: list[Observer] = [observer] if observer is not None else []  # type: ignore[list-item]
        factory = request.factory if request.factory is not None else backend_factory(self)
        program = build_sim(loaded, scenario, resolve_seed(request, scenario), node_observers, factory=factory)
        opts = request.options
        options = RunOptions(
            ticks=opts.ticks if request.ticks_given else program.ticks(),
            until_done=opts.until_done if request.ticks_given else True,
            tick_mode=opts.tick_mode if request.tick_mode_given or scenario.tick_mode is None else scenario.tick_mode,
            period=scenario.period,
        )
        sync: Callable[[int], None] = lambda _k: program.sync()  # noqa: E731
        return run(program.tree, options, observer, before_tick=sync)
