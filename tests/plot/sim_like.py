"""Hand-built traces with ``task`` and ``agent`` events, valid per SPEC.md §7 and the sim backend's contract.

:func:`cooperative_trace` tells the paper's cooperative experiment (Fig. 12) with round numbers
that the tests can check by hand, ticking once a second:

* the robot starts at (0.5, 1.2, 0), walks 1 m/s to gear2 at (0, 1.4) … the exact path is the list
  ``ROBOT_WAYPOINTS`` below; it picks gear2 at t=2, places it in the box (1, 0) at t=4 (done);
* the worker is detected at t=5 at (-1, 1); the robot starts the stator at t=5 (abandoned at t=8
  when the worker claims it, then re-started at t=20 and done at t=30);
* the worker claims the rotor at t=6, starts it at 6, done at 12; claims gear1 at 13, done at 18;
* the worker claims the stator at t=8 but abandons it at t=9.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
EXPERIMENT = REPO / "trees" / "paper" / "experiment.xml"
EXPERIMENT_SCRIPT = REPO / "trees" / "paper" / "experiment.script.yaml"
#: The ``write_trace`` fixture: text → the path of a new trace file.
WriteTrace = Callable[[str], str]

# (time, position, carrying) the robot reaches; it moves linearly between consecutive waypoints.
ROBOT_WAYPOINTS: list[tuple[float, tuple[float, float, float], str | None]] = [
    (0.0, (0.5, 1.2, 0.0), None),
    (2.0, (0.0, 1.4, 0.0), "gear2"),
    (4.0, (1.0, 0.0, 0.0), None),
    (8.0, (2.0, 1.6, 0.0), None),
    (20.0, (2.0, 1.6, 0.0), "stator"),
    (30.0, (1.0, 0.0, 0.0), None),
]
WORKER_WAYPOINTS: list[tuple[float, tuple[float, float, float], str | None]] = [
    (0.0, (-1.0, 1.0, 0.0), None),
    (5.0, (-1.0, 1.0, 0.0), None),
    (8.0, (0.0, 0.9, 0.0), "rotor"),
    (12.0, (1.0, 0.0, 0.0), None),
    (15.0, (2.0, 1.0, 0.0), "gear1"),
    (18.0, (1.0, 0.0, 0.0), None),
]
TASK_EVENTS: list[tuple[float, str, str, str]] = [
    (1.0, "gear2", "robot", "start"),
    (4.0, "gear2", "robot", "done"),
    (5.0, "stator", "robot", "start"),
    (6.0, "rotor", "human", "claim"),
    (6.0, "rotor", "human", "start"),
    (8.0, "stator", "robot", "abandon"),
    (8.0, "stator", "human", "claim"),
    (9.0, "stator", "human", "abandon"),
    (12.0, "rotor", "human", "done"),
    (13.0, "gear1", "human", "claim"),
    (13.0, "gear1", "human", "start"),
    (18.0, "gear1", "human", "done"),
    (20.0, "stator", "robot", "start"),
    (30.0, "stator", "robot", "done"),
]
TASKS = ("gear1", "gear2", "rotor", "stator")
DETECTED_AT = 5.0
END = 30.0


def _at(
    waypoints: list[tuple[float, tuple[float, float, float], str | None]], t: float
) -> tuple[list[float], str | None]:
    """Position (rounded to 1 mm) and carried task at ``t``: linear between waypoints, carrying set at each."""
    for (t0, p0, c0), (t1, p1, _) in zip(waypoints, waypoints[1:], strict=False):
        if t0 <= t < t1:
            f = (t - t0) / (t1 - t0)
            return [round(a + f * (b - a), 3) for a, b in zip(p0, p1, strict=True)], c0
    last = waypoints[-1]
    return [round(v, 3) for v in last[1]], last[2]


def cooperative_lines(with_costs: bool = True) -> Iterator[str]:
    """The trace's JSON lines (see the module docstring)."""
    dump = json.dumps
    yield dump({"event": "start", "version": 1, "tree": "Boxing", "backend": "sim", "tick_mode": "once"})
    last: dict[str, tuple[list[float], str | None]] = {}
    done: list[str] = []
    claims: dict[str, str] = {}
    for tick in range(1, int(END) + 2):
        time = float(tick - 1)
        yield dump({"event": "tick", "tick": tick, "time": time})
        present = time >= DETECTED_AT
        remaining = [t for t in TASKS if t not in done]
        if with_costs and remaining:
            weights = (
                {"eta": 0.51, "rho": 0.49, "xi": 0.6, "upsilon": 0.0}
                if present
                else {
                    "eta": 0.0,
                    "rho": 1.0,
                    "xi": 0.0,
                    "upsilon": 0.0,
                }
            )
            terms = {
                term: {t: round(0.2 + 0.2 * i + 0.01 * k * time / END, 6) for i, t in enumerate(remaining)}
                for k, term in enumerate(("H", "R", "E", "T"))
            }
            costs = {
                t: sum(
                    weights[w] * terms[term][t] for w, term in zip(("eta", "rho", "xi", "upsilon"), "HRET", strict=True)
                )
                for t in remaining
            }
            yield dump(
                {"event": "costs", "tick": tick, "time": time, "weights": weights, "costs": costs, "terms": terms}
            )
        for t_event, task, agent, phase in TASK_EVENTS:
            if t_event == time:
                yield dump({"event": "task", "tick": tick, "time": time, "task": task, "agent": agent, "phase": phase})
                if phase == "claim":
                    claims[task] = agent
                elif phase in ("done", "abandon"):
                    claims.pop(task, None)
                    if phase == "done":
                        done.append(task)
        for agent, waypoints in (("robot", ROBOT_WAYPOINTS), ("human", WORKER_WAYPOINTS)):
            state = _at(waypoints, time)
            if last.get(agent) != state:
                last[agent] = state
                yield dump(
                    {
                        "event": "agent",
                        "tick": tick,
                        "time": time,
                        "agent": agent,
                        "position": state[0],
                        "carrying": state[1],
                    }
                )
        robot, human = last["robot"], last["human"]
        values = {
            "robot_position": robot[0],
            "human_present": present,
            "human_position": human[0],
            "task_claims": dict(claims),
            "tasks_done": list(done),
        }
        yield dump({"event": "blackboard", "tick": tick, "time": time, "values": values})
    yield dump({"event": "end", "ticks": int(END) + 1, "status": "SUCCESS"})


def cooperative_trace(with_costs: bool = True) -> str:
    """The whole trace as text."""
    return "\n".join(cooperative_lines(with_costs)) + "\n"
