"""``costbt ros2 …``: ROS 2 commands. ``costbt ros2 serve TREE... [--period S] [--node-name N] [--trace F]``.

``interface list|show`` (:mod:`costbt_dsl.cli.ros2_interface`) is registered here too.

``serve`` is a tree execution server (:mod:`costbt_backends.ros2.tree_server`): other ROS nodes
start, watch and cancel the served documents' trees through the ``ExecuteTree`` action. Everything
ROS is imported inside the command, so ``costbt --help`` never loads cyclonedds.
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING, Annotated, NoReturn

import typer

from costbt_dsl.cli.common import (
    AllowUnknownOption,
    NodesOption,
    OutputFormat,
    check_trace_option,
    fail,
    guarded,
    interruptible,
    load_backend,
    make_factory,
    print_diagnostics,
    usage_error,
)
from costbt_dsl.cli.ros2_interface import interface_app
from costbt_dsl.cli.run import TickMode
from costbt_dsl.diagnostics import has_errors, sort_key

if TYPE_CHECKING:
    from costbt_dsl.loader import Loaded

__all__ = ["ros2_app", "serve"]

ros2_app = typer.Typer(
    name="ros2",
    help="ROS 2 commands: serve trees as an ExecuteTree action (needs the [ros2] extra).",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def serve(
    trees: Annotated[list[str], typer.Argument(help="The documents whose trees are served.", metavar="TREE")],
    period: Annotated[
        float,
        typer.Option("--period", min=0.001, max=86400.0, help="Wall seconds per root tick (at most a day)."),
    ] = 0.01,
    node_name: Annotated[str, typer.Option("--node-name", help="The ROS node's name.")] = "costbt",
    action: Annotated[
        str,
        typer.Option("--action", help="The action's name: absolute, relative to the namespace, or ~/ under the node."),
    ] = "~/execute_tree",
    trace: Annotated[
        str | None,
        typer.Option(
            "--trace",
            help="Write each goal's JSON Lines trace here; {n} is the goal's number, {tree} its tree "
            "(without them each goal replaces the last one's trace).",
        ),
    ] = None,
    tick_mode: Annotated[
        TickMode, typer.Option("--tick-mode", help="once (default) or exactly-once (BehaviorTree.ROS2's).")
    ] = TickMode.once,
    feedback_interval: Annotated[
        float,
        typer.Option(
            "--feedback-interval",
            min=0.0,
            max=86400.0,
            help="Seconds between feedbacks while the running node stays the same (0: every tick).",
        ),
    ] = 1.0,
    allow_unknown: AllowUnknownOption = False,
    nodes: NodesOption = None,
    fmt: Annotated[OutputFormat, typer.Option("--format", help="Diagnostics: text, full or json.")] = (
        OutputFormat.text
    ),
    ros_arg: Annotated[
        list[str] | None,
        typer.Option("--ros-arg", hidden=True, help="One ROS argument (the console script makes these of --ros-args)."),
    ] = None,
) -> None:
    """Serve the documents' trees as the ROS 2 action ~/execute_tree (costbt_interfaces/action/ExecuteTree).

    A goal names a tree (target_tree; empty: the first document's main tree) and may carry a payload
    (a JSON object's entries go on the root blackboard). One tree runs at a time; other goals are
    rejected meanwhile. Ctrl-C or SIGTERM halts a running tree, aborts its goal and exits 130 or 143.

    Example:

        costbt ros2 serve trees/paper/experiment.xml --period 0.02

        ros2 action send_goal /costbt/execute_tree costbt_interfaces/action/ExecuteTree "{target_tree: Boxing}"

        costbt ros2 serve mission.xml --ros-args -r __ns:=/robot1     # serves /robot1/costbt/execute_tree
    """
    from costbt_dsl.backend import RunRequest, backend_factory
    from costbt_dsl.runtime.runner import RunOptions

    check_trace_option(trace)
    ros_tokens = _ros_args(ros_arg)
    be = load_backend("ros2")
    factory = backend_factory(be, make_factory(nodes, fmt))
    options = RunOptions(tick_mode=tick_mode.value, period=period)
    extra: dict[str, object] = {"ros_args": ros_tokens} if ros_tokens is not None else {}
    request = RunRequest(options=options, allow_unknown=allow_unknown, factory=factory, extra=extra)
    documents = _load_all(trees, sorted(be.leaf_names(request)), allow_unknown, fmt, factory)
    from costbt_backends.ros2.tree_server import TraceTarget, TreeServer

    target = None
    if trace is not None:
        inputs = tuple(d.path for loaded in documents if loaded.document for d in loaded.document.all_documents())
        target = TraceTarget(trace, (*trees, *inputs))
    server = guarded(
        lambda: TreeServer.open(
            documents,
            request,
            node_name,
            period=period,
            tick_mode=tick_mode.value,
            name=action,
            trace=target,
            feedback_interval=feedback_interval,
        ),
        fmt,
    )
    try:
        served = ", ".join(sorted(server.trees))
        sys.stdout.write(f"serving {server.name} ({server.types.name}): trees {served}; Ctrl-C to stop\n")
        sys.stdout.flush()
        server.wait()
    except KeyboardInterrupt as exc:
        _stop(server, exc)
    finally:
        from costbt_dsl.runtime.interrupt import holding_signals

        with holding_signals():
            server.close()


def _stop(server: object, exc: KeyboardInterrupt) -> NoReturn:
    """A stop signal: halt the running tree, abort its goal, leave DDS; one line, exit 128+N."""
    from costbt_backends.ros2.tree_server import TreeServer
    from costbt_dsl.runtime.interrupt import exit_code, holding_signals, signal_gate, signal_name, signum_of

    assert isinstance(server, TreeServer)
    signum = signum_of(exc)
    name = signal_name(signum)
    with holding_signals():
        running = server.busy
        server.stop(f"the server was stopped by {name}")
        server.close()
    gate = signal_gate()
    if gate is None or not gate.reported:
        detail = "; the running tree was halted and its goal aborted" if running else ""
        sys.stderr.write(f"costbt: interrupted by {name}{detail}\n")
    if gate is not None:
        gate.reported = True
    raise typer.Exit(exit_code(signum))


def _ros_args(tokens: list[str] | None) -> list[str] | None:
    """The ``--ros-args`` tokens (as ``costbt run`` takes them), checked where the parser exists: exit 2 when wrong."""
    if tokens is None:
        return None
    tokens = [t for t in tokens if t]  # an empty --ros-args block gives one empty token
    try:
        from costbt_backends.ros2.ros_args import RosArgsError, parse_ros_args  # type: ignore[import-not-found,unused-ignore]
    except ModuleNotFoundError:  # the node API without ROS arguments: the backend ignores them
        return tokens
    try:
        parse_ros_args(tokens)
    except RosArgsError as exc:
        usage_error(f"--ros-args: {exc}")
    return tokens


def _load_all(
    files: list[str], known: list[str], allow_unknown: bool, fmt: OutputFormat, factory: object
) -> list[Loaded]:
    """Load every document; the errors of all of them are printed together (exit 1)."""
    from costbt_dsl.loader import load

    catalogue = getattr(factory, "catalogue", None)
    documents = []
    diags = list(getattr(factory, "diagnostics", []))
    for file in files:
        loaded = load(file, allow_unknown=True, known_leaves=known, warn_unknown=allow_unknown, catalogue=catalogue)
        documents.append(loaded)
        diags.extend(loaded.diagnostics)
    diags = sorted(dict.fromkeys(diags), key=sort_key)
    if has_errors(diags):
        fail(diags, fmt)
    print_diagnostics(diags, fmt)
    return documents


ros2_app.command("serve")(interruptible(serve))
ros2_app.add_typer(interface_app, name="interface")
