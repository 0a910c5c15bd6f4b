"""Fixtures of the plot tests: hand-built traces written to files, and a local ``costbt plot`` app."""

from __future__ import annotations

from pathlib import Path

import pytest
import typer
from sim_like import EXPERIMENT, EXPERIMENT_SCRIPT, WriteTrace, cooperative_trace

from costbt_dsl.cli.plot import plot


@pytest.fixture
def write_trace(tmp_path: Path) -> WriteTrace:
    """``write_trace(text)`` → the path of a new trace file holding ``text``."""
    counter = iter(range(1_000_000))

    def write(text: str) -> str:
        path = tmp_path / f"trace{next(counter)}.jsonl"
        path.write_text(text, encoding="utf-8")
        return str(path)

    return write


@pytest.fixture
def coop_trace(write_trace: WriteTrace) -> str:
    """The path of the hand-built cooperative trace (see ``sim_like``)."""
    return write_trace(cooperative_trace())


@pytest.fixture(scope="session")
def dry_run_trace(tmp_path_factory: pytest.TempPathFactory) -> str:
    """A real trace: the paper's experiment tree run on the dry-run backend (costs, plan, blackboard events)."""
    from typer.testing import CliRunner

    from costbt_dsl.cli.run import run

    app = typer.Typer(add_completion=False)
    app.command("run")(run)
    app.callback()(lambda: None)
    path = tmp_path_factory.mktemp("dry") / "experiment.jsonl"
    result = CliRunner().invoke(
        app,
        ["run", str(EXPERIMENT), "--backend", "dry-run", "--script", str(EXPERIMENT_SCRIPT), "--trace", str(path)],
    )
    assert result.exit_code == 0, result.stdout + result.stderr
    return str(path)


@pytest.fixture(scope="session")
def sim_trace(tmp_path_factory: pytest.TempPathFactory) -> str:
    """A real sim trace: the paper's cooperative experiment (``costbt run … --backend sim --scenario …``)."""
    from typer.testing import CliRunner

    from costbt_dsl.cli.run import run

    app = typer.Typer(add_completion=False)
    app.command("run")(run)
    app.callback()(lambda: None)
    path = tmp_path_factory.mktemp("sim") / "cooperative.jsonl"
    scenario = EXPERIMENT.parent / "cooperative.scenario.yaml"
    args = ["run", str(EXPERIMENT), "--backend", "sim", "--scenario", str(scenario), "--trace", str(path)]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.stdout + result.stderr
    return str(path)


@pytest.fixture(scope="session")
def plot_app() -> typer.Typer:
    """A Typer app with only the ``plot`` command (the lead registers it in costbt_dsl.cli.app)."""
    app = typer.Typer(add_completion=False, pretty_exceptions_enable=False)
    app.command("plot")(plot)
    app.callback()(lambda: None)
    return app
