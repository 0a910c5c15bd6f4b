"""Every runtime semantics test runs three times: with the built-in scripted leaves, and with the same
scripts played by nodes written with the public API (``sync``: functions, stateful classes where a
script returns RUNNING; ``stateful``: StatefulActionNode and ConditionNode subclasses)."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from costbt_dsl.testing import build as test_build
from costbt_dsl.testing.standins import LEAF_IMPLEMENTATIONS


@pytest.fixture(autouse=True, params=LEAF_IMPLEMENTATIONS)
def leaf_implementation(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> Iterator[str]:
    """Which leaves :func:`costbt_dsl.testing.build.build` makes for this run of the test."""
    monkeypatch.setattr(test_build, "DEFAULT_LEAF_IMPL", request.param)
    yield request.param
