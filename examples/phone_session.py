#!/usr/bin/env python3
"""Drive the cooperative experiment step by step, as the worker's web page does (``costbt serve``).

The scenario's own worker script is replaced by a "phone" thread: it says the worker entered the
cell and, a little later, that they take the rotor, then gear1 once the rotor is boxed. The robot
adapts on the next tick. Prints a snapshot whenever the robot's task or plan changes.

    .venv/bin/python examples/phone_session.py
"""

from __future__ import annotations

import threading
from pathlib import Path

from costbt_backends.sim.session import SimSession

ROOT = Path(__file__).resolve().parent.parent


def main() -> int:
    """Run the session to the end."""
    session = SimSession.open(
        str(ROOT / "trees" / "paper" / "experiment.xml"),
        str(ROOT / "examples" / "phone.scenario.yaml"),
    )
    said: set[str] = set()
    last = None
    while not session.finished:
        session.step()
        snap = session.snapshot()
        # the "phone": another thread, as the web server's request handler would be
        phone = None
        if snap.time >= 8.0 and "enter" not in said:
            said.add("enter")
            phone = threading.Thread(target=session.set_present, args=("worker", True))
        elif snap.time >= 9.0 and "rotor" not in said:
            said.add("rotor")
            phone = threading.Thread(target=session.claim, args=("worker", "rotor"))
        elif "rotor" in snap.done and "gear1" not in said:
            said.add("gear1")
            phone = threading.Thread(target=session.claim, args=("worker", "gear1"))
        if phone is not None:
            phone.start()
            phone.join()
        state = (snap.robot_task, snap.plan)
        if state != last:
            last = state
            print(
                f"{snap.time:6.1f} s  robot: {snap.robot_task or '-':<7} plan: {' -> '.join(snap.plan) or '-'}"
                f"  claims: {snap.claims}"
            )
    snap = session.snapshot()
    print(f"{snap.status} at {snap.time:.1f} s; done in order: {', '.join(snap.done)}")
    return 0 if snap.status == "SUCCESS" else 1


if __name__ == "__main__":
    raise SystemExit(main())
