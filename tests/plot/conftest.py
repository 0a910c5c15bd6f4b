"""Fixtures of the plot tests: hand-built traces written to files, and a local ``costbt plot`` app."""

from __future__ import annotations

from collections.abc import Callable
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


def _one_command_app(name: str, command: Callable[..., None]) -> typer.Typer:
    """A Typer app holding only ``command`` as the subcommand ``name`` (as the costbt app registers it)."""
    app = typer.Typer(add_completion=False, pretty_exceptions_enable=False)
    app.command(name)(command)
    app.callback()(lambda: None)
    return app


def _run_to_trace(args: list[str], path: Path) -> str:
    """``costbt run ARGS… --trace PATH`` (through a local app holding only ``run``); the trace's path."""
    from typer.testing import CliRunner

    from costbt_dsl.cli.run import run

    result = CliRunner().invoke(_one_command_app("run", run), ["run", *args, "--trace", str(path)])
    assert result.exit_code == 0, result.stdout + result.stderr
    return str(path)


@pytest.fixture(scope="session")
def dry_run_trace(tmp_path_factory: pytest.TempPathFactory) -> str:
    """A real trace: the paper's experiment tree run on the dry-run backend (costs, plan, blackboard events)."""
    path = tmp_path_factory.mktemp("dry") / "experiment.jsonl"
    return _run_to_trace([str(EXPERIMENT), "--backend", "dry-run", "--script", str(EXPERIMENT_SCRIPT)], path)


@pytest.fixture(scope="session")
def sim_trace(tmp_path_factory: pytest.TempPathFactory) -> str:
    """A real sim trace: the paper's cooperative experiment (``costbt run … --backend sim --scenario …``)."""
    path = tmp_path_factory.mktemp("sim") / "cooperative.jsonl"
    scenario = EXPERIMENT.parent / "cooperative.scenario.yaml"
    return _run_to_trace([str(EXPERIMENT), "--backend", "sim", "--scenario", str(scenario)], path)


@pytest.fixture(scope="session")
def plot_app() -> typer.Typer:
    """A Typer app with only the ``plot`` command (the lead registers it in costbt_dsl.cli.app)."""
    return _one_command_app("plot", plot)
