"""What the schema tests share: the files that must validate (trees/ and the shared corpus)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from costbt_dsl.loader import load

REPO = Path(__file__).resolve().parents[2]
CORPUS = REPO.parent / "shared" / "corpus" / "btcpp-xml"
TREES = sorted(str(p) for p in REPO.glob("trees/**/*.xml"))


def corpus_files() -> list[str]:
    """Every XML file of the shared corpus (a failure under CI when the corpus is missing, else a skip)."""
    if not CORPUS.is_dir():
        if os.environ.get("CI") == "true":
            pytest.fail(f"the shared corpus is missing: {CORPUS}")
        pytest.skip(f"the shared corpus is not here: {CORPUS}")
    return sorted(str(p) for p in CORPUS.rglob("*.xml"))


def validating(paths: list[str]) -> list[str]:
    """The files of ``paths`` that load without an error (unknown node IDs accepted, as BT.CPP with them registered)."""
    return [p for p in paths if load(p, allow_unknown=True).ok]
