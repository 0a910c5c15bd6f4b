"""The dry-run backend warns about a script leaf the tree does not have (issue 13, item 21)."""

from __future__ import annotations

from pathlib import Path

from costbt_backends.dryrun.backend import DryRunBackend
from costbt_dsl.backend import RunRequest
from costbt_dsl.diagnostics import render_concise
from costbt_dsl.loader import load
from costbt_dsl.runtime.runner import RunOptions

REPO = Path(__file__).resolve().parents[2]
HELLO = str(REPO / "trees" / "hello.xml")


def _warnings(tmp_path: Path, script: str) -> list[str]:
    path = tmp_path / "s.script.yaml"
    path.write_text(script, encoding="utf-8")
    request = RunRequest(options=RunOptions(), script=str(path))
    backend = DryRunBackend()
    loaded = load(HELLO, allow_unknown=True, known_leaves=backend.leaf_names(request))
    return [render_concise(d) for d in backend.warnings(loaded, request)]


def test_a_misspelt_leaf_is_a_located_warning(tmp_path: Path) -> None:
    got = _warnings(tmp_path, "leaves:\n  Grasp: [SUCCESS]\n  Grsp: [FAILURE]\n")
    assert got == [
        f"{tmp_path / 's.script.yaml'}:3:3: warning[DRY007]: the script names leaf 'Grsp', but no node of the "
        "tree has that name or ID; check the spelling"
    ]


def test_names_ids_and_included_or_subtree_leaves_are_known(tmp_path: Path) -> None:
    # by ID (Place, inside the Deliver subtree), by instance name (while_safe), a SubTree's name
    assert _warnings(tmp_path, "leaves:\n  Place: [SUCCESS]\n  while_safe: SUCCESS\n  Deliver: SUCCESS\n") == []


def test_no_script_no_warnings() -> None:
    request = RunRequest(options=RunOptions())
    loaded = load(HELLO)
    assert DryRunBackend().warnings(loaded, request) == []


def test_the_warning_reaches_the_terminal_and_the_run_goes_on(tmp_path: Path) -> None:
    """``costbt run`` prints the DRY007 line and runs (a warning, exit 0), as a user meets it."""
    import subprocess
    import sys

    script = tmp_path / "s.script.yaml"
    script.write_text(
        "blackboard: {object_pose: '1;2;0', box_pose: '0;0;0'}\n"
        "leaves:\n  IsCellSafe: {kind: condition, returns: [SUCCESS]}\n  Grsp: [FAILURE]\n",
        encoding="utf-8",
    )
    costbt = str(Path(sys.executable).parent / "costbt")
    done = subprocess.run([costbt, "run", HELLO, "--script", str(script)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    assert f"{script}:4:3: warning[DRY007]: the script names leaf 'Grsp'" in done.stdout + done.stderr
