"""A robot that is gone is said on the terminal, once per reason, with the count (issue 13, item 12).

``KeepRunningUntilSuccess`` retries a goal that no server answers for ever; each failure is a
``goal`` trace event, and standard error gets the first failure of each reason at once and how
many there were at the end of the run. ``RetryUntilSuccessful`` is how a tree bounds its retries.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from costbt_backends.ros2 import Ros2Backend
from costbt_backends.ros2.leaves import GoalFailures
from costbt_dsl.backend import RunRequest
from costbt_dsl.loader import load
from costbt_dsl.runtime.runner import RunObserver, RunOptions
from costbt_dsl.runtime.status import FAILURE, RUNNING

REASON = "/costbt/execute_task: no action server answered within 0.05 s"


class Failures(RunObserver):
    """Counts the ``goal`` events of failed goals."""

    def __init__(self) -> None:
        self.failed = 0

    def on_event(self, event: str, **fields: object) -> None:
        if event == "goal" and fields.get("outcome") == "failed":
            self.failed += 1


def _loaded(tmp_path: Path, decorator: str) -> Any:
    path = tmp_path / "retry.xml"
    path.write_text(
        f"""<root BTCPP_format="4" main_tree_to_execute="Retry">
  <BehaviorTree ID="Retry"><{decorator}><PickAndPlace task="gear1"/></{decorator.split()[0]}></BehaviorTree>
</root>
"""
    )
    loaded = load(str(path), known_leaves=Ros2Backend().leaf_names(RunRequest(RunOptions())))
    assert loaded.ok, loaded.diagnostics
    return loaded


def _run(loaded: Any, ticks: int) -> tuple[Any, Failures]:
    observer = Failures()
    extra = {"answer_timeout": 0.05, "discovery_grace": 0.01, "world_timeout": 0.01}
    request = RunRequest(RunOptions(ticks=ticks, until_done=True, period=0.005), extra=extra)
    return Ros2Backend().run(loaded, request, observer), observer


def test_a_dead_robot_is_said_once_with_the_count(
    tmp_path: Path, domain: int, capsys: pytest.CaptureFixture[str]
) -> None:
    outcome, observer = _run(_loaded(tmp_path, "KeepRunningUntilSuccess"), ticks=200)
    assert outcome.status == RUNNING and observer.failed >= 2  # it retried, and never ended
    lines = capsys.readouterr().err.splitlines()
    assert lines == [
        f"ros2: a goal failed: {REASON} (further failures for this reason are counted)",
        f"ros2: {observer.failed} goal(s) failed: {REASON}",
    ]


def test_retry_until_successful_bounds_the_retries(
    tmp_path: Path, domain: int, capsys: pytest.CaptureFixture[str]
) -> None:
    outcome, observer = _run(_loaded(tmp_path, 'RetryUntilSuccessful num_attempts="3"'), ticks=2000)
    assert (outcome.status, observer.failed) == (FAILURE, 3)
    assert capsys.readouterr().err.splitlines()[-1] == f"ros2: 3 goal(s) failed: {REASON}"


def test_each_reason_is_said_once_and_counted() -> None:
    said: list[str] = []
    failures = GoalFailures(said.append)
    for reason in ("a", "b", "a", "a"):
        failures.record(reason)
    assert said == [
        "ros2: a goal failed: a (further failures for this reason are counted)",
        "ros2: a goal failed: b (further failures for this reason are counted)",
    ]
    failures.summary()
    assert said[2:] == ["ros2: 3 goal(s) failed: a", "ros2: 1 goal(s) failed: b"]
    failures.summary()
    assert len(said) == 4
