"""The ``ros2`` backend: run a tree against a ROS 2 robot over Cyclone DDS (SPEC §9).

Leaves for any ROS interface (:mod:`~costbt_backends.ros2.ros_nodes`) come from the user's node
packages (``RosActionNode`` … subclasses, registered as any node) and from the document's declared
ROS leaves (:mod:`~costbt_backends.ros2.declared`, registered by :func:`_build`); they share the
run's :class:`~costbt_backends.ros2.ros_nodes.RosEndpoints` (``Ros2Services.endpoints()``), and the
interface types are those the document's ROS settings name (:func:`document_types`).

Action leaves (:mod:`~costbt_backends.ros2.leaves`) send ``costbt_interfaces/action/ExecuteTask``
goals to the action server ``/costbt/execute_task``; the world (presence, poses, intentions: the
workers' and the robot's own work) comes from the topics :mod:`~costbt_backends.ros2.world` reads,
and before every root tick :class:`~costbt_backends.ros2.feed.WorldFeed` writes it on the root
blackboard (``robot_position``, ``human_present``, ``human_position``, ``task_claims``,
``tasks_done``; a value nobody has published yet is left unset), hands the same snapshot to the
condition leaves, and reports the intentions heard as the trace's ``task`` events. A world input
the cost model needs and has not got is waited for, up to ``input_timeout`` s, then the tick fails
naming it. ``--scenario`` is applied as the sim applies it to the tree (its task positions, its
``blackboard:`` entries, its worker's landmarks: :func:`~costbt_backends.ros2.feed.apply_scenario`).

The clock is the wall clock; root ticks are paced to a period of wall seconds (a tick that runs
long is followed at once by the next): ``extra["period"]``, else the ``--scenario`` file's
``period``, else ``options.period`` (:func:`run_options`). Halting the tree (the run loop halts it
on Ctrl-C or SIGTERM, and when the run ends with it still RUNNING) halts each running action leaf,
which cancels its goal and waits up to ``halt_bound`` s for the robot's answer; however the run
ends, whatever goal the client still has running is canceled the same way and the DDS participant
is closed, with further signals held back meanwhile. A signal during the start-up waits (for the
server, the first samples) closes the participant and propagates as ``KeyboardInterrupt``; the
command says so in one line and exits 130 or 143.

Before the first tick the backend builds the tree (so the leaves' clients and subscriptions start
discovery), then waits (boundedly) for the ExecuteTask server when the tree has an ExecuteTask
leaf, and for the world topics that have publishers to deliver their first samples, so the first
tick does not see an empty world only because discovery was still under way.

``request.extra`` may set ``period`` (s, see above), ``action`` (the action's name),
``answer_timeout`` (s, how long a goal may wait for the server to accept it: the "server
unreachable" bound; also the longest wait for the server before the first tick), ``halt_bound`` (s,
how long a halt waits for a cancel acknowledgement), ``discovery_grace`` and ``world_timeout`` (s,
see :meth:`~costbt_backends.ros2.world.WorldState.settle`), ``input_timeout`` (s, see above).
"""

from __future__ import annotations

import importlib.util
import math
import threading
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from costbt_dsl.runtime.blackboard import Blackboard
from costbt_dsl.runtime.clock import Clock, WallClock
from costbt_dsl.runtime.interrupt import holding_signals
from costbt_dsl.runtime.runner import RunObserver, RunOptions, RunOutcome, run

if TYPE_CHECKING:
    from costbt_backends.ros2.action_client import ActionClient
    from costbt_backends.ros2.feed import WorldFeed
    from costbt_backends.ros2.leaves import Ros2Services
    from costbt_backends.ros2.node import Ros2Node
    from costbt_backends.ros2.sim_clock import SimClock
    from costbt_backends.ros2.world import WorldState
    from costbt_backends.sim.scenario import Scenario
    from costbt_dsl import Factory, TreeNode
    from costbt_dsl.backend import RunRequest
    from costbt_dsl.loader import Loaded

__all__ = [
    "CODES",
    "DEFAULT_ACTION",
    "Ros2Backend",
    "Ros2Link",
    "document_types",
    "join",
    "ros_leaves",
    "run_options",
    "stop_goals",
]

CODES: dict[str, str] = {
    "ROS101": "ROS_DOMAIN_ID is not an integer in 0..232",
    "ROS102": "a ROS argument (--ros-args), node name, namespace, remapping or world topic is invalid",
    "ROS103": "use_sim_time is true but no /clock message arrived in time",
}

#: The ExecuteTask action's default name (relative: in the node's namespace).
DEFAULT_ACTION = "costbt/execute_task"
#: Wall seconds to wait for the first /clock message under use_sim_time.
DEFAULT_CLOCK_TIMEOUT = 10.0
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
    description = (
        "a ROS 2 robot over Cyclone DDS: leaves for any action, service or topic, ExecuteTask goals, "
        "world state from topics (needs [ros2])"
    )

    def check(self) -> str | None:
        """None when cyclonedds and rosbags are importable, else which is missing."""
        missing = [name for name in REQUIRED if importlib.util.find_spec(name) is None]
        if missing:
            return f"missing Python package(s) {', '.join(missing)}: pip install 'costbt[ros2]'"
        return None

    def node_types(self) -> tuple[type[TreeNode], ...]:
        """The ros2 leaves (:mod:`.leaves`): their ports are declared in Python, so documents need no model."""
        from costbt_backends.ros2.leaves import NODE_TYPES

        return NODE_TYPES

    def leaf_names(self, request: RunRequest) -> set[str]:
        """The IDs of :meth:`node_types`, for a document loaded without the backend's factory."""
        return {cls.node_id or cls.__name__ for cls in self.node_types()}

    def tick_mode(self, request: RunRequest) -> str:
        """The ``--scenario``'s ``tick_mode`` unless ``--tick-mode`` was given (see :func:`run_options`)."""
        return run_options(request).tick_mode

    def run(self, loaded: Loaded, request: RunRequest, observer: RunObserver | None = None) -> RunOutcome:
        """Run the main tree against the robot (see the module docstring).

        Raises:
            DiagnosticError: ``$ROS_DOMAIN_ID`` is invalid (ROS101), or the interface files or the
                document cannot be built.
            KeyboardInterrupt: Ctrl-C or SIGTERM before the tree runs (the wait for the robot), after
                leaving DDS. Once the tree runs, a signal halts it and the outcome says so
                (``interrupted``; :func:`costbt_dsl.runtime.runner.run`).
        """
        from costbt_backends.ros2.feed import apply_scenario
        from costbt_backends.ros2.leaves import SERVICE

        options = run_options(request)
        loaded, scenario = apply_scenario(loaded, request)
        link = join(loaded, request, "costbt")
        tree: Any = None
        try:
            root_bb = Blackboard()
            # built first: the leaves' subscriptions and clients discover their peers during the waits
            tree = _build(loaded, link.services, SERVICE, root_bb, observer, request.factory, link.clock)
            link.settle(request, wait_for_robot=_uses_execute_task(tree))
            if link.clock is not None:
                link.clock.zero()  # the waits took sim time: tree time 0 is the first tick's
            feed = link.feed(tree, root_bb, loaded, scenario, request)
            period = options.period

            def before_tick(k: int) -> None:
                if k > 1:  # pace the ticks on the tree's clock (wall, or sim time)
                    link.wait_until((k - 1) * period, tree.clock)
                feed.update()

            return run(tree, options, observer, before_tick=before_tick)
        finally:  # however the run ended (ticks used up, halted, interrupted, failed): stop the robot
            with holding_signals():  # a second Ctrl-C must not leave a goal running
                stop_goals(tree, link.services.halt_bound)
                link.services.cancel_all(link.services.halt_bound)
                link.services.failures.summary()
                link.node.close()


@dataclass
class Ros2Link:
    """A ros2 run's connection: the DDS participant, the action client, the world reader, the leaves' services.

    Made by :func:`join`; whoever made it closes ``node``.
    """

    node: Ros2Node
    client: ActionClient
    world: WorldState
    services: Ros2Services
    clock: SimClock | None = None  # the tree's clock under use_sim_time (else the tree makes a wall clock)

    def wait_until(self, t: float, clock: Clock) -> None:
        """Wait until ``clock`` reads ``t`` seconds (a SimClock waits on sim time, else a wall wait)."""
        from costbt_backends.ros2.sim_clock import SimClock

        if isinstance(clock, SimClock):
            clock.wait_until(t)
        else:
            threading.Event().wait(max(0.0, t - clock.now()))

    def feed(
        self, tree: Any, root_bb: Blackboard, loaded: Loaded, scenario: Scenario | None, request: RunRequest
    ) -> WorldFeed:
        """The :class:`~costbt_backends.ros2.feed.WorldFeed` of this link for ``tree`` (``extra["input_timeout"]``)."""
        from costbt_backends.ros2.feed import DEFAULT_INPUT_TIMEOUT, WorldFeed

        timeout = float(request.extra.get("input_timeout", DEFAULT_INPUT_TIMEOUT))  # type: ignore[arg-type]
        return WorldFeed(self.world, self.services, root_bb, tree, loaded, scenario, timeout)

    def settle(self, request: RunRequest, wait_for_robot: bool = True) -> None:
        """Wait, boundedly, for the action server and the world topics' first samples (the module docstring).

        ``wait_for_robot`` False: the tree has no ExecuteTask leaf, so its server is not waited for.
        """
        extra = request.extra
        if wait_for_robot:
            self.client.wait_for_server(self.services.answer_timeout)
        self.world.settle(
            float(extra.get("discovery_grace", DEFAULT_DISCOVERY_GRACE)),  # type: ignore[arg-type]
            float(extra.get("world_timeout", DEFAULT_WORLD_TIMEOUT)),  # type: ignore[arg-type]
        )


def join(loaded: Loaded, request: RunRequest, node_name: str) -> Ros2Link:
    """Join ``$ROS_DOMAIN_ID`` as ``node_name``: the action client, the world reader of the document's tasks.

    ``request.extra`` may carry ``ros_args`` (the tokens after ``--ros-args``:
    :mod:`~costbt_backends.ros2.ros_args`; ``-r __node:=``/``__ns:=`` rename and move the node,
    other ``-r`` rules remap its names, ``-p use_sim_time:=true`` puts the tree on ``/clock``),
    ``world_topics`` (:meth:`~costbt_backends.ros2.world.WorldTopics.from_settings`), name the
    action and set ``answer_timeout``, ``halt_bound`` (the module docstring) and ``clock_timeout``
    (wall seconds to wait for the first ``/clock`` message under ``use_sim_time``; default 10).
    The action and world names are resolved in the node's namespace. The only wait here is that
    one for ``/clock``; :meth:`Ros2Link.settle` does the others.

    Raises:
        DiagnosticError: ``$ROS_DOMAIN_ID`` is invalid (ROS101), a ROS argument, name or world
            topic is invalid (ROS102), no ``/clock`` came (ROS103), or the interface files cannot be read.
    """
    from costbt_backends.ros2.action_client import ActionClient
    from costbt_backends.ros2.leaves import Ros2Services
    from costbt_backends.ros2.names import RosNameError
    from costbt_backends.ros2.node import Ros2Node, domain_id_from_env
    from costbt_backends.ros2.ros_args import RosArgsError, parse_ros_args
    from costbt_backends.ros2.sim_clock import SimClock
    from costbt_backends.ros2.world import WorldState, WorldTopics
    from costbt_dsl.diagnostics import DiagnosticError, SourceSpan, error

    try:
        domain_id = domain_id_from_env()
    except ValueError as exc:
        raise DiagnosticError([error("ROS101", str(exc), SourceSpan("$ROS_DOMAIN_ID", 1, 1))]) from None
    extra = request.extra
    try:
        tokens = extra.get("ros_args") or ()
        if not isinstance(tokens, (list, tuple)):
            raise ValueError(f"extra['ros_args'] must be the list of ROS arguments, got {tokens!r}")
        ros = parse_ros_args([str(t) for t in tokens])
        mine = ros.for_node(node_name)
        topics = WorldTopics.from_settings(extra.get("world_topics"))  # type: ignore[arg-type]
    except (RosArgsError, ValueError) as exc:
        raise DiagnosticError([error("ROS102", str(exc), SourceSpan("--ros-args", 1, 1))]) from None
    doc = loaded.document
    tasks = {t.id for t in doc.task_list()} if doc is not None else set()
    try:
        node = Ros2Node(
            mine.name,
            namespace=mine.namespace,
            remappings=mine.remappings,
            domain_id=domain_id,
            types=document_types(loaded, _interface_folders(extra)),
            enclave=ros.enclave or "/",
        )
    except RosNameError as exc:
        raise DiagnosticError([error("ROS102", str(exc), SourceSpan("--ros-args", 1, 1))]) from None
    try:
        try:
            action = node.resolve_name(str(extra.get("action", DEFAULT_ACTION)))
            client = ActionClient(node, action, node.types.execute_task)
            world = WorldState(node, tasks or None, topics)
        except RosNameError as exc:
            raise DiagnosticError([error("ROS102", str(exc), SourceSpan("--ros-args", 1, 1))]) from None
        services = Ros2Services(
            client=client,
            answer_timeout=float(extra.get("answer_timeout", DEFAULT_ANSWER_TIMEOUT)),  # type: ignore[arg-type]
            halt_bound=float(extra.get("halt_bound", DEFAULT_HALT_BOUND)),  # type: ignore[arg-type]
        )
        clock: SimClock | None = None
        if mine.use_sim_time:
            clock = SimClock(node)
            wait = float(extra.get("clock_timeout", DEFAULT_CLOCK_TIMEOUT))  # type: ignore[arg-type]
            if not clock.wait_started(wait):
                message = (
                    f"use_sim_time is true but no rosgraph_msgs/msg/Clock came on {clock.topic} within {wait:g} s "
                    "(is the simulator or `ros2 bag play --clock` running on this ROS_DOMAIN_ID?)"
                )
                raise DiagnosticError([error("ROS103", message, SourceSpan(clock.topic, 1, 1))])
    except BaseException:
        node.close()
        raise
    return Ros2Link(node, client, world, services, clock)


def stop_goals(tree: Any, bound: float) -> None:
    """Cancel the goal of every action leaf of ``tree`` (None: no tree) that may still run, each within ``bound`` s.

    Unlike a halt it reports nothing: it is what ends a run whose root was still RUNNING (the ticks
    ran out) without leaving the robot working; a goal not yet answered is waited for, then canceled.
    The ExecuteTask leaves wait up to ``bound``, the leaves for any action up to their ``cancel_timeout``.
    """
    from costbt_backends.ros2.goal_tracker import GoalTracker
    from costbt_backends.ros2.leaves import ExecuteTaskNode
    from costbt_backends.ros2.ros_nodes import RosActionNode

    for node in getattr(tree, "nodes", ()):
        tracker = getattr(node, "tracker", None)
        if not isinstance(tracker, GoalTracker):
            continue
        if isinstance(node, ExecuteTaskNode):
            tracker.halt(bound)
        elif isinstance(node, RosActionNode):
            tracker.halt(node.cancel_bound())


def _uses_execute_task(tree: Any) -> bool:
    """Whether ``tree`` has an ExecuteTask leaf (whose server the run waits for before the first tick)."""
    from costbt_backends.ros2.leaves import ExecuteTaskNode

    return any(isinstance(node, ExecuteTaskNode) for node in getattr(tree, "nodes", ()))


def ros_leaves(loaded: Loaded) -> list[Any]:
    """The ROS leaves declared in the loaded document and its includes (none before the IR has them)."""
    doc = loaded.document
    method = getattr(doc, "ros_leaf_list", None)
    return list(method()) if callable(method) else []


def _interface_folders(extra: dict[str, object]) -> list[str]:
    """``extra["interfaces"]``: the ``--interfaces`` folders of the command."""
    folders = extra.get("interfaces", ())
    return [str(f) for f in folders] if isinstance(folders, list | tuple) else []


def document_types(loaded: Loaded, extra: Sequence[str] = ()) -> Any:
    """The interface types of the document's ROS settings (folders relative to the document) and ``extra`` folders.

    ``extra`` are ``--interfaces`` folders (``request.extra["interfaces"]``).

    Raises:
        DiagnosticError: the interface files cannot be read.
    """
    import os

    from costbt_backends.ros2.declared import types_for

    doc = loaded.document
    settings = getattr(doc, "ros_settings", None) if doc is not None else None
    base = os.path.dirname(os.path.abspath(doc.path)) if doc is not None and doc.path else "."
    return types_for(settings, base, extra)


def run_options(request: RunRequest) -> RunOptions:
    """How a ros2 run is paced: ``request.options`` with the period and tick mode it runs at.

    The period (wall seconds per root tick) is ``request.extra["period"]`` when set, else the
    ``--scenario`` file's ``period`` when one is given (the period the robot process and ``costbt
    serve --backend ros2`` use for it), else ``request.options.period``. The tick mode is the
    scenario's ``tick_mode`` when it has one and ``--tick-mode`` was not given.

    Raises:
        DiagnosticError: the scenario file is invalid (its located ``SIM0xx`` diagnostics).
        ValueError: ``extra["period"]`` is not a number of seconds in (0, 86400] (a day, as a scenario's
            ``period``: an infinite or huge period made the tick's wait raise OverflowError).
    """
    opts = request.options
    period, tick_mode = opts.period, opts.tick_mode
    if request.scenario:
        from costbt_backends.sim.scenario import load_scenario

        scenario = load_scenario(request.scenario)
        period = scenario.period
        if scenario.tick_mode is not None and not request.tick_mode_given:
            tick_mode = scenario.tick_mode
    if "period" in request.extra:
        from costbt_backends.sim.scenario import LIMITS

        period = float(request.extra["period"])  # type: ignore[arg-type]
        if not (math.isfinite(period) and 0.0 < period <= LIMITS["time"]):
            raise ValueError(
                f"the ros2 period must be a positive number of seconds, got {period!r} (at most {LIMITS['time']:g})"
            )
    return RunOptions(ticks=opts.ticks, until_done=opts.until_done, tick_mode=tick_mode, period=period)


def _build(
    loaded: Loaded,
    services: Any,
    key: str,
    root_bb: Blackboard,
    observer: RunObserver | None,
    factory: Factory | None = None,
    clock: Clock | None = None,
) -> Any:
    """The runtime tree with ``factory``'s nodes (default: the ros2 leaves) and the document's declared ROS leaves.

    Its clock is ``clock`` (a SimClock under ``use_sim_time``, zeroed now), else a new wall clock.
    """
    from costbt_backends.ros2.declared import with_declared
    from costbt_backends.ros2.sim_clock import SimClock
    from costbt_dsl.backend import backend_factory

    if isinstance(clock, SimClock):
        clock.zero()  # tree time 0 is now, as a WallClock made here would have it
    nodes = factory if factory is not None else backend_factory(Ros2Backend())
    nodes = with_declared(nodes, ros_leaves(loaded))
    return nodes.build(
        loaded,
        clock=clock if clock is not None else WallClock(),
        blackboard=root_bb,
        observers=[observer] if observer is not None else [],
        services={key: services},
    )
