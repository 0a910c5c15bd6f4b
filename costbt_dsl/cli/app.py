"""The ``costbt`` command: a thin adapter over the library, one module per command."""

from __future__ import annotations

import typer

from costbt_dsl.cli.backends import backends
from costbt_dsl.cli.common import interruptible
from costbt_dsl.cli.compile import compile_cmd
from costbt_dsl.cli.convert import convert
from costbt_dsl.cli.diagram import diagram
from costbt_dsl.cli.main import main
from costbt_dsl.cli.nodes import nodes
from costbt_dsl.cli.plot import plot
from costbt_dsl.cli.ros2 import ros2_app
from costbt_dsl.cli.run import run
from costbt_dsl.cli.schema import schema
from costbt_dsl.cli.serve import serve
from costbt_dsl.cli.sweep import sweep
from costbt_dsl.cli.trace import trace_app
from costbt_dsl.cli.validate import validate

app = typer.Typer(
    name="costbt",
    help="Compile and run human-aware, cost-based behavior trees (BehaviorTree.CPP v4 XML).",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)
app.command("validate")(interruptible(validate))
app.command("run")(interruptible(run))
app.command("compile")(interruptible(compile_cmd))
app.command("diagram")(interruptible(diagram))
app.command("convert")(interruptible(convert))
app.command("nodes")(interruptible(nodes))
app.command("backends")(interruptible(backends))
app.command("schema")(interruptible(schema))
app.command("serve")(interruptible(serve))
app.command("plot")(interruptible(plot))
app.command("sweep")(interruptible(sweep))
app.add_typer(ros2_app, name="ros2")
app.add_typer(trace_app, name="trace")

__all__ = ["app", "main"]
