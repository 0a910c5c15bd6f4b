"""The evaluator: hand-computed costs, blackboard outputs, caches, views, selection, errors."""

from __future__ import annotations

import json
import warnings
from collections.abc import Callable

import numpy as np
import pytest

from costbt_dsl.cost import (
    TASK_COST_TERMS,
    TASK_COSTS,
    CostEvaluator,
    CostInputError,
    CostView,
    rank,
    select,
)
from costbt_dsl.cost.reference import reference_evaluate
from costbt_dsl.diagnostics import DiagnosticError, SourceSpan
from costbt_dsl.ir.tasks import CostModel, Task, WeightRule, Weights, WeightSchedule
from costbt_dsl.runtime.blackboard import Blackboard
from costbt_dsl.runtime.trace import json_value

PRESENT = Weights(eta=0.51, rho=0.49, xi=0.6, upsilon=0.35)
ABSENT = Weights(eta=0.0, rho=1.0, xi=0.0, upsilon=0.0)
SCHEDULE = WeightSchedule(
    rules=(WeightRule("human_present", PRESENT, name="present"),),
    default=WeightRule(None, ABSENT, name="absent"),
)
MODEL = CostModel(epsilon=1.0)  # ε = 1 keeps the hand computations short


@pytest.fixture
def three(make_task: Callable[..., Task]) -> list[Task]:
    """Three tasks at the same height 1.2 m (shoulder → waist, close: u = 70 lb = 31.7514659 kg, a = l = 1)."""
    return [
        make_task("A", position=(3.0, 4.0, 1.2), weight=10.0, duration_mean=(("robot", 12.0),)),
        make_task("B", position=(6.0, 8.0, 1.2), weight=5.0, duration_mean=(("robot", 9.0),)),
        make_task("C", position=(6.0, 0.0, 1.2), weight=20.0, duration_mean=(("robot", 14.0),)),
    ]


def _bb(make_bb: Callable[..., Blackboard], **extra: object) -> Blackboard:
    entries: dict[str, object] = {
        "robot_position": [0.0, 0.0, 1.2],
        "human_present": True,
        "human_position": [6, 8, 1.2],
    }
    entries.update(extra)
    return make_bb(**entries)


def test_costs_by_hand(three: list[Task], make_bb: Callable[..., Blackboard]) -> None:
    ev = CostEvaluator(three, MODEL, SCHEDULE)
    bb = _bb(make_bb)
    result = ev.evaluate(bb)
    # R: robot (0, 0, 1.2) → A 5, B 10, C 6; / 10 → 0.5, 1, 0.6
    # H: human (6, 8, 1.2) → A 5, B 0, C 8 m; 1/(d + 1) → 1/6, 1, 1/9; / 1 → same
    # E: u / (w + 1) → u/11, u/6, u/21; / (u/6) → 6/11, 1, 6/21
    # T: nominal 10 s, robot 12, 9, 14 → 0.2, −0.1, 0.4; / 0.4 → 0.5, −0.25, 1
    assert result.terms["R"].tolist() == pytest.approx([0.5, 1.0, 0.6])
    assert result.terms["H"].tolist() == pytest.approx([1 / 6, 1.0, 1 / 9])
    assert result.terms["E"].tolist() == pytest.approx([6 / 11, 1.0, 6 / 21])
    assert result.terms["T"].tolist() == pytest.approx([0.5, -0.25, 1.0])
    # human present → η .51, ρ .49, ξ .6, υ .35
    # C_A = .51/6 + .49·.5 + .6·6/11 + .35·.5 = 0.085 + 0.245 + 0.32727 + 0.175 = 0.83227
    # C_B = .51 + .49 + .6 − .35·.25 = 1.5125
    # C_C = .51/9 + .49·.6 + .6·2/7 + .35 = 0.05667 + 0.294 + 0.17143 + 0.35 = 0.87210
    assert result.costs.tolist() == pytest.approx([0.8322727272727273, 1.5125, 0.8720952380952381])
    assert result.weights == PRESENT and result.rule.name == "present"
    assert select(result, ["A", "B", "C"]) == "A"
    assert rank(result, ["A", "B", "C"]) == ["A", "C", "B"]
    # raw (unnormalized) terms are kept too
    assert result.raw["R"].tolist() == pytest.approx([5.0, 10.0, 6.0])


def test_blackboard_outputs(three: list[Task], make_bb: Callable[..., Blackboard]) -> None:
    ev = CostEvaluator(three, MODEL, SCHEDULE)
    bb = _bb(make_bb, tasks_done=["A"])
    result = ev.evaluate(bb)
    costs = bb.get(TASK_COSTS)
    assert isinstance(costs, CostView) and costs is result.task_costs
    # A is done: no cost; B and C renormalized over the two: R 10, 6 → 1, .6 (max still B); the rest as
    # before → C_B = 1.5125, C_C = 0.87210
    assert dict(costs) == pytest.approx({"B": 1.5125, "C": 0.8720952380952381})
    terms = bb.get(TASK_COST_TERMS)
    assert isinstance(terms, dict) and set(terms) == {"H", "R", "E", "T"}
    assert terms["R"].to_dict() == pytest.approx({"B": 1.0, "C": 0.6})
    assert bb.get("cost_weights") == {"eta": 0.51, "rho": 0.49, "xi": 0.6, "upsilon": 0.35}
    assert select(result, ["A", "B", "C"]) == "C"
    # the trace can serialize the views as it does any mapping
    assert json.loads(json.dumps(json_value(costs))) == pytest.approx({"B": 1.5125, "C": 0.8720952380952381})


def test_write_false_leaves_the_blackboard_alone(three: list[Task], make_bb: Callable[..., Blackboard]) -> None:
    bb = _bb(make_bb)
    CostEvaluator(three, MODEL, SCHEDULE).evaluate(bb, write=False)
    assert bb.get(TASK_COSTS, None) is None


def test_schedule_switches_with_human_presence(three: list[Task], make_bb: Callable[..., Blackboard]) -> None:
    ev = CostEvaluator(three, MODEL, SCHEDULE)
    bb = _bb(make_bb, human_present=False)
    result = ev.evaluate(bb)
    # absent → ρ = 1: costs are the normalized R: 0.5, 1, 0.6; H is 0 everywhere
    assert result.weights == ABSENT
    assert result.costs.tolist() == pytest.approx([0.5, 1.0, 0.6])
    assert result.terms["H"].tolist() == [0.0, 0.0, 0.0]
    bb.set("human_present", True)
    assert ev.evaluate(bb).weights == PRESENT


def test_only_listed_terms_are_used(three: list[Task], make_bb: Callable[..., Blackboard]) -> None:
    ev = CostEvaluator(three, CostModel(terms=("R", "T"), epsilon=1.0), SCHEDULE, check=False)
    result = ev.evaluate(_bb(make_bb))
    assert result.terms["H"].tolist() == [0.0, 0.0, 0.0]
    assert result.terms["E"].tolist() == [0.0, 0.0, 0.0]
    # C = .49 · R + .35 · T = .49·[.5, 1, .6] + .35·[.5, −.25, 1]
    assert result.costs.tolist() == pytest.approx([0.42, 0.4025, 0.644])


def test_done_tasks_get_no_cost(three: list[Task], make_bb: Callable[..., Blackboard]) -> None:
    ev = CostEvaluator(three, MODEL, SCHEDULE)
    bb = _bb(make_bb, tasks_done=["B", "not-a-task"])
    result = ev.evaluate(bb)
    assert list(result.task_costs) == ["A", "C"]
    assert "B" not in result.task_costs and result.cost("B") is None
    with pytest.raises(KeyError):
        result.task_costs["B"]
    for view in result.task_cost_terms.values():
        assert list(view) == ["A", "C"]
    bb.set("tasks_done", ["A", "B", "C"])
    result = ev.evaluate(bb)
    assert len(result.task_costs) == 0 and dict(result.task_costs) == {}
    assert select(result, ["A", "B", "C"]) is None


def test_done_list_changes_incrementally_and_back(three: list[Task], make_bb: Callable[..., Blackboard]) -> None:
    ev = CostEvaluator(three, MODEL, SCHEDULE)
    done: list[str] = []
    bb = _bb(make_bb, tasks_done=done)
    assert list(ev.evaluate(bb).task_costs) == ["A", "B", "C"]
    done.append("B")  # mutated in place, as a backend may do
    assert list(ev.evaluate(bb).task_costs) == ["A", "C"]
    done.append("A")
    assert list(ev.evaluate(bb).task_costs) == ["C"]
    bb.set("tasks_done", ("A",))  # replaced by a shorter tuple (a reset)
    assert list(ev.evaluate(bb).task_costs) == ["B", "C"]
    bb.set("tasks_done", {"C"})
    assert list(ev.evaluate(bb).task_costs) == ["A", "B"]
    bb.set("tasks_done", [])
    assert list(ev.evaluate(bb).task_costs) == ["A", "B", "C"]


def test_old_views_keep_their_tick(three: list[Task], make_bb: Callable[..., Blackboard]) -> None:
    ev = CostEvaluator(three, MODEL, SCHEDULE)
    bb = _bb(make_bb)
    first = ev.evaluate(bb).task_costs
    snapshot = first.to_dict()
    bb.set("robot_position", [6.0, 8.0, 1.2])
    bb.set("tasks_done", ["C"])
    ev.evaluate(bb)
    assert first.to_dict() == snapshot and list(first) == ["A", "B", "C"]
    assert not first.array.flags.writeable


def test_view_is_a_mapping(three: list[Task], make_bb: Callable[..., Blackboard]) -> None:
    view = CostEvaluator(three, MODEL, SCHEDULE).evaluate(_bb(make_bb)).task_costs
    assert len(view) == 3 and list(view) == ["A", "B", "C"]
    assert view == view.to_dict() and view.keys() == {"A", "B", "C"}
    assert view.get("A") == pytest.approx(0.8322727272727273) and view.get("Z", -1.0) == -1.0
    assert 42 not in view and view.get(42) is None  # type: ignore[call-overload]
    assert isinstance(view["A"], float) and "CostView(" in repr(view)
    assert list(view.ids) == ["A", "B", "C"]


def test_human_landmarks_change_the_wisha_term(
    make_task: Callable[..., Task], make_bb: Callable[..., Blackboard]
) -> None:
    tasks = [make_task("hi", position=(1, 0, 1.5), weight=5.0), make_task("lo", position=(2, 0, 0.7), weight=5.0)]
    ev = CostEvaluator(tasks, CostModel(terms=("E",)), WeightSchedule((), WeightRule(None, Weights(0, 0, 1, 0))))
    bb = make_bb()
    # default landmarks: 1.5 above shoulder (65 lb), 0.7 waist → knee (90 lb): raw u / 5.001
    raw = ev.evaluate(bb).raw["E"]
    assert raw.tolist() == pytest.approx([65 * 0.45359237 / 5.001, 90 * 0.45359237 / 5.001])
    bb.set("human_landmarks", {"shoulder": 1.6, "waist": 1.1})  # knee keeps 0.48
    raw = ev.evaluate(bb).raw["E"]
    # 1.5 now shoulder → waist (70 lb); 0.7 still waist → knee (90 lb)
    assert raw.tolist() == pytest.approx([70 * 0.45359237 / 5.001, 90 * 0.45359237 / 5.001])
    bb.set("human_landmarks", (1.8, 1.6, 0.8))  # a tuple: shoulder, waist, knee → 1.5 waist → knee, 0.7 below knee
    assert ev.evaluate(bb).raw["E"].tolist() == pytest.approx([90 * 0.45359237 / 5.001, 70 * 0.45359237 / 5.001])


@pytest.mark.parametrize(
    "landmarks",
    [
        {"shoulder": 1.0, "waist": 1.2},
        {"elbow": 1.2},
        (1.5, 1.0),
        {"knee": -1.0},
        "tall",
        {"waist": True},
        {"shoulder": 1.0e308},
    ],
)
def test_bad_landmarks_raise(three: list[Task], make_bb: Callable[..., Blackboard], landmarks: object) -> None:
    with pytest.raises(CostInputError) as info:
        CostEvaluator(three, MODEL, SCHEDULE).evaluate(_bb(make_bb, human_landmarks=landmarks))
    assert info.value.key == "human_landmarks"


def test_niosh_method(three: list[Task], make_bb: Callable[..., Blackboard]) -> None:
    model = CostModel(ergonomics="niosh", epsilon=1.0)
    ev = CostEvaluator(three, model, SCHEDULE)
    bb = _bb(make_bb)
    result = ev.evaluate(bb)
    # all at V = 120 cm, close (H 9 cm → HM 1), no twist, 0.2/min, 1 h, good: RWL = 23 · (1 − .003·45) = 19.895 kg
    # E = RWL / (w + 1) → 19.895/11, 19.895/6, 19.895/21 → normalized 6/11, 1, 6/21 (as with WISHA here)
    assert result.raw["E"].tolist() == pytest.approx([19.895 / 11, 19.895 / 6, 19.895 / 21])
    assert result.terms["E"].tolist() == pytest.approx([6 / 11, 1.0, 6 / 21])
    bb.set("human_landmarks", "ignored by niosh")
    ev.evaluate(bb)  # NIOSH does not read the landmarks


def test_missing_world_state(three: list[Task], make_bb: Callable[..., Blackboard]) -> None:
    ev = CostEvaluator(three, MODEL, SCHEDULE)
    result = ev.evaluate(make_bb(human_present=True))
    assert result.missing == ("robot_position", "human_position")
    assert result.terms["R"].tolist() == [0.0, 0.0, 0.0] and result.terms["H"].tolist() == [0.0, 0.0, 0.0]
    with pytest.raises(CostInputError) as info:
        CostEvaluator(three, MODEL, SCHEDULE, strict=True).evaluate(make_bb(human_present=True))
    assert info.value.key == "robot_position"


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("robot_position", [1.0, 2.0, 3.0, 4.0]),
        ("robot_position", "0 0 0"),
        ("robot_position", [0.0, float("nan"), 0.0]),
        ("robot_position", ["a", "b", "c"]),
        ("human_present", "maybe"),
        ("human_present", [True]),
        ("human_position", [1.0]),
        ("tasks_done", "A"),
        ("tasks_done", 3),
        ("task_claims", ["A"]),
    ],
)
def test_malformed_world_state_raises(
    three: list[Task], make_bb: Callable[..., Blackboard], key: str, value: object
) -> None:
    with pytest.raises(CostInputError) as info:
        CostEvaluator(three, MODEL, SCHEDULE).evaluate(_bb(make_bb, **{key: value}))
    assert info.value.key == key and key in str(info.value)


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("robot_position", [1.0e308, 1.0e308, 0.8]),
        ("robot_position", np.array([0.0, 1.0e7])),
        ("robot_position", (0.0, -1.0e6 - 1.0, 0.0)),
        ("human_position", [1.0e200, 0.0, 0.0]),
    ],
)
def test_a_position_beyond_the_bound_raises_naming_key_and_bound(
    three: list[Task], make_bb: Callable[..., Blackboard], key: str, value: object
) -> None:
    """Finite but huge coordinates made every cost NaN; now the key and the ±1e6 m bound are named."""
    with pytest.raises(CostInputError) as info:
        CostEvaluator(three, MODEL, SCHEDULE).evaluate(_bb(make_bb, human_present=True, **{key: value}))
    assert info.value.key == key and "within ±1e+06" in str(info.value)


def test_extreme_inputs_give_finite_costs_and_no_numpy_warning(
    make_task: Callable[..., Task], make_bb: Callable[..., Blackboard]
) -> None:
    """Weights 1e308 overflowed the sum (a raw RuntimeWarning, inf costs); every input is now bounded.

    At the bounds (weights 1e6, coordinates ±1e6 m, epsilon 1e-9 m with the worker on a task) the
    costs stay finite and numpy warns of nothing; a weight above the bound is refused (COST032).
    """
    tasks = [make_task("A", position=(1e6, 1e6, 1.2)), make_task("B", position=(-1e6, -1e6, 0.0))]
    top = Weights(eta=1e6, rho=1e6, xi=1e6, upsilon=1e6)
    schedule = WeightSchedule(rules=(), default=WeightRule(None, top, name="top"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ev = CostEvaluator(tasks, CostModel(epsilon=1e-9), schedule)
        result = ev.evaluate(_bb(make_bb, human_position=[1e6, 1e6, 1.2], robot_position=[-1e6, 1e6, 0.0]))
    assert np.isfinite(result.costs).all()
    huge = WeightSchedule(rules=(), default=WeightRule(None, Weights(1e308, 1e308, 0.0, 0.0), name="huge"))
    with pytest.raises(DiagnosticError) as info:
        CostEvaluator(tasks, MODEL, huge)
    assert {d.code for d in info.value.diagnostics} == {"COST032"}


def test_a_position_on_the_bound_is_read(three: list[Task], make_bb: Callable[..., Blackboard]) -> None:
    result = CostEvaluator(three, MODEL, SCHEDULE).evaluate(_bb(make_bb, robot_position=[1.0e6, -1.0e6, 0.0]))
    assert np.isfinite(result.costs).all()


@pytest.mark.parametrize(
    ("value", "present"), [("true", True), ("0", False), (1, True), (0.0, False), (np.bool_(True), True)]
)
def test_human_present_forms(
    three: list[Task], make_bb: Callable[..., Blackboard], value: object, present: bool
) -> None:
    ev = CostEvaluator(three, MODEL, None)
    result = ev.evaluate(_bb(make_bb, human_present=value))
    assert bool(result.raw["H"].any()) is present


def test_planar_robot_position(three: list[Task], make_bb: Callable[..., Blackboard]) -> None:
    result = CostEvaluator(three, MODEL, None).evaluate(_bb(make_bb, robot_position=(0.0, 0.0)))
    assert result.raw["R"].tolist() == pytest.approx([5.0, 10.0, 6.0])


def test_select_ties_claims_and_agents(make_task: Callable[..., Task], make_bb: Callable[..., Blackboard]) -> None:
    tasks = [
        make_task("left", position=(1.0, 0.0, 1.0)),
        make_task("right", position=(-1.0, 0.0, 1.0)),  # the same distance: a tie
        make_task("far", position=(5.0, 0.0, 1.0)),
        make_task("human-only", position=(0.5, 0.0, 1.0), agents=("human",)),
    ]
    ev = CostEvaluator(tasks, CostModel(terms=("R",)), None)
    bb = make_bb(robot_position=[0.0, 0.0, 1.0])
    result = ev.evaluate(bb)
    assert select(result, ["left", "right", "far"]) == "left"
    assert select(result, ["right", "left", "far"]) == "right"  # ties: candidate order
    assert select(result, ["human-only", "far"]) == "far"  # the robot may not do it
    assert select(result, ["human-only", "far"], agent=None) == "human-only"
    assert select(result, ["nope", "far"]) == "far" and select(result, []) is None
    bb.set("task_claims", {"left": "human", "right": "robot"})
    result = ev.evaluate(bb)
    assert select(result, ["left", "right", "far"]) == "right"  # left is the human's
    assert select(result, ["left", "far"], agent="human") == "left"
    assert rank(result, ["far", "left", "right"]) == ["right", "far"]
    candidates = ev.candidates(["left", "right", "far", "unknown"])
    assert select(result, candidates) == "right"
    other = CostEvaluator(tasks, CostModel(terms=("R",)), None)
    assert select(other.evaluate(bb), candidates) == "right"  # a set from another evaluator is resolved again


def test_invalid_document_raises_with_diagnostics(make_task: Callable[..., Task]) -> None:
    with pytest.raises(DiagnosticError) as info:
        CostEvaluator([make_task("a", weight=-1.0), make_task("a")], CostModel(epsilon=0.0), None)
    codes = sorted(d.code for d in info.value.diagnostics)
    assert codes == ["COST001", "COST004", "COST021"]


def test_from_document(three: list[Task], make_bb: Callable[..., Blackboard]) -> None:
    from costbt_dsl.ir.document import Document, Include

    span = SourceSpan("x.xml", 1, 1)
    inc = Document("inc.xml", "4", None, (), (), (), span, tasks=(three[2],), cost_model=CostModel(terms=("T",)))
    main = Document(
        "main.xml",
        "4",
        None,
        (),
        (),
        (Include(path="inc.xml", span=span, document=inc),),
        span,
        tasks=tuple(three[:2]),
        cost_model=MODEL,
        schedule=SCHEDULE,
    )
    ev = CostEvaluator.from_document(main)
    assert ev.ids == ("C", "A", "B") and ev.cost_model is MODEL and ev.schedule is SCHEDULE


def test_empty_document(make_bb: Callable[..., Blackboard]) -> None:
    result = CostEvaluator([], MODEL, SCHEDULE).evaluate(_bb(make_bb))
    assert len(result.task_costs) == 0 and select(result, ["a"]) is None


def test_matches_reference_on_the_paper_schedule(three: list[Task], make_bb: Callable[..., Blackboard]) -> None:
    bb = _bb(make_bb, tasks_done=["B"], task_claims={"A": "human"})
    got = CostEvaluator(three, MODEL, SCHEDULE).evaluate(bb)
    want = reference_evaluate(three, MODEL, SCHEDULE, bb)
    assert got.task_costs.to_dict() == pytest.approx(want.costs)
