#!/usr/bin/env python3
"""The sim backend's speed: simulated seconds per wall second on the paper's cell (``make bench``).

Runs the paper's cooperative experiment (``trees/paper/experiment.xml`` with
``trees/paper/cooperative.scenario.yaml``: four tasks, a worker who walks in and takes two of
them) to the end, several times, with no trace (as ``costbt sweep`` runs it) and with a JSONL
trace written to memory, and prints the simulated seconds per wall second of each and the ratio
to the goal of 1,000×. Building the tree and the cell is timed separately (it is paid once per
run), and so is the share of each tick spent in the cost model (the engine's ``pre_tick`` hook,
which evaluates C_i for every task). ``--json PATH`` also writes the records. Never asserts a time.
"""

from __future__ import annotations

import argparse
import io
import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "backends"))

from costbt_backends.sim.backend import build_sim  # noqa: E402
from costbt_backends.sim.leaves import LEAVES  # noqa: E402
from costbt_backends.sim.scenario import load_scenario  # noqa: E402
from costbt_dsl.loader import load  # noqa: E402
from costbt_dsl.runtime.node import Observer  # noqa: E402
from costbt_dsl.runtime.runner import RunOptions, run  # noqa: E402
from costbt_dsl.runtime.trace import TraceWriter  # noqa: E402

TREE = ROOT / "trees" / "paper" / "experiment.xml"
SCENARIO = ROOT / "trees" / "paper" / "cooperative.scenario.yaml"
#: The issue's goal: simulated seconds per wall second.
GOAL = 1000.0


def one_run(traced: bool) -> tuple[float, float, float, int, float]:
    """Build and run once; returns (build s, run s, simulated s, ticks, seconds in the cost model)."""
    t0 = time.perf_counter()
    loaded = load(str(TREE), allow_unknown=True, known_leaves=set(LEAVES), warn_unknown=False)
    scenario = load_scenario(str(SCENARIO))
    writer = TraceWriter(io.StringIO(), "Boxing", "sim", "once") if traced else None
    observers: list[Observer] = [writer] if writer is not None else []  # type: ignore[list-item]
    program = build_sim(loaded, scenario, 0, observers)
    options = RunOptions(ticks=program.ticks(), until_done=True, tick_mode="once", period=scenario.period)
    in_costs = [0.0]
    hooks = list(program.tree.pre_tick)

    def timed_costs() -> None:
        start = time.perf_counter()
        for hook in hooks:
            hook()
        in_costs[0] += time.perf_counter() - start

    program.tree.pre_tick[:] = [timed_costs]
    t1 = time.perf_counter()
    outcome = run(program.tree, options, writer, before_tick=lambda _k: program.sync())
    t2 = time.perf_counter()
    if outcome.error is not None or outcome.status != 2:
        raise SystemExit(f"the benchmark run did not succeed: {outcome}")
    return t1 - t0, t2 - t1, program.cell.time, outcome.ticks, in_costs[0]


def main() -> int:
    """Time the runs and print the figures."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=7, help="runs per variant (the median is reported)")
    ap.add_argument("--json", type=Path, help="also write the records here")
    args = ap.parse_args()
    records = []
    print(f"sim: {TREE.relative_to(ROOT)} + {SCENARIO.relative_to(ROOT)}")
    header = ("variant", "ticks", "sim s", "build ms", "run ms", "µs/tick", "cost model", "sim s/wall s", "vs goal")
    widths = (-10, 6, 7, 9, 8, 8, 10, 13, 8)
    print(" ".join(f"{h:<{-w}}" if w < 0 else f"{h:>{w}}" for h, w in zip(header, widths, strict=True)))
    for traced in (False, True):
        one_run(traced)  # warm-up
        runs = [one_run(traced) for _ in range(args.repeat)]
        build = statistics.median(r[0] for r in runs)
        wall = statistics.median(r[1] for r in runs)
        sim_s, ticks = runs[0][2], runs[0][3]
        costs = statistics.median(r[4] for r in runs)
        rate = sim_s / wall
        name = "trace" if traced else "no trace"
        print(
            f"{name:<10} {ticks:>6} {sim_s:>7.1f} {build * 1e3:>9.1f} {wall * 1e3:>8.1f} "
            f"{wall / ticks * 1e6:>8.1f} {costs / wall:>9.0%} {rate:>12.0f}× {rate / GOAL:>7.1f}×"
        )
        records.append(
            {
                "variant": name,
                "ticks": ticks,
                "simulated_s": sim_s,
                "build_s": build,
                "run_s": wall,
                "sim_s_per_wall_s": rate,
                "ratio_to_goal": rate / GOAL,
                "cost_model_share": costs / wall,
            }
        )
    print(f"goal: {GOAL:.0f} simulated seconds per wall second (vs goal > 1 meets it)")
    if args.json:
        args.json.write_text(json.dumps(records, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
