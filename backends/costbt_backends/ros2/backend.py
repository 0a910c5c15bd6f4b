"""The ``ros2`` backend: run a tree against a ROS 2 robot over Cyclone DDS (SPEC §9).

Action leaves (:mod:`~costbt_backends.ros2.leaves`) send ``costbt_interfaces/action/ExecuteTask``
goals to the action server ``/costbt/execute_task``; the world (presence, poses, intentions) comes
from the topics :mod:`~costbt_backends.ros2.world` reads, and before every root tick the backend
writes it on the root blackboard (``robot_position``, ``human_present``, ``human_position``,
``task_claims``, ``tasks_done``; a value nobody has published yet is left unset) and hands the
same snapshot to the condition leaves.

The clock is the wall clock; root ticks are paced to ``--period``-like ``options.period`` seconds
(a tick that runs long is followed at once by the next). Ctrl-C (``KeyboardInterrupt``) halts the
tree, which cancels each running goal and waits for its acknowledgement, then cancels whatever the
client still has running, closes the DDS participant, and re-raises so the CLI exits.

Before the first tick the backend waits (boundedly) for the action server and for the world
topics that have publishers to deliver their first samples, so the first tick does not see an empty
world only because discovery was still under way.

``request.extra`` may set ``action`` (the action's name), ``answer_timeout`` (s, how long a goal
may wait for the server to accept it: the "server unreachable" bound; also the longest wait for the
server before the first tick), ``halt_bound`` (s, how long a halt waits for a cancel
acknowledgement), ``discovery_grace`` and ``world_timeout`` (s, see
:meth:`~costbt_backends.ros2.world.WorldState.settle`).
"""

from __future__ import annotations

import importlib.util
import threading
from typing import TYPE_CHECKING, Any

from costbt_dsl.runtime.blackboard import Blackboard
from costbt_dsl.runtime.clock import WallClock
from costbt_dsl.runtime.runner import RunObserver, RunOptions, RunOutcome, halt_tree, run

if TYPE_CHECKING:
    from costbt_dsl.backend import RunRequest
    from costbt_dsl.loader import Loaded

__all__ = ["CODES", "DEFAULT_ACTION", "Ros2Backend"]

CODES: dict[str, str] = {
    "ROS101": "ROS_DOMAIN_ID is not an integer in 0..232",
}

#: The ExecuteTask action's default name.
DEFAULT_ACTION = "/costbt/execute_task"
#: Seconds a goal may wait for the server's answer before its leaf fails (server unreachable).
DEFAULT_ANSWER_TIMEOUT = 5.0
#: Seconds a halt waits for the server to acknowledge a cancel.
DEFAULT_HALT_BOUND = 2.0
#: Seconds to let discovery run, then to wait for the first world samples, before the first tick.
DEFAULT_DISCOVERY_GRACE = 0.5
DEFAULT_WORLD_TIMEOUT = 1.0
#: Python packages the backend needs (the ``[ros2]`` extra).
REQUIRED = ("cyclonedds", "rosbags")


class Ros2Backend:
    """ROS 2 without ROS: Cyclone DDS with ROS 2's wire conventions, rosbags' message types."""

    name = "ros2"
    description = "a ROS 2 robot over Cyclone DDS: ExecuteTask goals, world state from topics (needs [ros2])"

    def check(self) -> str | None:
        """None when cyclonedds and rosbags are importable, else which is missing."""
        missing = [name for name in REQUIRED if importlib.util.find_spec(name) is None]
        if missing:
            return f"missing Python package(s) {', '.join(missing)}: pip install 'costbt[ros2]'"
        return None

    def leaf_names(self, request: RunRequest) -> set[str]:
        """The ros2 leaf types: documents may use them without a node model."""
        from costbt_backends.ros2.leaves import LEAVES

        return set(LEAVES)

    def run(self, loaded: Loaded, request: RunRequest, observer: RunObserver | None = None) -> RunOutcome:
        """Run the main tree against the robot (see the module docstring).

        Raises:
            DiagnosticError: ``$ROS_DOMAIN_ID`` is invalid (ROS101), or the interface files or the
                document cannot be built.
            KeyboardInterrupt: after halting the tree and canceling every goal.
        """
        from costbt_backends.ros2.action_client import ActionClient
        from costbt_backends.ros2.goal_tracker import cancel_all
        from costbt_backends.ros2.leaves import SERVICE, Ros2Services
        from costbt_backends.ros2.node import Ros2Node, domain_id_from_env
        from costbt_backends.ros2.world import WorldState
        from costbt_dsl.diagnostics import DiagnosticError, SourceSpan, error

        try:
            domain_id = domain_id_from_env()
        except ValueError as exc:
            raise DiagnosticError([error("ROS101", str(exc), SourceSpan("$ROS_DOMAIN_ID", 1, 1))]) from None

        doc = loaded.document
        tasks = {t.id for t in doc.task_list()} if doc is not None else set()
        extra = request.extra
        node = Ros2Node("costbt", domain_id=domain_id)
        try:
            client = ActionClient(node, str(extra.get("action", DEFAULT_ACTION)), node.types.execute_task)
            world = WorldState(node, tasks or None)
            services = Ros2Services(
                client=client,
                answer_timeout=float(extra.get("answer_timeout", DEFAULT_ANSWER_TIMEOUT)),  # type: ignore[arg-type]
                halt_bound=float(extra.get("halt_bound", DEFAULT_HALT_BOUND)),  # type: ignore[arg-type]
            )
            client.wait_for_server(services.answer_timeout)
            world.settle(
                float(extra.get("discovery_grace", DEFAULT_DISCOVERY_GRACE)),  # type: ignore[arg-type]
                float(extra.get("world_timeout", DEFAULT_WORLD_TIMEOUT)),  # type: ignore[arg-type]
            )
            root_bb = Blackboard()
            tree = _build(loaded, services, SERVICE, root_bb, observer)
            clock = tree.clock
            period = request.options.period
            pause = threading.Event()

            def before_tick(k: int) -> None:
                if k > 1:  # pace the ticks on the wall clock
                    pause.wait(max(0.0, (k - 1) * period - clock.now()))
                snapshot = world.snapshot()
                services.world = snapshot
                _write_world(root_bb, snapshot)

            options = RunOptions(
                ticks=request.options.ticks,
                until_done=request.options.until_done,
                tick_mode=request.options.tick_mode,
                period=period,
            )
            try:
                return run(tree, options, observer, before_tick=before_tick)
            except KeyboardInterrupt:
                halt_tree(tree, observer)
                cancel_all(client, services.halt_bound)
                raise
        finally:
            node.close()


def _build(loaded: Loaded, services: Any, key: str, root_bb: Blackboard, observer: RunObserver | None) -> Any:
    """The runtime tree with the ros2 leaves, on the wall clock."""
    from costbt_backends.ros2.leaves import LEAVES
    from costbt_dsl.compile.build import build_program
    from costbt_dsl.compile.lower import LoweringError
    from costbt_dsl.runtime.node import NodeRuntimeError

    def factory(spec: Any, ctx: Any, name: str, path: str, bb: Blackboard, ports: Any, span: Any) -> Any:
        cls = LEAVES.get(spec.id)
        if cls is None:
            return None
        ctx.services[key] = services
        try:
            return cls(ctx, name, spec.id, path, bb, ports, (), span)
        except NodeRuntimeError as exc:  # a missing port: a located BLD001 diagnostic
            raise LoweringError(exc.message, span) from None

    # A trace writer observes nodes too (on_leaf, on_halt, on_status); a plain RunObserver does not.
    observers = [observer] if observer is not None and hasattr(observer, "on_leaf") else []
    tree = build_program(loaded, factory, clock=WallClock(), blackboard=root_bb, observers=observers)  # type: ignore[arg-type]
    tree.ctx.services[key] = services
    return tree


def _write_world(bb: Blackboard, snapshot: Any) -> None:
    """The snapshot's known values on the root blackboard (fresh objects: earlier values stay intact)."""
    if snapshot.robot_position is not None:
        bb.set("robot_position", list(snapshot.robot_position))
    if snapshot.human_present is not None:
        bb.set("human_present", snapshot.human_present)
    if snapshot.human_position is not None:
        bb.set("human_position", list(snapshot.human_position))
    bb.set("task_claims", dict(snapshot.task_claims))
    bb.set("tasks_done", list(snapshot.tasks_done))
