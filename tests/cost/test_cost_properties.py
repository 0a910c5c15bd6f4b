"""Property: the vectorized evaluator equals the per-task Python reference on random documents and states."""

from __future__ import annotations

from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from costbt_dsl.cost import CostEvaluator, rank, select
from costbt_dsl.cost.reference import reference_evaluate, reference_select
from costbt_dsl.cost.world import CostInputError
from costbt_dsl.ir.tasks import TERMS, CostModel, Task, WeightRule, Weights, WeightSchedule
from costbt_dsl.runtime.blackboard import Blackboard

coord = st.floats(-5.0, 5.0, allow_nan=False)
height = st.sampled_from([0.0, 0.48, 1.03, 1.41]) | st.floats(-0.2, 2.2, allow_nan=False)
horizontal = st.sampled_from(["close", "moderate", "far", 0.18, 0.30]) | st.floats(0.0, 0.8, allow_nan=False)
agents = st.sampled_from([("robot", "human"), ("robot",), ("human",)])


@st.composite
def tasks(draw: st.DrawFn) -> list[Task]:
    n = draw(st.integers(0, 12))
    out = []
    for i in range(n):
        means = draw(st.lists(st.tuples(st.sampled_from(["robot", "human"]), st.floats(0.5, 60.0)), max_size=2))
        out.append(
            Task(
                id=f"t{i}",
                position=(draw(coord), draw(coord), draw(height)),
                weight=draw(st.sampled_from([0.0, 1.0, 12.5]) | st.floats(0.0, 50.0)),
                duration_nominal=draw(st.floats(1.0, 60.0)),
                duration_mean=tuple(means),
                horizontal=draw(horizontal),
                twist=draw(st.booleans()),
                lifts_per_minute=draw(st.sampled_from([0.0, 0.2, 0.5, 1, 3, 9, 12.5]) | st.floats(0.0, 16.0)),
                hours_per_day=draw(st.sampled_from([0.5, 1.0, 2.0, 8.0]) | st.floats(0.0, 24.0)),
                agents=draw(agents),
            )
        )
    return out


weights = st.builds(Weights, st.floats(0.0, 1.0), st.floats(0.0, 1.0), st.floats(0.0, 1.0), st.floats(0.0, 1.0))
schedules = st.builds(
    lambda present, absent: WeightSchedule((WeightRule("human_present", present),), WeightRule(None, absent)),
    weights,
    weights,
)
models = st.builds(
    CostModel,
    terms=st.lists(st.sampled_from(TERMS), unique=True, min_size=1).map(tuple),
    epsilon=st.sampled_from([1e-3, 0.1, 1.0]),
    ergonomics=st.sampled_from(["wisha", "niosh"]),
    duration_agent=st.sampled_from(["robot", "human"]),
)


@st.composite
def states(draw: st.DrawFn, ids: list[str]) -> dict[str, Any]:
    entries: dict[str, Any] = {}
    if draw(st.integers(0, 9)) > 0:  # now and then the backend has not set it yet
        entries["robot_position"] = [draw(coord), draw(coord), draw(height)]
    present = draw(st.booleans())
    entries["human_present"] = present
    if present:
        entries["human_position"] = [draw(coord), draw(coord), draw(height)]
    entries["tasks_done"] = draw(st.lists(st.sampled_from(ids), unique=True)) if ids else []
    entries["task_claims"] = (
        draw(st.dictionaries(st.sampled_from(ids), st.sampled_from(["robot", "human"]))) if ids else {}
    )
    if draw(st.booleans()):
        knee = draw(st.floats(0.3, 0.6))
        waist = knee + draw(st.floats(0.2, 0.6))
        entries["human_landmarks"] = {"knee": knee, "waist": waist, "shoulder": waist + draw(st.floats(0.2, 0.6))}
    return entries


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data(), task_list=tasks(), model=models, schedule=schedules)
def test_evaluator_equals_reference(
    data: st.DataObject, task_list: list[Task], model: CostModel, schedule: WeightSchedule
) -> None:
    ev = CostEvaluator(task_list, model, schedule)
    ids = [t.id for t in task_list]
    for _ in range(3):  # several ticks on one evaluator, so its caches are exercised
        bb = Blackboard()
        for key, value in data.draw(states(ids)).items():
            bb.set(key, value)
        got = ev.evaluate(bb)
        want = reference_evaluate(task_list, model, schedule, bb)
        assert got.weights == want.weights
        assert list(got.task_costs) == list(want.costs)
        assert got.task_costs.to_dict() == pytest.approx(want.costs, rel=1e-9, abs=1e-12)
        for term in TERMS:
            assert got.task_cost_terms[term].to_dict() == pytest.approx(want.terms[term], rel=1e-9, abs=1e-12)
        candidates = data.draw(st.permutations(ids))
        if got.unavailable:  # a weighted term lacks its world input: the costs cannot be compared
            with pytest.raises(CostInputError):
                select(got, candidates)
            continue
        chosen = select(got, candidates)
        expected = reference_select(want, task_list, candidates)
        if chosen != expected:  # only a float tie may differ: then the two costs agree
            assert chosen is not None and expected is not None
            assert got.task_costs[chosen] == pytest.approx(want.costs[expected], rel=1e-9)
        assert len(rank(got, candidates)) == len([c for c in candidates if reference_select(want, task_list, [c])])


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data(), task_list=tasks(), model=models, schedule=schedules)
def test_small_task_path_is_bit_identical_to_numpy(
    data: st.DataObject, task_list: list[Task], model: CostModel, schedule: WeightSchedule
) -> None:
    """The Python-float travel terms for a few tasks give exactly the numpy path's values."""
    small = CostEvaluator(task_list, model, schedule)
    vector = CostEvaluator(task_list, model, schedule)
    vector.small_task_count = 0
    ids = [t.id for t in task_list]
    for _ in range(3):
        state = data.draw(states(ids))
        if data.draw(st.booleans()) and "robot_position" in state:  # 2-D positions: floor-plane distances
            state["robot_position"] = state["robot_position"][:2]
        bbs = (Blackboard(), Blackboard())
        for bb in bbs:
            for key, value in state.items():
                bb.set(key, value)
        a, b = small.evaluate(bbs[0]), vector.evaluate(bbs[1])
        assert a.costs.tobytes() == b.costs.tobytes()
        for term in TERMS:
            assert a.terms[term].tobytes() == b.terms[term].tobytes()
            assert a.raw[term].tobytes() == b.raw[term].tobytes()
