"""The XML trees that ship with costbt load in BT.CPP terms: every node ID is a built-in or declared in the file.

A Groot2 user opening ``trees/paper/experiment.xml`` directly (not a converted copy) must see
SequenceCosts and KeepRunningUntilSuccess as declared nodes; the entries are exactly what costbt
generates, so costbt reads the same document as before.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from btcpp_terms import undeclared_ids

REPO = Path(__file__).resolve().parents[2]
#: Every XML document with a tree that ships in trees/ and examples/, except those whose nodes a node
#: package implements (Nav2's controls, a Python package's leaves): their palette comes from
#: ``costbt nodes --nodes PKG --format xml``.
WITH_PACKAGES = {
    "examples/foreign/navigate_with_recovery.xml",
    "examples/nav2/navigate_w_recovery.xml",
    "examples/node_package/trees/dock.xml",
}
SHIPPED = sorted(
    p
    for folder in ("trees", "examples")
    for p in (REPO / folder).rglob("*.xml")
    if "<BehaviorTree" in p.read_text(encoding="utf-8") and str(p.relative_to(REPO)) not in WITH_PACKAGES
)


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: str(p.relative_to(REPO)))
def test_every_node_id_is_a_builtin_or_declared(path: Path) -> None:
    """Fails for the paper trees without their generated SequenceCosts/KeepRunningUntilSuccess entries."""
    missing = undeclared_ids(path.read_text(encoding="utf-8"))
    assert missing == set(), f"{path.name} uses {sorted(missing)} without declaring them"
