"""``costbt sweep`` end to end: real runs (dry-run and sim backends), CSV and plot, determinism, errors."""

from __future__ import annotations

import csv
import hashlib
import io
import re
from pathlib import Path

import pytest
import typer
from test_grid import GRID_CASES, RULE_CASES, SEED_CASES
from typer.testing import CliRunner

from costbt_dsl.cli.sweep import CODES, sweep
from costbt_dsl.sweep.grid import expand, parse_grid, parse_seeds
from costbt_dsl.sweep.output import CSV_FIGURES, pareto_front
from costbt_dsl.sweep.progress import Progress
from costbt_dsl.sweep.runner import BackendOptions, PointResult, run_sweep

REPO = Path(__file__).resolve().parents[2]
EXPERIMENT = str(REPO / "trees" / "paper" / "experiment.xml")
SCRIPT = str(REPO / "trees" / "paper" / "experiment.script.yaml")
COOPERATIVE = str(REPO / "trees" / "paper" / "cooperative.scenario.yaml")

RAISING = """<root BTCPP_format="4" main_tree_to_execute="T" xmlns:costbt="https://costbt.dev/xml/1">
  <BehaviorTree ID="T">
    <Script code="y := missing + 1"/>
  </BehaviorTree>
  <costbt:Tasks>
    <costbt:Task id="a" position="1;0;1" weight="1" duration="10" mean_duration="robot:12"/>
  </costbt:Tasks>
  <costbt:CostModel terms="H;R;E;T"/>
  <costbt:WeightSchedule>
    <costbt:Default name="d" eta="0" rho="1" xi="0" upsilon="0"/>
  </costbt:WeightSchedule>
</root>
"""

runner = CliRunner()


@pytest.fixture(scope="module")
def app() -> typer.Typer:
    """A Typer app with only ``sweep`` (the lead registers it in costbt_dsl.cli.app)."""
    app = typer.Typer(add_completion=False, pretty_exceptions_enable=False)
    app.command("sweep")(sweep)
    app.callback()(lambda: None)
    return app


def invoke(app: typer.Typer, *args: str) -> tuple[int, str, str]:
    r = runner.invoke(app, ["sweep", *args])
    assert "Traceback" not in r.stdout + r.stderr, r.stdout + r.stderr
    return r.exit_code, r.stdout, r.stderr


def dry(*extra: str) -> list[str]:
    return [EXPERIMENT, "--backend", "dry-run", "--script", SCRIPT, *extra]


def rows(path: Path) -> list[dict[str, str]]:
    with open(path, encoding="utf-8", newline="") as f:
        return list(csv.DictReader(f))


def sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_a_dry_run_sweep_writes_one_row_per_point(app: typer.Typer, tmp_path: Path) -> None:
    code, out, err = invoke(app, *dry("--grid", "rho=0:1:0.5", "--grid", "xi=0,0.6", "-j", "1", "-o", str(tmp_path)))
    assert code == 0, err
    table = rows(tmp_path / "sweep.csv")
    assert list(table[0]) == ["point", "rho", "xi", "seed", *CSV_FIGURES]
    assert [(r["point"], r["rho"], r["xi"]) for r in table] == [
        ("0", "0", "0"),
        ("1", "0", "0.6"),
        ("2", "0.5", "0"),
        ("3", "0.5", "0.6"),
        ("4", "1", "0"),
        ("5", "1", "0.6"),
    ]
    assert all(r["status"] == "SUCCESS" and r["error"] == "" for r in table)
    # the dry-run script has the worker box the rotor and gear1 (from the blackboard's claims)
    assert {r["worker_tasks"] for r in table} <= {"rotor;gear1", "rotor"}
    # the weights reach the runs: not every point re-plans alike
    assert len({(r["makespan"], r["replans"]) for r in table}) > 1
    assert err.splitlines()[:6] == [f"sweep {k}/6" for k in range(1, 7)]
    assert out.startswith("6 run(s), 0 failed; wrote ") and "Pareto front" in out
    assert (tmp_path / "sweep.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_output_does_not_depend_on_the_number_of_processes(app: typer.Typer, tmp_path: Path) -> None:
    grid = ("--grid", "eta=0,0.5,1", "--grid", "xi=0:0.6:0.3")
    assert invoke(app, *dry(*grid, "-j", "1", "-o", str(tmp_path / "one")))[0] == 0
    assert invoke(app, *dry(*grid, "-j", "2", "-o", str(tmp_path / "two")))[0] == 0
    for name in ("sweep.csv", "sweep.png"):
        assert sha(tmp_path / "one" / name) == sha(tmp_path / "two" / name), name


def test_results_come_back_in_point_order_from_parallel_processes() -> None:
    points = expand(parse_grid(["rho=0:1:0.25"]), parse_seeds("0,1"))
    seen: list[int] = []
    results = run_sweep(
        BackendOptions(EXPERIMENT, "dry-run", script=SCRIPT),
        (0,),
        points,
        jobs=2,
        on_result=lambda r: seen.append(r.point.index),
    )
    assert [r.point.index for r in results] == list(range(10)) and sorted(seen) == list(range(10))
    assert results == run_sweep(BackendOptions(EXPERIMENT, "dry-run", script=SCRIPT), (0,), points, jobs=1)


def test_a_sim_sweep_of_the_cooperative_experiment(app: typer.Typer, tmp_path: Path) -> None:
    code, _, err = invoke(
        app,
        EXPERIMENT,
        "--scenario",
        COOPERATIVE,
        "--grid",
        "eta=0.51",
        "--grid",
        "xi=0,0.6",
        "-j",
        "2",
        "-o",
        str(tmp_path),
    )
    assert code == 0, err
    table = rows(tmp_path / "sweep.csv")
    assert len(table) == 2 and all(r["status"] == "SUCCESS" for r in table)
    for r in table:
        assert float(r["makespan"]) > 0 and float(r["robot_travel"]) > 0 and float(r["worker_travel"]) > 0
        # the scenario's worker claims the rotor, then gear1 (the paper's Fig. 13b)
        assert r["worker_tasks"] == "rotor;gear1" and float(r["ergonomic_load"]) > 0


# --- mistakes: one located line each, exit 2 for the options, 1 for the document or a failed run


def test_a_bad_grid_is_exit_2_with_located_lines(app: typer.Typer, tmp_path: Path) -> None:
    options, expected = GRID_CASES[-1]
    code, out, err = invoke(app, *dry(*(a for o in options for a in ("--grid", o)), "-o", str(tmp_path)))
    assert (code, out, err.splitlines()) == (2, "", expected)
    code, _, err = invoke(app, *dry("--grid", "eta=1", "--seeds", "x", "-o", str(tmp_path)))
    assert code == 2 and err.splitlines() == ["--seeds:1:1: error[SWEEP005]: seed 'x' is not an integer >= 0"]


def test_an_unknown_rule_is_exit_1(app: typer.Typer, tmp_path: Path) -> None:
    names, expected = RULE_CASES[0]
    code, _, err = invoke(app, *dry("--grid", "eta=1", *(a for n in names for a in ("--rule", n)), "-o", str(tmp_path)))
    assert code == 1 and err.splitlines() == expected


def test_an_unknown_backend_is_exit_2(app: typer.Typer, tmp_path: Path) -> None:
    code, _, err = invoke(app, EXPERIMENT, "--backend", "nope", "--grid", "eta=1", "-o", str(tmp_path))
    assert code == 2 and err.startswith("error: no backend named 'nope'") and err.count("\n") == 1


def test_a_document_error_is_exit_1(app: typer.Typer, tmp_path: Path) -> None:
    bad = tmp_path / "bad.xml"
    bad.write_text('<root BTCPP_format="4">\n  <BehaviorTree ID="T"><Sequense/></BehaviorTree>\n</root>\n')
    code, _, err = invoke(app, str(bad), "--backend", "dry-run", "--grid", "eta=1", "-o", str(tmp_path))
    assert code == 1 and err.splitlines()[0].startswith(f"{bad}:2:24: error[BT103]")


CLI_CASES: list[tuple[str, list[str]]] = [
    (
        "raising",
        [
            "{doc}:3:5: error[SWEEP006]: 2 points (0, 1): a node raised at tick 1: Variable not found: missing"
            " (in script [y := missing + 1])",
            "{doc}:1:1: warning[SWEEP007]: sweep.png not written: no run has both a makespan and an ergonomic load",
        ],
    ),
    ("unwritable", ["{doc}:1:1: error[SWEEP008]: cannot write into '{out}': Not a directory"]),
    ("no-schedule", ["{doc}:1:1: error[SWEEP004]: the document has no weight schedule to sweep"]),
]


@pytest.mark.parametrize(("case", "expected"), CLI_CASES)
def test_failed_runs_and_outputs_are_located(app: typer.Typer, tmp_path: Path, case: str, expected: list[str]) -> None:
    if case == "raising":
        doc = tmp_path / "raise.xml"
        doc.write_text(RAISING)
        out = tmp_path / "o"
        code, stdout, err = invoke(
            app, str(doc), "--backend", "dry-run", "--grid", "rho=0,1", "-j", "1", "-o", str(out)
        )
        assert [r["status"] for r in rows(out / "sweep.csv")] == ["error", "error"]
        assert stdout.startswith("2 run(s), 2 failed")
    elif case == "no-schedule":
        doc = tmp_path / "plain.xml"
        doc.write_text('<root BTCPP_format="4">\n<BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree>\n</root>\n')
        out = tmp_path / "o"
        code, _, err = invoke(app, str(doc), "--backend", "dry-run", "--grid", "rho=1", "-o", str(out))
        assert not out.exists()
    else:
        doc = Path(EXPERIMENT)
        blocker = tmp_path / "file"
        blocker.write_text("x")
        out = blocker / "sub"
        code, _, err = invoke(app, *dry("--grid", "rho=1", "-o", str(out)))
    problems = [line for line in err.splitlines() if not line.startswith("sweep ")]
    assert code == 1 and problems == [e.format(doc=doc, out=out) for e in expected]


def test_every_sweep_code_is_emitted_by_a_case_with_its_line_and_column() -> None:
    lines = [line for _, out in GRID_CASES for line in out] + [line for _, out in SEED_CASES for line in out]
    lines += [line for _, out in RULE_CASES for line in out] + [line for _, out in CLI_CASES for line in out]

    emitted = {m.group(1) for line in lines if (m := re.match(r"^[^:]+:\d+:\d+: (?:error|warning)\[(\w+)\]", line))}
    assert emitted == set(CODES)


# --- progress and Pareto front


def test_progress_is_a_bar_on_a_terminal_and_lines_otherwise() -> None:
    stream = io.StringIO()
    bar = Progress(4, stream, tty=True)
    for failed in (False, True, False, False):
        bar.advance(failed)
    assert stream.getvalue().split("\r")[1:] == [
        "sweep [########......................] 1/4",
        "sweep [###############...............] 2/4, 1 failed",
        "sweep [######################........] 3/4, 1 failed",
        "sweep [##############################] 4/4, 1 failed\n",
    ]
    plain = io.StringIO()
    lines = Progress(2, plain, tty=False)
    lines.advance()
    lines.advance()
    assert plain.getvalue() == "sweep 1/2\nsweep 2/2\n"


def test_the_pareto_front_keeps_the_runs_nobody_beats_on_both() -> None:
    def run(i: int, makespan: float, load: float) -> PointResult:
        return PointResult(expand(parse_grid([f"eta={i}"]), (0,))[0], "SUCCESS", 1, makespan, load)

    runs = [run(0, 30, 0.5), run(1, 20, 0.9), run(2, 25, 0.5), run(3, 20, 1.0), run(4, 40, 0.1)]
    assert [r.makespan for r in pareto_front(runs)] == [20, 25, 40]


def test_costbt_sweep_has_help_with_an_example(app: typer.Typer) -> None:
    code, out, _ = invoke(app, "--help")
    assert code == 0 and "Example" in out and "costbt sweep" in out


def test_failures_alike_share_a_line_and_others_keep_their_own() -> None:
    from costbt_dsl.cli.sweep import _run_failures
    from costbt_dsl.diagnostics import SourceSpan, render_concise

    points = expand(parse_grid(["eta=0:7:1"]), (0,))
    here = SourceSpan("s.yaml", 4, 2)
    results = [PointResult(p, "error", 0, error="SIM004: bad", error_span=here) for p in points[:7]]
    results.append(PointResult(points[7], "error", 3, error="a node raised at tick 3: boom"))
    assert [render_concise(d) for d in _run_failures("t.xml", results)] == [
        "s.yaml:4:2: error[SWEEP006]: 7 points (0, 1, 2, 3, 4, …): SIM004: bad",
        "t.xml:1:1: error[SWEEP006]: point 7 (eta=7 seed=0): a node raised at tick 3: boom",
    ]


def test_ticks_past_the_maximum_are_a_usage_error(app: typer.Typer, tmp_path: Path) -> None:
    """``--ticks 10**20`` ran (nearly) for ever; a run makes at most 1,000,000 root tick calls."""
    r = runner.invoke(app, ["sweep", *dry("--grid", "rho=0,1", "--ticks", str(10**20), "-o", str(tmp_path))])
    assert r.exit_code == 2 and "less than or equal to 1000000" in r.stderr, r.stderr
