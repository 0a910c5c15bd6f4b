"""The example node package works as a user installs it: pip, a fresh virtual environment, the entry point.

One test, in steps, each failing with what went wrong (pip's or costbt's own output):

1. a fresh venv in ``tmp_path``, made by the *base* interpreter (not the project's ``.venv``);
2. ``pip install`` of costbt (non-editable) and pytest, then of ``examples/node_package`` (non-editable,
   so its entry point is registered only through the metadata pip writes), both from copies of the
   sources in ``tmp_path``: building in place would leave ``build/`` and ``*.egg-info`` in the checkout;
3. ``costbt run examples/node_package/trees/dock.xml --until-done --trace ...``: exit 0, SUCCESS, and the
   trace shows the package's own leaves ticking and writing the blackboard;
4. ``costbt nodes`` lists the package's node IDs implemented by the distribution (and
   ``COSTBT_AUTOLOAD_NODES=0`` hides them);
5. the example's own tests pass under that venv's ``python -m pytest``.

Every command runs with its working directory in ``tmp_path``, so nothing is imported from the source
tree by accident (step 2 of the test checks where ``costbt_dsl`` and ``costbt_example_nodes`` come from).
pip runs with the machine's own configuration (its cache, its indexes and wheel folders), so costbt's
dependencies come from wherever ``make``'s install found them; ``--no-compile`` skips byte-compiling them
(about a third of the install time). On success the venv and the copy are removed (about 300 MB).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "examples" / "node_package"
DOCK_XML = EXAMPLE / "trees" / "dock.xml"
DISTRIBUTION = "costbt-example-nodes"
NODE_IDS = ("BatteryOk", "DetectObject", "Dock", "NavigateTo", "RateController")
#: What is not copied with the sources: environments, caches, build output, results.
IGNORED = shutil.ignore_patterns(
    ".git",
    ".venv",
    "venv",
    "out",
    "build",
    "dist",
    "*.egg-info",
    "__pycache__",
    ".pytest_cache",
    ".mypy_cache",
    ".ruff_cache",
    ".hypothesis",
    "node_modules",
    "results",
)
PIP_TIMEOUT = 1200
RUN_TIMEOUT = 300


def base_python() -> Path:
    """The interpreter the project's venv was made from (``sys._base_executable``, else ``pyvenv.cfg``'s home)."""
    candidates: list[Path] = []
    base = getattr(sys, "_base_executable", None)
    if base:
        candidates.append(Path(base))
    cfg = Path(sys.prefix) / "pyvenv.cfg"
    if cfg.is_file():
        for line in cfg.read_text(encoding="utf-8").splitlines():
            key, _, value = line.partition("=")
            if key.strip() == "home":
                home = Path(value.strip())
                version = f"python{sys.version_info.major}.{sys.version_info.minor}"
                candidates += [home / version, home / f"python{sys.version_info.major}", home / "python"]
    candidates.append(Path(sys.executable))
    venv = Path(sys.prefix).resolve()
    for exe in candidates:
        if exe.is_file() and os.access(exe, os.X_OK) and venv not in exe.resolve().parents:
            return exe
    raise AssertionError(f"no base interpreter outside the venv {sys.prefix} among {[str(c) for c in candidates]}")


def clean_env(tmp_path: Path, venv: Path | None = None) -> dict[str, str]:
    """The environment of the commands: no trace of the project's venv or PYTHONPATH, autoload on."""
    env = {
        k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "PYTEST", "VIRTUAL_ENV", "COSTBT_", "CONDA"))
    }
    venv_bin = os.path.join(sys.prefix, "bin")
    path = [p for p in env.get("PATH", "").split(os.pathsep) if p and os.path.abspath(p) != venv_bin]
    if venv is not None:
        path.insert(0, str(venv / "bin"))
        env["VIRTUAL_ENV"] = str(venv)
    env["PATH"] = os.pathsep.join(path)
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    env["PIP_NO_INPUT"] = "1"
    env["MPLCONFIGDIR"] = str(tmp_path / "mplconfig")  # matplotlib's font cache stays in tmp_path too
    return env


def sh(
    args: list[str | Path], *, cwd: Path, env: dict[str, str], timeout: float, what: str
) -> subprocess.CompletedProcess[str]:
    """Run a command; on a non-zero exit fail with its output."""
    argv = [str(a) for a in args]
    try:
        done = subprocess.run(
            argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout, stdin=subprocess.DEVNULL
        )
    except subprocess.TimeoutExpired as exc:
        out, err = (x.decode(errors="replace") if isinstance(x, bytes) else x or "" for x in (exc.stdout, exc.stderr))
        output = f"--- stdout\n{out}\n--- stderr\n{err}"
        raise AssertionError(f"{what}: timed out after {timeout} s: {' '.join(argv)}\n{output}") from None
    if done.returncode != 0:
        raise AssertionError(
            f"{what} failed (exit {done.returncode}): {' '.join(argv)}\n"
            f"--- stdout\n{done.stdout[-6000:]}\n--- stderr\n{done.stderr[-6000:]}"
        )
    return done


def copy_sources(dest: Path) -> Path:
    """A copy of the checkout (minus environments and caches) to build from."""
    shutil.copytree(REPO, dest, ignore=IGNORED, symlinks=True)
    for needed in ("pyproject.toml", "costbt_dsl", "backends", "examples/node_package/pyproject.toml"):
        assert (dest / needed).exists(), f"the copy of the checkout lacks {needed}"
    return dest


def test_example_node_package_in_a_fresh_venv(tmp_path: Path) -> None:
    started = time.monotonic()
    assert DOCK_XML.is_file(), f"missing {DOCK_XML}"
    work = tmp_path / "work"  # the neutral working directory of every command
    work.mkdir()
    src = copy_sources(tmp_path / "src")
    env = clean_env(tmp_path)

    # 1. A fresh venv from the base interpreter.
    python = base_python()
    venv = tmp_path / "venv"
    sh([python, "-m", "venv", venv], cwd=work, env=env, timeout=RUN_TIMEOUT, what="python -m venv")
    vpython = venv / "bin" / "python"
    assert vpython.is_file(), f"{venv} has no bin/python"
    env = clean_env(tmp_path, venv)
    prefix = sh([vpython, "-c", "import sys; print(sys.prefix)"], cwd=work, env=env, timeout=60, what="venv python")
    assert Path(prefix.stdout.strip()).resolve() == venv.resolve(), prefix.stdout
    assert Path(sys.prefix).resolve() != venv.resolve()

    # 2. costbt and pytest, then the example package, as a user installs them.
    pip: list[str | Path] = [vpython, "-m", "pip", "install", "--quiet", "--no-compile"]
    t0 = time.monotonic()
    sh([*pip, src, "pytest"], cwd=work, env=env, timeout=PIP_TIMEOUT, what="pip install costbt pytest")
    t1 = time.monotonic()
    example = src / "examples" / "node_package"
    sh([*pip, example], cwd=work, env=env, timeout=PIP_TIMEOUT, what=f"pip install {DISTRIBUTION}")
    t2 = time.monotonic()
    where = sh(
        [
            vpython,
            "-c",
            "import json, importlib.metadata as md, costbt_dsl, costbt_example_nodes;"
            "eps = [e.value for e in md.entry_points(group='costbt_dsl.nodes')];"
            "print(json.dumps({'costbt_dsl': costbt_dsl.__file__, 'nodes': costbt_example_nodes.__file__, 'eps': eps,"
            f" 'dist': md.distribution('{DISTRIBUTION}').metadata['Name']}}))",
        ],
        cwd=work,
        env=env,
        timeout=60,
        what="import the installed packages",
    )
    found = json.loads(where.stdout)
    for key in ("costbt_dsl", "nodes"):
        module = Path(found[key]).resolve()
        assert venv.resolve() in module.parents, f"{key} is imported from {module}, not from the fresh venv"
    assert "costbt_example_nodes.nodes:register" in found["eps"], found
    assert found["dist"] == DISTRIBUTION, found

    # 3. costbt run: the package's leaves run under the dry-run backend.
    trace = tmp_path / "dock.jsonl"
    costbt = venv / "bin" / "costbt"
    assert costbt.is_file(), f"pip installed no costbt command into {venv / 'bin'}"
    ran = sh(
        [costbt, "run", DOCK_XML, "--until-done", "--trace", trace],
        cwd=work,
        env=env,
        timeout=RUN_TIMEOUT,
        what="costbt run dock.xml",
    )
    last = ran.stdout.strip().splitlines()[-1]
    match = re.fullmatch(r"SUCCESS after (\d+) tick\(s\)", last)
    assert match, f"unexpected final line {last!r}\n{ran.stdout}\n{ran.stderr}"
    events = [json.loads(line) for line in trace.read_text(encoding="utf-8").splitlines()]
    assert events[0]["event"] == "start" and events[0]["tree"] == "DockWhenLow", events[0]
    assert events[-1] == {"event": "end", "ticks": int(match.group(1)), "status": "SUCCESS"}, events[-1]
    leaves: dict[str, list[str]] = {}
    for e in events:
        if e["event"] == "leaf":
            leaves.setdefault(e["id"], []).append(e["status"])
    assert leaves.get("BatteryOk", [])[:2] == ["FAILURE", "SUCCESS"], leaves.get("BatteryOk")
    assert leaves.get("DetectObject") == ["SUCCESS"], leaves.get("DetectObject")
    for node_id in ("NavigateTo", "Dock"):
        statuses = leaves.get(node_id, [])
        running, last_status = set(statuses[:-1]), statuses[-1:]
        assert len(statuses) > 2 and running == {"RUNNING"} and last_status == ["SUCCESS"], (node_id, statuses)
    decorator = [e for e in events if e["event"] == "status" and e["path"] == "at_2hz"]
    assert decorator, "RateController (at_2hz) never changed status"
    blackboards = [e for e in events if e["event"] == "blackboard"]
    assert blackboards, "the trace has no blackboard event"
    final = blackboards[-1]["values"]
    # Only the package's code writes these: NavigateTo's pose and state, Dock's docked.
    assert final.get("robot_pose") == "2.000;1.500;0.000", final
    assert final.get("nav_state") == "arrived", final
    assert final.get("docked") is True, final
    assert not any(e["event"] == "error" for e in events), [e for e in events if e["event"] == "error"]

    # 4. costbt nodes: the IDs, implemented by the distribution; hidden with autoload off.
    table = sh([costbt, "nodes"], cwd=work, env=env, timeout=RUN_TIMEOUT, what="costbt nodes").stdout
    rows = {line.split()[0]: line.split() for line in table.splitlines() if line.strip()}
    for node_id in NODE_IDS:
        assert node_id in rows, f"costbt nodes does not list {node_id}:\n{table}"
        assert rows[node_id][3] == DISTRIBUTION, f"{node_id} is not implemented by {DISTRIBUTION}:\n{table}"
    as_json = sh([costbt, "nodes", "--format", "json"], cwd=work, env=env, timeout=RUN_TIMEOUT, what="nodes json")
    listed = json.loads(as_json.stdout)
    by_id = {n["id"]: n for n in listed}
    assert {by_id[i]["implementation"] for i in NODE_IDS} == {DISTRIBUTION}
    assert {p["name"] for p in by_id["Dock"]["ports"]} == {"station", "duration", "docked"}, by_id["Dock"]
    no_autoload = {**env, "COSTBT_AUTOLOAD_NODES": "0"}
    off = sh([costbt, "nodes"], cwd=work, env=no_autoload, timeout=RUN_TIMEOUT, what="nodes, no autoload").stdout
    assert DISTRIBUTION not in off and "NavigateTo" not in off, off
    # named by module as well as installed: loaded once, and shown under the distribution's name either way
    named = sh(
        [costbt, "nodes", "--nodes", "costbt_example_nodes.nodes"], cwd=work, env=env, timeout=RUN_TIMEOUT, what="named"
    ).stdout
    assert [r.split()[3] for r in named.splitlines() if r.split()[0] == "Dock"] == [DISTRIBUTION], named
    named = sh(
        [costbt, "nodes", "--nodes", "costbt_example_nodes.nodes"],
        cwd=work,
        env=no_autoload,
        timeout=RUN_TIMEOUT,
        what="named, no autoload",
    ).stdout
    assert [r.split()[3] for r in named.splitlines() if r.split()[0] == "Dock"] == [DISTRIBUTION], named

    # 5. The example's own tests, against the installed package.
    tests = example / "tests"
    result = sh(
        [vpython, "-m", "pytest", "-p", "no:cacheprovider", "-o", "addopts=", "-q", tests],
        cwd=work,
        env=env,
        timeout=RUN_TIMEOUT,
        what="the example's tests",
    )
    # the exit status says they passed (sh checks it); the count says they ran
    found = re.search(r"\b(\d+) passed\b", result.stdout)
    assert found and int(found.group(1)) > 20 and " failed" not in result.stdout, result.stdout

    elapsed = time.monotonic() - started
    # Passed: free the ~300 MB now (pytest keeps the last runs' tmp_path); a failure keeps them to look at.
    shutil.rmtree(venv, ignore_errors=True)
    shutil.rmtree(src, ignore_errors=True)
    print(f"fresh-venv check: {elapsed:.1f} s (pip install costbt+pytest {t1 - t0:.1f} s, the example {t2 - t1:.1f} s)")
