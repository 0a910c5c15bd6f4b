"""The ``costbt`` console script: imports the commands inside its guard, so even a Ctrl-C while they load
ends with one line and exit 130 (143 for SIGTERM), and an internal error with one line and exit 70, never
a traceback.

ROS arguments are taken as ROS users type them: everything after ``--ros-args`` up to an optional
``--`` (several blocks may be given) is handed to the command as hidden ``--ros-arg=TOKEN`` options
(:func:`ros_args_as_options`), which ``costbt run`` passes to the backend (``extra["ros_args"]``)."""

from __future__ import annotations

import os
import sys

from costbt_dsl.runtime.interrupt import SignalGate, exit_code, signal_name, signum_of, stop_signals

#: Opens a block of ROS arguments; ``--`` may close it.
ROS_ARGS = "--ros-args"
#: The hidden option each ROS argument becomes (``--ros-arg=-r``, ``--ros-arg=__ns:=/robot1``).
ROS_ARG_OPTION = "--ros-arg"


def ros_args_as_options(argv: list[str]) -> list[str]:
    """``argv`` with its ``--ros-args … [--]`` blocks replaced by one ``--ros-arg=TOKEN`` per token.

    The options take the place of the first block, so they stay before any later ``--`` of the
    command itself. ``argv`` without ``--ros-args`` is returned as it is.
    """
    if ROS_ARGS not in argv:
        return argv
    rest: list[str] = []
    tokens: list[str] = []
    at: int | None = None
    inside = False
    for token in argv:
        if token == ROS_ARGS:
            inside = True
            at = len(rest) if at is None else at
        elif inside and token == "--":
            inside = False
        elif inside:
            tokens.append(token)
        else:
            rest.append(token)
    assert at is not None
    # an empty block still says "ROS arguments were given" (an empty value)
    options = [f"{ROS_ARG_OPTION}={t}" for t in tokens] or [f"{ROS_ARG_OPTION}="]
    return [*rest[:at], *options, *rest[at:]]


def main() -> None:
    """Console-script entry point (see the module docstring)."""
    with stop_signals() as gate:
        try:
            from costbt_dsl.cli.app import app

            app(args=ros_args_as_options(sys.argv[1:]))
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
