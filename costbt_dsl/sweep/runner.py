"""Running a sweep: each grid point is one backend run (the ``sim`` backend by default) in a worker process.

A point travels to its process as a small picklable :class:`PointJob` (the file's path, the backend
options, the rules and weights to override, the seed); the process loads the document itself,
overrides the weights (:mod:`costbt_dsl.sweep.overrides`), runs it with the trace written to an
in-memory buffer, parses that trace and computes the run's metrics (:mod:`costbt_dsl.sweep.metrics`).
It sends back a flat :class:`PointResult`. Results are sorted by point index, so the output does not
depend on which process finished first. Processes are forked where the platform can (they inherit the
imported modules, so they start fast), spawned elsewhere; ``jobs=1`` runs in this process.
"""

from __future__ import annotations

import dataclasses
import io
import multiprocessing
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Any

from costbt_dsl.diagnostics import Diagnostic, DiagnosticError, SourceSpan
from costbt_dsl.runtime.interrupt import Interrupted
from costbt_dsl.sweep.grid import SweepPoint

__all__ = ["BackendOptions", "PointJob", "PointResult", "default_jobs", "run_point", "run_sweep"]


@dataclass(frozen=True, slots=True)
class BackendOptions:
    """How every point runs: the document, the backend and its inputs."""

    file: str
    backend: str = "sim"
    scenario: str | None = None
    script: str | None = None
    ticks: int | None = None
    allow_unknown: bool = False
    #: Node packages (``--nodes``) every run loads, beside the installed ones.
    nodes: tuple[str, ...] = ()


def _user_nodes(nodes: tuple[str, ...]) -> Any:
    """A factory with the installed node packages and ``nodes`` (each worker process loads them once).

    Raises:
        DiagnosticError: a package fails to load (the command checked them before starting).
    """
    from costbt_dsl.api.factory import Factory

    key = nodes
    cached = _FACTORIES.get(key)
    if cached is None:
        cached = Factory()
        if os.environ.get("COSTBT_AUTOLOAD_NODES", "1") != "0":
            cached.load_installed()
        for source in nodes:
            cached.load_nodes(source)
        _FACTORIES[key] = cached
    return cached


#: Per process: the user's node factory of each package list (a worker runs many points).
_FACTORIES: dict[tuple[str, ...], Any] = {}


@dataclass(frozen=True, slots=True)
class PointJob:
    """One point's run: the options, the rule indices to override, the point."""

    options: BackendOptions
    rules: tuple[int, ...]
    point: SweepPoint


@dataclass(frozen=True, slots=True)
class PointResult:
    """One point's outcome; ``error`` set (and the figures None) when the run could not finish.

    ``replans`` counts the changes of a cost-ordered node's plan after its first one; ``error_span``
    is where the node that raised is written, when one did.
    """

    point: SweepPoint
    status: str
    ticks: int
    makespan: float | None = None
    ergonomic_load: float | None = None
    robot_travel: float | None = None
    worker_travel: float | None = None
    robot_idle: float | None = None
    worker_idle: float | None = None
    robot_tasks: tuple[str, ...] = ()
    worker_tasks: tuple[str, ...] = ()
    replans: int | None = None
    error: str | None = None
    error_span: SourceSpan | None = None


def default_jobs() -> int:
    """The CPUs this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def _failed(point: SweepPoint, problem: Diagnostic) -> PointResult:
    """A point whose run was refused: the first diagnostic's code and message, at its place."""
    return PointResult(point, "error", 0, error=f"{problem.code}: {problem.message}", error_span=problem.span)


def run_point(job: PointJob) -> PointResult:
    """Run one point (in a worker process or here) and measure it; never raises for a failed run."""
    from costbt_dsl.backend import BackendNotFound, RunRequest, backend_factory, load
    from costbt_dsl.diagnostics import has_errors, sort_key
    from costbt_dsl.loader import load as load_document
    from costbt_dsl.plot.trace_model import parse_trace
    from costbt_dsl.runtime.runner import RunOptions
    from costbt_dsl.runtime.status import status_name
    from costbt_dsl.runtime.trace import TraceWriter
    from costbt_dsl.sweep.metrics import run_metrics
    from costbt_dsl.sweep.overrides import override_weights

    opts = job.options
    point = job.point
    try:
        backend = load(opts.backend)
    except BackendNotFound as exc:
        return PointResult(point, "error", 0, error=str(exc))
    request = RunRequest(
        options=RunOptions(ticks=opts.ticks, tick_mode="once"),
        script=opts.script,
        scenario=opts.scenario,
        seed=point.seed,
        allow_unknown=opts.allow_unknown,
        ticks_given=opts.ticks is not None,
    )
    try:
        scripted = backend.leaf_names(request)
        factory = backend_factory(backend, _user_nodes(opts.nodes))
        request = dataclasses.replace(request, factory=factory)
        loaded = load_document(
            opts.file,
            allow_unknown=bool(scripted) or opts.allow_unknown,
            known_leaves=scripted,
            warn_unknown=opts.allow_unknown,
            catalogue=factory.catalogue,
        )
        if has_errors(loaded.diagnostics) or loaded.document is None:
            return _failed(point, min((d for d in loaded.diagnostics if d.is_error), key=sort_key))
        document = override_weights(loaded.document, job.rules, point.weights)
        loaded = dataclasses.replace(loaded, document=document)
        buffer = io.StringIO()
        writer = TraceWriter(buffer, loaded.main_tree or "", opts.backend, request.options.tick_mode)
        outcome = backend.run(loaded, request, writer)
        writer.flush()
    except DiagnosticError as exc:
        if not exc.diagnostics:
            return PointResult(point, "error", 0, error=str(exc))
        return _failed(point, exc.diagnostics[0])
    if outcome.interrupted is not None:  # Ctrl-C or SIGTERM reached this point's run: the sweep stops
        raise Interrupted(outcome.interrupted)
    if outcome.error is not None:
        node = outcome.error_node
        return PointResult(
            point,
            "error",
            outcome.ticks,
            error=f"a node raised at tick {outcome.ticks}: {outcome.error.message}",
            error_span=node.span if node is not None else None,
        )
    trace = parse_trace(buffer.getvalue().splitlines(), f"<trace of point {point.index}>")
    m = run_metrics(trace, document.task_list())
    return PointResult(
        point,
        status_name(outcome.status),
        outcome.ticks,
        m.makespan,
        m.ergonomic_load,
        m.robot_travel,
        m.worker_travel,
        m.robot_idle,
        m.worker_idle,
        m.robot_tasks,
        m.worker_tasks,
        max(0, len(trace.plans) - 1),
    )


def _context() -> multiprocessing.context.BaseContext:
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("fork" if "fork" in methods else "spawn")


def run_sweep(
    options: BackendOptions,
    rules: Sequence[int],
    points: Sequence[SweepPoint],
    jobs: int = 1,
    on_result: Callable[[PointResult], None] | None = None,
) -> list[PointResult]:
    """Run every point, ``jobs`` at a time; the results in point order.

    Args:
        options: the document and backend.
        rules: the rule indices to override (:func:`costbt_dsl.sweep.overrides.resolve_rules`).
        points: the grid (:func:`costbt_dsl.sweep.grid.expand`).
        jobs: worker processes; 1 runs here, one point after the other.
        on_result: called (in this process) as each point finishes, in completion order: a progress bar.
    """
    work = [PointJob(options, tuple(rules), p) for p in points]
    results: list[PointResult] = []
    if jobs <= 1 or len(work) <= 1:
        for job in work:
            result = run_point(job)
            results.append(result)
            if on_result is not None:
                on_result(result)
    else:
        with ProcessPoolExecutor(max_workers=min(jobs, len(work)), mp_context=_context()) as pool:
            futures = [pool.submit(run_point, job) for job in work]
            try:
                for future in as_completed(futures):
                    result = future.result()
                    results.append(result)
                    if on_result is not None:
                        on_result(result)
            except KeyboardInterrupt:  # stop now: the points not started are dropped, not waited for
                pool.shutdown(wait=True, cancel_futures=True)
                raise
    results.sort(key=lambda r: r.point.index)
    return results
