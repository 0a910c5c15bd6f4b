"""The ``costbt`` command: a thin adapter over the library, one module per command."""

from __future__ import annotations

import os
import sys

import typer

from costbt_dsl.cli.backends import backends
from costbt_dsl.cli.compile import compile_cmd
from costbt_dsl.cli.convert import convert
from costbt_dsl.cli.diagram import diagram
from costbt_dsl.cli.nodes import nodes
from costbt_dsl.cli.plot import plot
from costbt_dsl.cli.run import run
from costbt_dsl.cli.schema import schema
from costbt_dsl.cli.serve import serve
from costbt_dsl.cli.sweep import sweep
from costbt_dsl.cli.validate import validate

app = typer.Typer(
    name="costbt",
    help="Compile and run human-aware, cost-based behavior trees (BehaviorTree.CPP v4 XML).",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)
app.command("validate")(validate)
app.command("run")(run)
app.command("compile")(compile_cmd)
app.command("diagram")(diagram)
app.command("convert")(convert)
app.command("nodes")(nodes)
app.command("backends")(backends)
app.command("schema")(schema)
app.command("serve")(serve)
app.command("plot")(plot)
app.command("sweep")(sweep)


def main() -> None:
    """Console-script entry point. An unexpected internal error prints one line, never a traceback."""
    try:
        app()
    except KeyboardInterrupt:
        sys.stderr.write("interrupted\n")
        sys.exit(130)
    except Exception as exc:  # a bug in costbt, not the user's mistake: one line, traceback on request
        if os.environ.get("COSTBT_DEBUG"):
            raise
        sys.stderr.write(f"costbt: internal error: {type(exc).__name__}: {exc} (set COSTBT_DEBUG=1 for details)\n")
        sys.exit(70)
