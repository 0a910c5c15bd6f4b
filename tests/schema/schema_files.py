"""What the schema tests share: the files that must validate (trees/ and the shared corpus)."""

from __future__ import annotations

from pathlib import Path

from syntax_corpus import CORPUS, corpus_files

from costbt_dsl.loader import load

__all__ = ["CORPUS", "TREES", "corpus_files", "validating"]

REPO = Path(__file__).resolve().parents[2]
TREES = sorted(str(p) for p in REPO.glob("trees/**/*.xml"))


def validating(paths: list[str]) -> list[str]:
    """The files of ``paths`` that load without an error (unknown node IDs accepted, as BT.CPP with them registered)."""
    return [p for p in paths if load(p, allow_unknown=True).ok]
