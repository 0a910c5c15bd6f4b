#!/usr/bin/env python3
"""Sweep throughput: sim runs per second on 1 vs 2 processes (``make bench``; standalone too).

The paper's cooperative experiment (``trees/paper/experiment.xml`` with
``trees/paper/cooperative.scenario.yaml``) swept over a small grid (η × ξ, 12 points by default)
through :func:`costbt_dsl.sweep.runner.run_sweep`, exactly what ``costbt sweep`` runs: each point is
loaded, run on the ``sim`` backend with its trace in memory, and measured. Each job count is timed
``--repeat`` times (best kept) after one warm-up sweep; the 2-process figure includes starting
the pool. Both job counts must give the same results (checked). Prints runs/s, the speed-up and
the CPUs available (a speed-up needs 2 free cores). ``--json PATH`` writes the records. Never
asserts a time. Without the sim backend it says so and exits 0.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from costbt_dsl.backend import BackendNotFound, RunRequest, load  # noqa: E402
from costbt_dsl.loader import load as load_document  # noqa: E402
from costbt_dsl.runtime.runner import RunOptions  # noqa: E402
from costbt_dsl.sweep.grid import expand, parse_grid, parse_seeds  # noqa: E402
from costbt_dsl.sweep.overrides import resolve_rules  # noqa: E402
from costbt_dsl.sweep.runner import BackendOptions, PointResult, default_jobs, run_sweep  # noqa: E402

TREE = ROOT / "trees" / "paper" / "experiment.xml"
SCENARIO = ROOT / "trees" / "paper" / "cooperative.scenario.yaml"


def sim_missing() -> str | None:
    """Why the sim backend cannot run here, or None."""
    try:
        backend = load("sim")
    except BackendNotFound as exc:
        return str(exc)
    return backend.check()


def time_sweep(
    options: BackendOptions, rules: tuple[int, ...], grid: list[str], jobs: int, repeat: int
) -> tuple[float, list[PointResult]]:
    """Best wall time of ``repeat`` sweeps with ``jobs`` processes, and the results."""
    points = expand(parse_grid(grid), parse_seeds("0"))
    best = float("inf")
    results: list[PointResult] = []
    for _ in range(repeat):
        start = time.perf_counter()
        results = run_sweep(options, rules, points, jobs)
        best = min(best, time.perf_counter() - start)
    return best, results


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; 0 unless the sweep itself fails."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--grid", action="append", help="a --grid of costbt sweep (default: eta=0:1:1/3, xi=0,0.3,0.6)")
    parser.add_argument("--repeat", type=int, default=3, help="timed sweeps per job count (best kept)")
    parser.add_argument("--json", type=Path, help="also write the records to this file")
    args = parser.parse_args(argv)
    reason = sim_missing()
    if reason is not None:
        print(f"bench_sweep: skipped, the sim backend is not available: {reason}")
        return 0
    grid = args.grid or ["eta=0,0.333333,0.666667,1", "xi=0,0.3,0.6"]
    leaves = load("sim").leaf_names(RunRequest(options=RunOptions(), scenario=str(SCENARIO)))
    loaded = load_document(str(TREE), allow_unknown=True, known_leaves=leaves, warn_unknown=False)
    document = loaded.document
    if document is None:
        print(f"bench_sweep: {TREE} does not load")
        return 1
    rules = resolve_rules(document, [])
    options = BackendOptions(str(TREE), "sim", str(SCENARIO))
    n_points = len(expand(parse_grid(grid), (0,)))
    run_sweep(options, rules, expand(parse_grid(grid), (0,))[:2], 1)  # warm-up: imports, caches
    records = []
    reference: list[PointResult] | None = None
    for jobs in (1, 2):
        seconds, results = time_sweep(options, rules, grid, jobs, args.repeat)
        failed = [r for r in results if r.error is not None]
        if failed:
            print(f"bench_sweep: point {failed[0].point.index} failed: {failed[0].error}")
            return 1
        if reference is not None and results != reference:
            print("bench_sweep: 1 and 2 processes gave different results")
            return 1
        reference = results
        records.append({"jobs": jobs, "points": n_points, "seconds": seconds, "runs_per_second": n_points / seconds})
    sim_seconds = sum(r.makespan or 0.0 for r in reference or [])
    print(f"sweep throughput, cooperative experiment on sim, {n_points} points, best of {args.repeat}")
    print(f"CPUs available to this process: {default_jobs()}")
    print(f"{'jobs':>4}  {'seconds':>8}  {'runs/s':>7}")
    for rec in records:
        print(f"{rec['jobs']:>4}  {rec['seconds']:>8.3f}  {rec['runs_per_second']:>7.2f}")
    speedup = records[1]["runs_per_second"] / records[0]["runs_per_second"]
    print(f"speed-up 2 vs 1 process: {speedup:.2f}x (simulated {sim_seconds:.0f} s of work per sweep)")
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"records": records, "speedup": speedup}, indent=2) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
