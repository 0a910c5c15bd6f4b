"""The sim backend passes the backend conformance suite (with and without a scenario)."""

from __future__ import annotations

from pathlib import Path

from costbt_dsl.backend import RunRequest
from costbt_dsl.runtime.runner import RunOptions
from costbt_dsl.testing.conformance import BackendConformance


class TestSimConformance(BackendConformance):
    """The suite on the sim backend's default cell (no scenario)."""

    backend_name = "sim"


class TestSimConformanceWithScenario(BackendConformance):
    """The suite with a scenario that has a worker coming and going, at a finer period."""

    backend_name = "sim"

    def request(self, tmp_path: Path, options: RunOptions) -> RunRequest:
        """Add a scenario file."""
        scenario = tmp_path / "cell.scenario.yaml"
        scenario.write_text(
            "period: 0.005\nduration: 10\nrobot: {start: [0, 0, 0]}\n"
            "workers:\n  - {id: w, presence: [[0.01, 0.02]], policy: nearest-free}\n"
        )
        return RunRequest(
            options=options,
            scenario=str(scenario),
            ticks_given=options.ticks is not None,
            tick_mode_given=True,
        )
