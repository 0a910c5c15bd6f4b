"""The plot files: which are written, same trace → same bytes, skipped plots, and ``costbt plot``."""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path

import pytest
import typer
from PIL import Image
from sim_like import EXPERIMENT, WriteTrace, cooperative_trace
from typer.testing import CliRunner

from costbt_dsl.diagnostics import DiagnosticError, render_concise
from costbt_dsl.plot.trace_model import read_trace
from costbt_dsl.plot.write import CODES, PLOT_NAMES, plot_trace, write_plots

runner = CliRunner()


def digest(path: str) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def invoke(app: typer.Typer, *args: str) -> tuple[int, str, str]:
    r = runner.invoke(app, list(args))
    assert "Traceback" not in r.stdout + r.stderr, r.stdout + r.stderr
    return r.exit_code, r.stdout, r.stderr


def test_every_plot_is_written_as_a_real_png(coop_trace: str, tmp_path: Path) -> None:
    written = write_plots(coop_trace, str(tmp_path / "plots"))
    assert [Path(p).name for p in written] == [f"{n}.png" for n in PLOT_NAMES]
    for p in written:
        with Image.open(p) as image:
            assert image.format == "PNG" and image.size[0] >= 600 and image.size[1] >= 300
            # not a blank canvas: many distinct colours (lines, bars, text)
            assert len(image.convert("RGB").getcolors(maxcolors=1 << 20) or []) > 50


@pytest.mark.parametrize("image_format", ["png", "svg"])
def test_same_trace_same_bytes(coop_trace: str, tmp_path: Path, image_format: str) -> None:
    first = write_plots(coop_trace, str(tmp_path / "a"), image_format=image_format)
    second = write_plots(coop_trace, str(tmp_path / "b"), image_format=image_format)
    assert [digest(p) for p in first] == [digest(p) for p in second]
    if image_format == "svg":
        text = Path(first[0]).read_text()
        assert "<dc:date>" not in text and "<dc:creator>" not in text


def test_a_different_trace_gives_different_bytes(coop_trace: str, write_trace: WriteTrace, tmp_path: Path) -> None:
    other = write_trace(cooperative_trace().replace('"time": 20.0, "task": "stator"', '"time": 21.0, "task": "stator"'))
    a = write_plots(coop_trace, str(tmp_path / "a"))
    b = write_plots(other, str(tmp_path / "b"))
    assert digest(a[2]) != digest(b[2])  # the timeline moved


def test_a_trace_without_costs_skips_the_cost_plots_with_a_warning(write_trace: WriteTrace, tmp_path: Path) -> None:
    path = write_trace(cooperative_trace(with_costs=False))
    written, warnings = plot_trace(read_trace(path), str(tmp_path / "p"))
    assert [Path(p).name for p in written] == ["timeline.png", "cell.png"]
    assert [render_concise(w) for w in warnings] == [
        f"{path}:1:1: warning[PLOT001]: costs.png not written: the trace has no 'costs' events",
        f"{path}:1:1: warning[PLOT001]: terms.png not written: the trace has no 'costs' events",
    ]


def test_a_dry_run_trace_plots_costs_and_the_workers_timeline(dry_run_trace: str, tmp_path: Path) -> None:
    from costbt_dsl.loader import load

    document = load(str(EXPERIMENT)).document
    written, warnings = plot_trace(read_trace(dry_run_trace), str(tmp_path), document)
    assert len(written) == 4 and warnings == []


def test_an_unwritable_folder_and_an_unknown_format_are_located(coop_trace: str, tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    trace = read_trace(coop_trace)
    with pytest.raises(DiagnosticError) as info:
        plot_trace(trace, str(blocker / "sub"))
    assert [render_concise(d).split(": cannot")[0] for d in info.value.diagnostics] == [
        f"{coop_trace}:1:1: error[PLOT002]"
    ]
    with pytest.raises(DiagnosticError) as info:
        plot_trace(trace, str(tmp_path / "ok"), image_format="gif")
    assert [render_concise(d) for d in info.value.diagnostics] == [
        f"{coop_trace}:1:1: error[PLOT003]: unknown image format 'gif' (expected png, svg)"
    ]


def test_every_plot_code_is_emitted_above() -> None:
    """PLOT001 (skipped plot), PLOT002 (unwritable), PLOT003 (format): each asserted with its line:col above."""
    import inspect
    import sys

    source = inspect.getsource(sys.modules[__name__])
    asserted = set(re.findall(r":1:1: (?:error|warning)\[(PLOT\d+)\]", source))
    assert asserted == set(CODES)


# --- costbt plot


def test_costbt_plot_prints_the_summary(plot_app: typer.Typer, coop_trace: str, tmp_path: Path) -> None:
    code, out, err = invoke(plot_app, "plot", coop_trace, "-o", str(tmp_path / "p"), "--tree", str(EXPERIMENT))
    assert code == 0, err
    assert re.search(r"^gear1\s+human\s+13\.00\s+18\.00\s+done$", out, re.M)
    assert re.search(r"^stator\s+robot\s+5\.00\s+8\.00\s+abandoned$", out, re.M)
    assert re.search(r"^robot\s+6\.0\d\s+14\.00$", out, re.M)
    assert "makespan: 30.00 s" in out
    assert re.search(r"worker ergonomic load: \d+\.\d{3} \(sum of WISHA lifting indices of rotor, gear1\)", out)
    assert sorted(p.name for p in (tmp_path / "p").iterdir()) == sorted(f"{n}.png" for n in PLOT_NAMES)


def test_costbt_plot_json(plot_app: typer.Typer, coop_trace: str, tmp_path: Path) -> None:
    code, out, _ = invoke(plot_app, "plot", coop_trace, "-o", str(tmp_path), "--format", "json")
    report = json.loads(out)
    assert code == 0 and report["makespan"] == 30.0 and report["ergonomic_load"] is None
    assert report["tasks"][0] == {"task": "gear2", "agent": "robot", "start": 1.0, "end": 4.0, "outcome": "done"}
    assert len(report["plots"]) == 4 and report["warnings"] == []


def test_costbt_plot_on_a_broken_trace_is_one_line_exit_1(
    plot_app: typer.Typer, write_trace: WriteTrace, tmp_path: Path
) -> None:
    bad = write_trace('{"event":"start","version":1}\n{"event":"task","tick":1}\n')
    code, out, err = invoke(plot_app, "plot", bad, "-o", str(tmp_path))
    assert code == 1 and out == ""
    assert err.splitlines() == [
        f"{bad}:2:1: error[TRACE003]: 'task' event without 'time'",
        f"{bad}:2:1: error[TRACE003]: 'task' event without 'task'",
        f"{bad}:2:1: error[TRACE003]: 'task' event without 'agent'",
        f"{bad}:2:1: error[TRACE003]: 'task' event without 'phase'",
    ]
    code, _, err = invoke(plot_app, "plot", str(tmp_path / "missing.jsonl"), "-o", str(tmp_path))
    assert code == 1 and err.count("\n") == 1 and "error[TRACE001]" in err


def test_costbt_plot_warns_for_skipped_plots(plot_app: typer.Typer, write_trace: WriteTrace, tmp_path: Path) -> None:
    path = write_trace(cooperative_trace(with_costs=False))
    code, out, err = invoke(plot_app, "plot", path, "-o", str(tmp_path))
    assert code == 0 and err.count("warning[PLOT001]") == 2 and "wrote " in out


def test_costbt_plot_has_help_with_an_example(plot_app: typer.Typer) -> None:
    code, out, _ = invoke(plot_app, "plot", "--help")
    assert code == 0 and "Example" in out and "costbt plot" in out


def test_a_real_sim_trace_of_the_cooperative_experiment(sim_trace: str, tmp_path: Path) -> None:
    """The sim backend's trace (task and agent events): every plot, and the moments the paper marks."""
    from costbt_dsl.loader import load
    from costbt_dsl.plot.markers import choices
    from costbt_dsl.sweep.metrics import run_metrics

    trace = read_trace(sim_trace)
    assert trace.backend == "sim" and trace.tasks and trace.agents
    document = load(str(EXPERIMENT)).document
    assert document is not None
    written, warnings = plot_trace(trace, str(tmp_path), document)
    assert len(written) == 4 and warnings == []
    found, from_plan = choices(trace)
    assert not from_plan
    robot = [c for c in found if c.who == "R"]
    worker = [c for c in found if c.who == "H"]
    assert robot and worker and len(trace.detections()) == 1
    # the paper's narrative (Fig. 12): the robot's first task is chosen before the worker is detected,
    # the worker's choices come after it
    assert robot[0].time < trace.detections()[0] <= worker[0].time
    m = run_metrics(trace, document.task_list())
    done = [e.time for e in trace.tasks if e.phase == "done"]
    assert m.makespan == max(done) and m.worker_tasks and m.robot_tasks
    assert set(m.worker_tasks) | set(m.robot_tasks) == set(trace.task_ids)
    assert m.robot_travel > 0 and m.worker_travel > 0 and m.ergonomic_load is not None and m.ergonomic_load > 0


def test_costbt_plot_on_a_dry_run_trace_says_what_it_cannot_know(
    plot_app: typer.Typer, dry_run_trace: str, tmp_path: Path
) -> None:
    code, out, _ = invoke(plot_app, "plot", dry_run_trace, "-o", str(tmp_path), "--tree", str(EXPERIMENT))
    assert code == 0 and "note: the trace has no 'task' events" in out
    assert re.search(r"^rotor\s+human\s+\S+\s+\S+\s+done$", out, re.M)
    assert re.search(r"^stator\s+-\s+-\s+-\s+unknown$", out, re.M)


def _many_tasks_trace(n: int) -> str:
    """A legal trace of ``n`` tasks: each tick the costs of the remaining tasks, and the robot does one."""
    dump = json.dumps
    lines = [dump({"event": "start", "version": 1, "tree": "Many", "backend": "sim", "tick_mode": "once"})]
    tasks = [f"t{i:03d}" for i in range(n)]
    for tick in range(1, n + 2):
        time = float(tick - 1)
        lines.append(dump({"event": "tick", "tick": tick, "time": time}))
        remaining = tasks[tick - 1 :]
        if remaining:
            terms = {k: {t: 0.1 + 0.001 * i for i, t in enumerate(remaining)} for k in "HRET"}
            weights = {"eta": 0.25, "rho": 0.25, "xi": 0.25, "upsilon": 0.25}
            costs = {t: 0.1 + 0.001 * i for i, t in enumerate(remaining)}
            lines.append(
                dump({"event": "costs", "tick": tick, "time": time, "weights": weights, "costs": costs, "terms": terms})
            )
            lines.append(
                dump(
                    {
                        "event": "task",
                        "tick": tick,
                        "time": time,
                        "task": remaining[0],
                        "agent": "robot",
                        "phase": "start",
                    }
                )
            )
    lines.append(dump({"event": "end", "ticks": n + 1, "status": "SUCCESS"}))
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("n", [12, 13, 200])
def test_many_tasks_give_fixed_size_cost_figures(n: int, write_trace: WriteTrace) -> None:
    """Up to 12 tasks terms.png has a panel per task (up to 20, costs.png a line each); past that, heat maps."""
    from costbt_dsl.plot.costs_plot import costs_figure
    from costbt_dsl.plot.heatmap import MAX_TASK_LINES, MAX_TASK_PANELS
    from costbt_dsl.plot.style import plot_style
    from costbt_dsl.plot.terms_plot import terms_figure

    trace = read_trace(write_trace(_many_tasks_trace(n)))
    with plot_style():
        terms, costs = terms_figure(trace), costs_figure(trace)
    panels = [ax for ax in terms.axes if ax.get_visible() and ax.get_label() != "<colorbar>"]
    if n <= MAX_TASK_PANELS:
        assert len(panels) == n and not any(ax.collections for ax in panels)
    else:  # four heat maps (one per weighted term), a row per task: the figure does not grow with n
        assert len(panels) == 4 and all(len(ax.collections) == 1 for ax in panels)
        assert terms.get_size_inches()[1] == 8.0
    (ax, *_) = costs.axes
    task_lines = [line for line in ax.get_lines() if line.get_label() in trace.task_ids]
    assert len(task_lines) == (n if n <= MAX_TASK_LINES else 0)
