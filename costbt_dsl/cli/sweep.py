"""``costbt sweep FILE --scenario SC --grid NAME=… [--rule R] [--seeds S] [--jobs N] -o DIR``: a weight grid search."""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from typing import TYPE_CHECKING, Annotated

import typer

from costbt_dsl.cli.common import (
    EXIT_INVALID,
    EXIT_USAGE,
    AllowUnknownOption,
    NodesOption,
    OutputFormat,
    check_path_option,
    document_inputs,
    fail,
    guarded,
    load_backend,
    load_for_run,
    make_factory,
    print_diagnostics,
)
from costbt_dsl.diagnostics import Diagnostic, DiagnosticError, SourceSpan, error, has_errors, warning
from costbt_dsl.runtime.runner import MAX_TICKS

if TYPE_CHECKING:
    from costbt_dsl.sweep.grid import GridAxis
    from costbt_dsl.sweep.runner import PointResult

CODES: dict[str, str] = {
    "SWEEP001": "a --grid value is malformed (syntax, a number, a negative weight, too many points)",
    "SWEEP002": "a --grid names no weight (eta, rho, xi, upsilon)",
    "SWEEP003": "a --rule names no rule of the weight schedule",
    "SWEEP004": "the document has no weight schedule to sweep",
    "SWEEP005": "--seeds is malformed",
    "SWEEP006": "a run of the sweep failed",
    "SWEEP007": "sweep.png is not written: no run has both a makespan and an ergonomic load (warning)",
    "SWEEP008": "the output folder or a file in it cannot be written",
}


def sweep(
    file: Annotated[str, typer.Argument(help="The document whose weights are swept.", metavar="FILE")],
    grid: Annotated[
        list[str],
        typer.Option("--grid", help="NAME=V1,V2,… or NAME=START:STOP:STEP for eta, rho, xi, upsilon (repeat)."),
    ],
    out: Annotated[str, typer.Option("-o", "--out", help="Folder for sweep.csv and sweep.png.")],
    scenario: Annotated[str | None, typer.Option("--scenario", help="sim scenario (YAML).")] = None,
    rule: Annotated[
        list[str] | None,
        typer.Option(
            "--rule",
            help="Override this rule's weights (repeat; 'default' for the default). Default: every conditional rule.",
        ),
    ] = None,
    seeds: Annotated[str, typer.Option("--seeds", help="Seeds per point: 0,1,2 or 0:9.")] = "0",
    jobs: Annotated[
        int | None, typer.Option("--jobs", "-j", min=1, help="Worker processes (default: the CPUs).")
    ] = None,
    backend: Annotated[str, typer.Option("--backend", help="The backend each run uses.")] = "sim",
    script: Annotated[str | None, typer.Option("--script", help="dry-run script (YAML), passed to each run.")] = None,
    ticks: Annotated[
        int | None,
        typer.Option(
            "--ticks", min=1, max=MAX_TICKS, help="Root tick calls per run (default: until done; at most 1,000,000)."
        ),
    ] = None,
    allow_unknown: AllowUnknownOption = False,
    nodes: NodesOption = None,
    fmt: Annotated[
        OutputFormat, typer.Option("--format", help="text, full or json (diagnostics).")
    ] = OutputFormat.text,
) -> None:
    """Run the document once per grid point (and seed) with the swept weights; write sweep.csv and sweep.png.

    Each run's makespan, the worker's ergonomic load (sum of the WISHA lifting indices of the tasks
    the worker did), robot and worker travel and idle time go into sweep.csv, one row per point in
    grid order whatever the completion order. Without --rule every conditional rule of the weight
    schedule gets the swept weights. Runs go to parallel processes; progress on stderr. Exit 0 ok,
    1 invalid document or a failed run, 2 a malformed --grid/--seeds or an unknown backend.

    Example:

        costbt sweep trees/paper/experiment.xml --scenario trees/paper/cooperative.scenario.yaml
        --grid "eta=0:1:0.25" --grid "xi=0,0.6" --seeds 0,1 -o out/sweep
    """
    from costbt_dsl.backend import RunRequest, backend_factory
    from costbt_dsl.runtime.runner import RunOptions
    from costbt_dsl.sweep.grid import expand, parse_grid, parse_seeds
    from costbt_dsl.sweep.overrides import resolve_rules
    from costbt_dsl.sweep.progress import Progress
    from costbt_dsl.sweep.runner import BackendOptions, default_jobs, run_sweep

    check_path_option(out, "-o/--out", "a folder name")
    check_path_option(scenario, "--scenario")
    check_path_option(script, "--script")
    try:
        axes = parse_grid(grid)
        seed_list = parse_seeds(seeds)
        points = expand(axes, seed_list)
    except DiagnosticError as exc:
        print_diagnostics(exc.diagnostics, fmt)
        raise typer.Exit(EXIT_USAGE) from None
    be = load_backend(backend)
    request = RunRequest(options=RunOptions(ticks=ticks), script=script, scenario=scenario, allow_unknown=allow_unknown)
    scripted = guarded(lambda: be.leaf_names(request), fmt)
    loaded, diags = load_for_run(file, scripted, allow_unknown, fmt, backend_factory(be, make_factory(nodes, fmt)))
    if loaded.document is None:
        fail(diags, fmt)
    document = loaded.document
    rules = guarded(lambda: resolve_rules(document, rule or []), fmt)
    packages = tuple(n if not os.path.exists(n) else os.path.abspath(n) for n in nodes or ())
    options = BackendOptions(os.path.abspath(file), backend, scenario, script, ticks, allow_unknown, packages)
    progress = Progress(len(points), sys.stderr)
    results = run_sweep(
        options, rules, points, jobs or default_jobs(), on_result=lambda r: progress.advance(r.error is not None)
    )
    problems = _run_failures(file, results)
    inputs = document_inputs(file, document, scenario, script, *(nodes or ()))
    written, csv_written = _write_outputs(file, out, axes, results, inputs)
    problems += written
    print_diagnostics(problems, fmt)
    if fmt is not OutputFormat.json:  # json: stdout holds only the diagnostics array
        sys.stdout.write(_summary(out, results, csv_written))
    if has_errors(problems):
        raise typer.Exit(EXIT_INVALID)


def _run_failures(file: str, results: Sequence[PointResult]) -> list[Diagnostic]:
    """One SWEEP006 error per distinct failure; points that failed alike share a line."""
    groups: dict[tuple[SourceSpan, str], list[PointResult]] = {}
    for r in results:
        if r.error is not None:
            groups.setdefault((r.error_span or SourceSpan(file, 1, 1), r.error), []).append(r)
    out: list[Diagnostic] = []
    for (span, message), runs in groups.items():
        if len(runs) == 1:
            which = f"point {runs[0].point.index} ({runs[0].point.label()})"
        else:
            shown = ", ".join(str(r.point.index) for r in runs[:5]) + (", …" if len(runs) > 5 else "")
            which = f"{len(runs)} points ({shown})"
        out.append(error("SWEEP006", f"{which}: {message}", span))
    return out


def _write_outputs(
    file: str, out: str, axes: Sequence[GridAxis], results: Sequence[PointResult], inputs: Sequence[str]
) -> tuple[list[Diagnostic], bool]:
    """Write sweep.csv and sweep.png into ``out``: the problems (SWEEP007 warning, SWEEP008/OUT00x errors),
    and whether sweep.csv was written.

    Each file must be a regular file and none of ``inputs`` (OUT002, OUT003: nothing written then).
    """
    from costbt_dsl.cli.output import OutputError, check_output, write_output
    from costbt_dsl.plot.style import plot_style, save_figure
    from costbt_dsl.sweep.output import csv_text, sweep_figure

    here = SourceSpan(file, 1, 1)
    target = os.path.join(out, "sweep.csv")
    csv_written = False
    try:
        os.makedirs(out, exist_ok=True)
        write_output(target, csv_text(axes, results).encode("utf-8"), inputs)
        csv_written = True
        target = os.path.join(out, "sweep.png")
        check_output(target, inputs)
        with plot_style():
            fig = sweep_figure(axes, results, os.path.basename(file))
            if fig is None:
                message = "sweep.png not written: no run has both a makespan and an ergonomic load"
                return [warning("SWEEP007", message, here)], csv_written
            save_figure(fig, os.path.join(out, "sweep.png"))
    except OutputError as exc:
        return [error(exc.code, exc.message, SourceSpan(target, 1, 1))], csv_written
    except OSError as exc:
        return [error("SWEEP008", f"cannot write into '{out}': {exc.strerror or exc}", here)], csv_written
    return [], csv_written


def _summary(out: str, results: Sequence[PointResult], csv_written: bool = True) -> str:
    """What the sweep found: how many runs, the Pareto front, where the files are (if written)."""
    from costbt_dsl.sweep.output import front_groups, group_label, pareto_front

    failed = sum(1 for r in results if r.error is not None)
    where = f"; wrote {os.path.join(out, 'sweep.csv')}" if csv_written else ""
    lines = [f"{len(results)} run(s), {failed} failed{where}"]
    front = pareto_front(results)
    if front:
        lines.append("Pareto front (makespan s, ergonomic load):")
        lines += [
            f"  {g[0].makespan or 0.0:.2f}  {g[0].ergonomic_load or 0.0:.3f}  {group_label(g)}"
            for g in front_groups(front)
        ]
    return "\n".join(lines) + "\n"
