"""``costbt run FILE [--backend …] [--script S.yaml] [--ticks N] [--until-done] [--tick-mode …] [--trace T]
[--btlog L.btlog] [--ros-args … [--]]``."""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Collection
from enum import Enum
from typing import IO, TYPE_CHECKING, Annotated, cast

import typer

from costbt_dsl.cli.common import (
    EXIT_FAILURE,
    EXIT_INVALID,
    EXIT_OK,
    EXIT_RAISED,
    AllowUnknownOption,
    InterfacesOption,
    NodesOption,
    OutputFormat,
    check_output_file,
    check_path_option,
    check_trace_option,
    fail,
    guarded,
    interrupted_exit,
    load_backend,
    load_for_run,
    make_factory,
    open_trace_file,
    print_diagnostics,
    trace_write_failure,
    usage_error,
)
from costbt_dsl.diagnostics import Diagnostic, SourceSpan, error
from costbt_dsl.runtime.runner import MAX_TICKS
from costbt_dsl.runtime.status import FAILURE, status_name

if TYPE_CHECKING:
    from costbt_dsl.loader import Loaded
    from costbt_dsl.runtime.runner import RunOutcome
    from costbt_dsl.runtime.trace import TraceFile, TraceWriter


class TickMode(str, Enum):
    """BT.CPP's tickOnce (``once``) or tickExactlyOnce (``exactly-once``)."""

    once = "once"
    exactly_once = "exactly-once"


def run(
    file: Annotated[
        str, typer.Argument(help="The document to run, or a NAME.graph.json from costbt compile.", metavar="FILE")
    ],
    backend: Annotated[str, typer.Option("--backend", help="dry-run, sim, ros2 or an installed plugin.")] = ("dry-run"),
    script: Annotated[str | None, typer.Option("--script", help="dry-run script (YAML).")] = None,
    scenario: Annotated[str | None, typer.Option("--scenario", help="sim scenario (YAML).")] = None,
    ticks: Annotated[
        int | None,
        typer.Option("--ticks", min=1, max=MAX_TICKS, help="Make exactly N root tick calls (at most 1,000,000)."),
    ] = None,
    until_done: Annotated[bool, typer.Option("--until-done", help="Stop at the first SUCCESS or FAILURE.")] = False,
    tick_mode: Annotated[TickMode | None, typer.Option("--tick-mode", help="once (default) or exactly-once.")] = (None),
    trace: Annotated[str | None, typer.Option("--trace", help="Write the JSON Lines trace here.")] = None,
    btlog: Annotated[
        str | None,
        typer.Option("--btlog", help="Write a Groot2 log of the run here (BT.CPP's FileLogger2, a .btlog file)."),
    ] = None,
    plots: Annotated[
        str | None,
        typer.Option(
            "--plots", help="Write plots of the run into this folder (the trace goes there too without --trace)."
        ),
    ] = None,
    seed: Annotated[
        int | None, typer.Option("--seed", help="Random seed (sim; default: the scenario's, else 0).")
    ] = None,
    period: Annotated[
        float | None,
        typer.Option(
            "--period",
            min=0.001,
            max=86400.0,
            help="ros2: wall seconds per root tick (default: the scenario's, or 0.01; at most a day).",
        ),
    ] = None,
    allow_unknown: AllowUnknownOption = False,
    nodes: NodesOption = None,
    interfaces: InterfacesOption = None,
    fmt: Annotated[OutputFormat, typer.Option("--format", help="text, full or json.")] = OutputFormat.text,
    ros_arg: Annotated[
        list[str] | None,
        typer.Option("--ros-arg", hidden=True, help="One ROS argument (the console script makes these of --ros-args)."),
    ] = None,
) -> None:
    """Execute a tree on a backend. Exit 0 ok, 1 invalid input, 3 the tree ended in FAILURE, 4 a node raised.

    Without --ticks the tree is ticked until it completes (like tickWhileRunning). A NAME.graph.json
    written by `costbt compile` runs exactly as its source does (the same trace, byte for byte).

    Node types come from the built-ins, the installed node packages, --nodes and the backend; where
    a package and the backend implement the same ID, the backend's leaf is used (a NODE004 warning
    says so). Under dry-run, leaves the script names are scripted even when a package implements them.

    Example:

        costbt run trees/hello.xml --backend dry-run --script trees/hello.script.yaml --trace out/hello.jsonl
        costbt run my_tree.xml --nodes my_nodes.py --until-done
        costbt run tree.xml --backend ros2 --ros-args -r __ns:=/robot1 -p use_sim_time:=true

    ROS arguments (ros2 backend): everything after --ros-args, up to an optional --, as ROS 2
    programs take them: -r/--remap [node:]from:=to (with __ns:= and __node:=), -p/--param
    name:=value (use_sim_time), --params-file FILE, -e/--enclave; see docs/ros2.md.
    """
    from costbt_dsl.backend import RunRequest, backend_factory, backend_warnings, effective_tick_mode
    from costbt_dsl.groot.cli_output import btlog_write_failure, open_btlog
    from costbt_dsl.groot.fanout import combine
    from costbt_dsl.runtime.runner import RunOptions

    check_trace_option(trace)
    _check_btlog_option(btlog, trace)
    check_path_option(plots, "--plots", "a folder name")
    check_path_option(script, "--script")
    check_path_option(scenario, "--scenario")
    ros_tokens = _ros_args(ros_arg, backend)
    be = load_backend(backend)
    factory = backend_factory(be, make_factory(nodes, fmt))
    request = RunRequest(
        options=RunOptions(ticks=ticks, until_done=until_done, tick_mode=(tick_mode or TickMode.once).value),
        script=script,
        scenario=scenario,
        seed=seed if seed is not None else 0,
        plots=plots,
        allow_unknown=allow_unknown,
        ticks_given=ticks is not None,
        tick_mode_given=tick_mode is not None,
        extra={
            "seed_given": seed is not None,
            **({"period": period} if period is not None else {}),
            **({"ros_args": ros_tokens} if ros_tokens is not None else {}),
            **({"interfaces": [os.path.abspath(p) for p in interfaces]} if interfaces else {}),
        },
        factory=factory,
    )
    scripted = guarded(lambda: be.leaf_names(request), fmt)
    loaded, diags = load_for_run(file, scripted, allow_unknown, fmt, factory, interfaces or ())
    diags = [*diags, *guarded(lambda: backend_warnings(be, loaded, request), fmt)]  # a script's unknown leaf
    print_diagnostics(diags, fmt)
    if plots and not trace:  # the plots are drawn from the trace
        trace = os.path.join(plots, "trace.jsonl")
        try:
            os.makedirs(plots, exist_ok=True)
        except OSError as exc:
            fail([error("RUN003", f"cannot create the plots folder: {exc}", SourceSpan(plots, 1, 1))], fmt)
    if plots:  # never a FIFO, a device or an input (matplotlib would wait on a FIFO): refused before the run
        from costbt_dsl.plot.write import PLOT_NAMES

        read = _run_inputs(file, [script, scenario, *(nodes or ())], loaded)
        for name in PLOT_NAMES:
            check_output_file(os.path.join(plots, f"{name}.png"), read)
    mode = guarded(lambda: effective_tick_mode(be, request), fmt) if trace else ""  # checks the script/scenario
    with contextlib.ExitStack() as stack:
        inputs = _run_inputs(file, [script, scenario, *(nodes or ())], loaded)
        logger = open_btlog(stack, btlog, loaded, inputs, fmt) if btlog else None
        stream = open_trace_file(stack, trace, fmt, inputs, held=True) if trace else None
        writer = _starting_writer(stream, loaded.main_tree or "", backend, mode) if stream else None
        observer = combine(writer, logger)
        outcome = guarded(lambda: be.run(loaded, request, observer), fmt)
        if stream is not None:
            stream.begin()  # a run that never ticked still writes its trace
        if logger is not None:
            logger.begin(0.0)  # and its .btlog (the header alone)
    trace_failure = trace_write_failure(stream)
    if trace_failure is not None:
        print_diagnostics([trace_failure], fmt)
    btlog_failure = btlog_write_failure(logger)
    if btlog_failure is not None:
        print_diagnostics([btlog_failure], fmt)
        trace_failure = trace_failure or btlog_failure
    if plots and trace and trace_failure is None:
        from costbt_dsl.plot import write_plots

        written = guarded(lambda: write_plots(trace, plots, loaded.document), fmt)
        sys.stdout.write(f"plots: {', '.join(written)}\n")
    if outcome.interrupted is not None:
        if outcome.error is not None:  # a halt raised while stopping: say it, the signal decides the exit
            print_diagnostics([_raised(outcome, file)], fmt)
        interrupted_exit(outcome.interrupted, outcome.ticks)
    if outcome.error is not None:
        print_diagnostics([_raised(outcome, file)], fmt)
        sys.stdout.write(f"stopped: error at tick {outcome.ticks}; every running node was halted\n")
        raise typer.Exit(EXIT_RAISED)
    note = " (safety limit reached)" if outcome.truncated else ""
    sys.stdout.write(f"{status_name(outcome.status)} after {outcome.ticks} tick(s){note}\n")
    if trace_failure is not None:
        raise typer.Exit(EXIT_INVALID)
    raise typer.Exit(EXIT_FAILURE if outcome.status == FAILURE else EXIT_OK)


def _check_btlog_option(btlog: str | None, trace: str | None) -> None:
    """``--btlog`` names a ``.btlog`` file other than the trace (a usage error, exit 2, otherwise)."""
    check_path_option(btlog, "--btlog")
    if btlog is None:
        return
    if not btlog.endswith(".btlog"):
        usage_error(f"--btlog needs a file name ending in .btlog (Groot2 recognises the log by it), not '{btlog}'")
    if trace is not None and os.path.abspath(trace) == os.path.abspath(btlog):
        usage_error("--btlog and --trace name the same file; give each its own")


def _ros_args(tokens: list[str] | None, backend: str) -> list[str] | None:
    """The ``--ros-args`` tokens, checked (a usage error, exit 2, when they are wrong or the backend is not ros2)."""
    if tokens is None:
        return None
    tokens = [t for t in tokens if t]  # an empty --ros-args block gives one empty token
    if backend != "ros2":
        usage_error(f"--ros-args is for --backend ros2 (the {backend} backend takes no ROS arguments)")
    try:
        from costbt_backends.ros2.ros_args import RosArgsError, parse_ros_args
    except ModuleNotFoundError:  # pragma: no cover - the ros2 backend ships with costbt
        return tokens
    try:
        parse_ros_args(tokens)
    except RosArgsError as exc:
        usage_error(f"--ros-args: {exc}")
    return tokens


def _raised(outcome: RunOutcome, file: str) -> Diagnostic:
    """RUN001 for the node that raised, at its source (else the file's first line)."""
    assert outcome.error is not None
    node = outcome.error_node
    span = node.span if node is not None and node.span is not None else SourceSpan(file, 1, 1)
    who = f"node '{node.name}' ({node.id}) " if node is not None else ""
    return error("RUN001", f"{who}raised at tick {outcome.ticks}: {outcome.error.message}", span)


def _run_inputs(file: str, options: Collection[str | None], loaded: Loaded) -> list[str]:
    """Every file the run reads: the document (and its includes), the script, scenario and node files."""
    out = [file, *(o for o in options if o)]
    if loaded.document is not None:
        out.extend(d.path for d in loaded.document.all_documents())
    return out


def _starting_writer(stream: TraceFile, tree_name: str, backend: str, tick_mode: str) -> TraceWriter:
    """A trace writer whose held :class:`TraceFile` begins (is emptied and written) at the first root tick.

    The backend checks its script or scenario against the document before that tick: a refused
    run leaves an existing trace untouched.
    """
    from costbt_dsl.runtime.trace import TraceWriter

    class StartingTraceWriter(TraceWriter):
        def on_tick(self, tick: int, time: float) -> None:
            stream.begin()
            super().on_tick(tick, time)

    return StartingTraceWriter(cast("IO[str]", stream), tree_name, backend, tick_mode)
