#!/usr/bin/env python3
"""Print a costbt trace (JSONL) as a timeline: who claimed, started, finished or abandoned which task,
when the weights switched, and every change of the robot's plan.

    python examples/summarize_trace.py out/cooperative.jsonl
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def summarize(path: Path) -> list[str]:
    """The timeline lines of one trace."""
    lines: list[str] = []
    weights = None
    for raw in path.read_text(encoding="utf-8").splitlines():
        e = json.loads(raw)
        kind = e["event"]
        if kind == "costs" and e["weights"] != weights:
            weights = e["weights"]
            w = ", ".join(f"{k}={v:g}" for k, v in weights.items())
            lines.append(f"{e['time']:7.1f} s  weights {w}")
        elif kind == "plan":
            lines.append(f"{e['time']:7.1f} s  plan    {' -> '.join(e['order']) or '(empty)'}")
        elif kind == "task":
            lines.append(f"{e['time']:7.1f} s  {e['agent']:<7} {e['phase']:<8} {e['task']}")
        elif kind == "end":
            lines.append(f"end: {e['status']} after {e['ticks']} ticks")
    return lines


def main(argv: list[str]) -> int:
    """Summarize every trace named on the command line."""
    if not argv:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    for name in argv:
        print(f"== {name}")
        print("\n".join(summarize(Path(name))))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
