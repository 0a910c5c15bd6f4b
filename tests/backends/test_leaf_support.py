"""Backend leaf tables through the shared factory: services handed to the leaves, located BLD001 otherwise."""

from __future__ import annotations

from pathlib import Path

import pytest

from costbt_backends.sim.backend import SimClock
from costbt_backends.sim.cell import Cell
from costbt_backends.sim.leaves import LEAVES, SERVICE, SimWorld
from costbt_backends.sim.scenario import Scenario
from costbt_backends.sim.world import WorldPublisher
from costbt_dsl.compile.build import build_program, build_with_leaves
from costbt_dsl.compile.lower import class_leaf_factory
from costbt_dsl.diagnostics import DiagnosticError, render_concise
from costbt_dsl.loader import Loaded, load
from costbt_dsl.runtime.blackboard import Blackboard
from costbt_dsl.runtime.status import FAILURE

TREE = """<root BTCPP_format="4" main_tree_to_execute="T">
  <BehaviorTree ID="T">
    <Sequence>
      <IsHumanPresent/>
      <AlwaysSuccess/>
    </Sequence>
  </BehaviorTree>
</root>
"""


def _loaded(tmp_path: Path) -> tuple[str, Loaded]:
    path = tmp_path / "t.xml"
    path.write_text(TREE)
    loaded = load(str(path), known_leaves=set(LEAVES))
    assert loaded.ok, loaded.diagnostics
    return str(path), loaded


def test_a_sim_leaf_without_the_sim_world_is_a_located_bld001(tmp_path: Path) -> None:
    path, loaded = _loaded(tmp_path)
    with pytest.raises(DiagnosticError) as info:
        build_program(loaded, class_leaf_factory(LEAVES))
    assert [render_concise(d) for d in info.value.diagnostics] == [
        f"{path}:4:7: error[BLD001]: 'IsHumanPresent' is a sim leaf and runs only on the sim backend"
    ]


def test_the_services_reach_the_leaves_and_stay_in_the_tree(tmp_path: Path) -> None:
    _path, loaded = _loaded(tmp_path)
    cell = Cell(Scenario("<none>"), {}, set(), 0)
    bb = Blackboard()
    world = SimWorld(cell, WorldPublisher(cell, bb))
    tree = build_with_leaves(loaded, LEAVES, {SERVICE: world}, clock=SimClock(), blackboard=bb)
    (leaf,) = [n for n in tree.nodes if n.id == "IsHumanPresent"]
    assert leaf.world is world  # type: ignore[attr-defined]
    assert tree.ctx.services[SERVICE] is world
    assert tree.tick_once() == FAILURE  # nobody is in the default cell
