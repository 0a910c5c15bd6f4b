"""The ``costbt`` console script: imports the commands inside its guard, so even a Ctrl-C while they load
ends with one line and exit 130 (143 for SIGTERM), and an internal error with one line and exit 70, never
a traceback."""

from __future__ import annotations

import os
import sys

from costbt_dsl.runtime.interrupt import SignalGate, exit_code, signal_name, signum_of, stop_signals


def main() -> None:
    """Console-script entry point (see the module docstring)."""
    with stop_signals() as gate:
        try:
            from costbt_dsl.cli.app import app

            app()
        except KeyboardInterrupt as exc:  # before typer runs the command (a command handles its own)
            _stopped(gate, signum_of(exc))
        except SystemExit as exc:
            if gate is not None and gate.fired is not None and exc.code == 130 and not gate.reported:
                _stopped(gate, gate.fired)  # typer turned a stop signal into a silent 130 (143 for SIGTERM)
            raise
        except Exception as exc:  # a bug in costbt, not the user's mistake: one line, traceback on request
            if os.environ.get("COSTBT_DEBUG"):
                raise
            sys.stderr.write(f"costbt: internal error: {type(exc).__name__}: {exc} (set COSTBT_DEBUG=1 for details)\n")
            sys.exit(70)


def _stopped(gate: SignalGate | None, signum: int) -> None:
    """Exit 128+N for the stop signal ``signum``, with one line on stderr unless a command said it already."""
    if gate is None or not gate.reported:
        sys.stderr.write(f"costbt: interrupted by {signal_name(signum)}\n")
    sys.exit(exit_code(signum))
