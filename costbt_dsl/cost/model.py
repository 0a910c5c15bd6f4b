"""The cost model, evaluated once per root tick: C_i = η·H_i + ρ·R_i + ξ·E_i + υ·T_i (SPEC.md §5).

:class:`CostEvaluator` is built once from the document's tasks, cost model and weight schedule.
It precomputes, as numpy arrays, everything that does not change during a run: the task
positions, the duration term T, the ergonomics inputs (WISHA: the horizontal column and
a·l/(w+ε), the zone lookup waits for the worker's landmarks; NIOSH: the whole E term), and which
agents may do each task. Per root tick, :meth:`CostEvaluator.evaluate` reads the world state from
the blackboard (:mod:`costbt_dsl.cost.world`), chooses the weights (:mod:`.schedule`), computes
R and H for the tasks not yet done in one vectorized step, normalizes each term over those tasks,
sums, and writes:

* ``task_costs``: task id → C_i, only tasks not yet done;
* ``task_cost_terms``: ``"H"``/``"R"``/``"E"``/``"T"`` → task id → normalized value (a term not
  in ``cost_model.terms`` is 0 for every task);
* ``cost_weights``: ``{"eta", "rho", "xi", "upsilon"}`` as the schedule chose them.

``task_costs`` and the four term maps are :class:`CostView` objects: read-only
:class:`collections.abc.Mapping` views over the tick's numpy arrays, not dicts. Building a 10,000-
entry dict per term per tick costs more than the whole vectorized evaluation (see
``bench/bench_cost.py``); a view costs nothing to build, looks a task up in O(1)
(``view["box1"]``, ``"box1" in view``, ``view.get``), iterates in document order, compares equal to
the dict with the same items and turns into one with :meth:`CostView.to_dict` (``dict(view)``
works too). No array is ever written after it is made (they are read-only; the parts that did not
change are shared between ticks), so a view kept from an earlier tick (by the trace, say) keeps
showing that tick's values.

Caches: the set of remaining tasks (and T over it) is recomputed only when ``tasks_done`` changes
(a list that grows is applied incrementally), the WISHA term only when ``human_landmarks``
changes, ξ·E + υ·T only when one of those or ξ, υ change; per tick only R and H are computed.

A missing world input is never a silent zero: when a term with a non-zero weight in this tick's
rule needs an entry that is not set (R: ``robot_position``; H, while ``human_present``:
``human_position``) and tasks remain, the costs cannot be compared. The term is left out of the
sums, the key is in :attr:`CostResult.missing`, and the reason is in :attr:`CostResult.unavailable`
and on the written ``task_costs`` (:attr:`CostView.incomplete`): a cost-ordered node reading it
fails the tick with a run-time error naming the entry (:mod:`costbt_dsl.runtime.cost_nodes`), and
:func:`select` / :func:`rank` raise :class:`~costbt_dsl.cost.world.CostInputError`. A backend
whose world arrives asynchronously waits for the entries first (:meth:`CostEvaluator.missing_inputs`
says which). A term whose weight is 0 this tick needs nothing.

Task claims (``task_claims``) do not change costs: the tasks a human claimed still get costs (and
count in the normalization); :func:`select` and :func:`rank` leave out the tasks claimed by another
agent, as SPEC.md §4 asks of a cost-ordered node's plan.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from costbt_dsl.cost.check import check_cost_document
from costbt_dsl.cost.duration import duration_index_array
from costbt_dsl.cost.niosh import niosh_index_array
from costbt_dsl.cost.schedule import WeightScheduler
from costbt_dsl.cost.tables import NioshTables, WishaTables, niosh_tables, wisha_tables
from costbt_dsl.cost.travel import distances
from costbt_dsl.cost.wisha import Landmarks, WishaArrays, wisha_arrays, wisha_index_array
from costbt_dsl.cost.world import (
    HUMAN_LANDMARKS,
    HUMAN_POSITION,
    HUMAN_PRESENT,
    ROBOT_POSITION,
    CostInputError,
    LastValue,
    parse_landmarks,
    read_bool,
    read_claims,
    read_done,
    read_position,
)
from costbt_dsl.diagnostics import DiagnosticError, Severity
from costbt_dsl.ir.tasks import AGENTS, CostModel, Task, WeightRule, Weights, WeightSchedule
from costbt_dsl.runtime.blackboard import Blackboard

if TYPE_CHECKING:
    from costbt_dsl.ir.document import Document

__all__ = [
    "TASK_COSTS",
    "TASK_COST_TERMS",
    "COST_WEIGHTS",
    "CandidateSet",
    "CostEvaluator",
    "CostResult",
    "CostView",
    "rank",
    "select",
]

TASK_COSTS = "task_costs"
TASK_COST_TERMS = "task_cost_terms"
COST_WEIGHTS = "cost_weights"


def _frozen(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


class CostView(Mapping[str, float]):
    """A read-only mapping task id → value over one tick's arrays (see the module docstring).

    Args:
        index: every task id of the document → its index in the document.
        position: document index → position in ``values`` (-1 for a task that is done).
        ids: the ids of ``values``' entries, in document order (an object array).
        values: one value per remaining task.
        incomplete: why these values cannot be compared (a weighted term's world input is not set;
            see the module docstring), empty when they can.
    """

    __slots__ = ("_index", "_position", "_ids", "_values", "incomplete")

    def __init__(
        self,
        index: Mapping[str, int],
        position: np.ndarray,
        ids: np.ndarray,
        values: np.ndarray,
        incomplete: tuple[str, ...] = (),
    ) -> None:
        self._index = index
        self._position = position
        self._ids = ids
        self._values = values
        self.incomplete = incomplete

    def __getitem__(self, key: str) -> float:
        i = self._index.get(key) if isinstance(key, str) else None
        if i is None:
            raise KeyError(key)
        p = self._position[i]
        if p < 0:
            raise KeyError(key)
        return float(self._values[p])

    def __contains__(self, key: object) -> bool:
        i = self._index.get(key) if isinstance(key, str) else None
        return i is not None and bool(self._position[i] >= 0)

    def get(self, key: str, default: Any = None) -> Any:  # noqa: D102 - Mapping.get, faster
        i = self._index.get(key) if isinstance(key, str) else None
        if i is None:
            return default
        p = self._position[i]
        return default if p < 0 else float(self._values[p])

    def __iter__(self) -> Iterator[str]:
        return iter(self._ids.tolist())

    def __len__(self) -> int:
        return int(self._values.shape[0])

    @property
    def ids(self) -> np.ndarray:
        """The task ids, in document order (read-only object array)."""
        return self._ids

    @property
    def array(self) -> np.ndarray:
        """The values, aligned with :attr:`ids` (read-only)."""
        return self._values

    def to_dict(self) -> dict[str, float]:
        """A plain dict with the same items."""
        return dict(zip(self._ids.tolist(), self._values.tolist(), strict=True))

    def to_json(self) -> dict[str, float | str]:
        """The items as the trace writes them (a non-finite value as its text, e.g. ``"inf"``)."""
        return {
            k: v if math.isfinite(v) else str(v) for k, v in zip(self._ids.tolist(), self._values.tolist(), strict=True)
        }

    def __repr__(self) -> str:
        items = self.to_dict()
        if len(items) > 8:
            head = ", ".join(f"{k!r}: {v!r}" for k, v in list(items.items())[:8])
            return f"CostView({{{head}, … {len(items) - 8} more}})"
        return f"CostView({items!r})"


@dataclass(frozen=True, slots=True)
class CandidateSet:
    """Candidate task ids resolved to document indices once, for repeated :func:`select` calls.

    Build with :meth:`CostEvaluator.candidates`. Ids that are not tasks of the document get index -1
    and are never selected. ``where`` maps a document index to its places among the candidates;
    ``memo`` keeps, between ticks, what depends only on the remaining tasks and the agent.
    """

    ids: tuple[str, ...]
    index: np.ndarray
    owner: object = field(repr=False, compare=False)
    all_known: bool = True
    where: dict[int, list[int]] = field(default_factory=dict, repr=False, compare=False)
    memo: list[Any] = field(default_factory=list, repr=False, compare=False)


@dataclass(frozen=True, slots=True)
class CostResult:
    """One evaluation of the cost model.

    Attributes:
        ids: the remaining (not done) tasks' ids, in document order (object array).
        index: their indices in the document.
        costs: C_i, aligned with ``ids``.
        terms: ``"H"``, ``"R"``, ``"E"``, ``"T"`` → normalized values aligned with ``ids``.
        raw: the same terms before normalization.
        weights: the weights used.
        rule: the schedule rule that chose them (the default rule when none was true).
        task_costs: ``costs`` as a mapping task id → C_i (what is written to the blackboard).
        task_cost_terms: ``terms`` as mappings.
        cost_weights: ``weights`` as ``{"eta", "rho", "xi", "upsilon"}``.
        claims: ``task_claims`` as read.
        missing: blackboard keys a used term needed but that were not set (that term is left out).
        unavailable: of those, the keys of terms weighted non-zero this tick while tasks remain: the
            costs cannot be compared (see the module docstring).
        schedule_errors: ``(rule index, message)`` of conditions that failed (taken as false).
        position: document index → position in ``ids`` (-1: done).
    """

    ids: np.ndarray
    index: np.ndarray
    costs: np.ndarray
    terms: dict[str, np.ndarray]
    raw: dict[str, np.ndarray]
    weights: Weights
    rule: WeightRule
    task_costs: CostView
    task_cost_terms: dict[str, CostView]
    cost_weights: dict[str, float]
    claims: Mapping[str, str]
    missing: tuple[str, ...]
    schedule_errors: tuple[tuple[int, str], ...]
    position: np.ndarray
    evaluator: CostEvaluator = field(repr=False)
    unavailable: tuple[str, ...] = ()

    def cost(self, task_id: str) -> float | None:
        """C_i of ``task_id``, or None when it is done or unknown."""
        return self.task_costs.get(task_id)


@dataclass(slots=True)
class _Remaining:
    """Everything that depends only on which tasks are done (rebuilt when ``tasks_done`` changes)."""

    index: np.ndarray
    position: np.ndarray
    ids: np.ndarray
    coordinates: np.ndarray
    zeros: np.ndarray
    t_raw: np.ndarray
    t_norm: np.ndarray
    e_key: object = None
    e_raw: np.ndarray | None = None
    e_norm: np.ndarray | None = None
    static_key: object = None
    static: np.ndarray | None = None
    #: The remaining tasks' positions as Python floats, for :func:`_travel_small`.
    points: tuple[tuple[float, float, float], ...] = ()


@dataclass(frozen=True, slots=True)
class _Need:
    """A world input this tick's costs need: the blackboard key, the term, its weight's name and value."""

    key: str
    term: str
    weight: str
    value: float

    def reason(self) -> str:
        """What the costs lack, for a run-time error."""
        return (
            f"term {self.term} ({self.weight} = {self.value:g}) needs blackboard entry '{self.key}', which is not set"
        )


#: Up to this many remaining tasks the travel terms are computed with Python floats: numpy's fixed
#: cost per call dominates for a handful of tasks (the paper's cells have four). Both ways give
#: bit-identical values (the same operations in the same order); a test checks it.
SMALL_TASK_COUNT = 16


def _travel_small(
    points: tuple[tuple[float, float, float], ...], point: np.ndarray, epsilon: float | None
) -> tuple[np.ndarray, np.ndarray]:
    """(raw, normalised) R (``epsilon`` None) or H of a few tasks; the same values as the numpy path."""
    p = point.tolist()
    if len(p) == 3:
        px, py, pz = p
        raw = [math.sqrt((x - px) * (x - px) + (y - py) * (y - py) + (z - pz) * (z - pz)) for x, y, z in points]
    else:
        px, py = p
        raw = [math.sqrt((x - px) * (x - px) + (y - py) * (y - py)) for x, y, _z in points]
    if epsilon is not None:
        raw = [1.0 / (d + epsilon) for d in raw]
    scale = max(raw)
    norm = [v / scale for v in raw] if scale != 0.0 else [0.0] * len(raw)
    return _frozen(np.array(raw)), _frozen(np.array(norm))


def _normalized(raw: np.ndarray, zeros: np.ndarray, nonnegative: bool = False) -> np.ndarray:
    """``raw / max |raw|`` (``zeros`` when that is 0 or there are no tasks); see :mod:`.normalize`."""
    if raw.size == 0:
        return zeros
    scale = float(raw.max() if nonnegative else np.abs(raw).max())
    if scale == 0.0:
        return zeros
    result: np.ndarray = raw / scale
    return result


class CostEvaluator:
    """The cost model of one document, ready to evaluate every root tick.

    Args:
        tasks: the tasks, in document order.
        cost_model: which terms, ε, ergonomics method, duration agent (default ``CostModel()``).
        schedule: the weight schedule (None: constant ``Weights()``, ρ = 1).
        enums: the tree's scripting enums, for the schedule's conditions.
        wisha: WISHA tables (default: the shipped ``wisha_tables.json``).
        niosh: NIOSH tables (default: the shipped ``niosh_tables.json``).
        destination_height: the height (m) objects are put down at (the box), for NIOSH's D;
            None: D at its minimum, DM = 1.
        landmarks: the worker's landmarks when ``human_landmarks`` is not on the blackboard
            (default: the tables' 1.41 / 1.03 / 0.48 m).
        known_agents: the agent names tasks may use.
        strict: raise :class:`~costbt_dsl.cost.world.CostInputError` for a missing world-state
            entry and ScriptRuntimeError for a failing condition, instead of 0 / false.
        check: run :func:`~costbt_dsl.cost.check.check_cost_document` first.

    Raises:
        DiagnosticError: ``check`` found errors (every diagnostic, errors and warnings, is attached).
    """

    def __init__(
        self,
        tasks: Sequence[Task],
        cost_model: CostModel | None = None,
        schedule: WeightSchedule | None = None,
        *,
        enums: Mapping[str, int] | None = None,
        wisha: WishaTables | None = None,
        niosh: NioshTables | None = None,
        destination_height: float | None = None,
        landmarks: Landmarks | None = None,
        known_agents: Sequence[str] = AGENTS,
        strict: bool = False,
        check: bool = True,
    ) -> None:
        self.tasks: tuple[Task, ...] = tuple(tasks)
        self.cost_model = cost_model if cost_model is not None else CostModel()
        self.schedule = schedule
        self.strict = strict
        if check:
            diagnostics = check_cost_document(self.tasks, self.cost_model, schedule, tuple(known_agents), enums=enums)
            errors = [d for d in diagnostics if d.severity is Severity.ERROR]
            if errors:
                raise DiagnosticError(errors + [d for d in diagnostics if d.severity is not Severity.ERROR])
        self.wisha_tables = wisha if wisha is not None else wisha_tables()
        self.niosh_tables = niosh if niosh is not None else niosh_tables()
        self.default_landmarks = landmarks if landmarks is not None else Landmarks(*self.wisha_tables.default_landmarks)
        self.ids: tuple[str, ...] = tuple(t.id for t in self.tasks)
        self.index: dict[str, int] = {tid: i for i, tid in enumerate(self.ids)}
        n = len(self.tasks)
        self._ids = _frozen(np.array(self.ids, dtype=object).reshape(n))
        self.positions = _frozen(np.array([t.position for t in self.tasks], dtype=np.float64).reshape(n, 3))
        self.epsilon = float(self.cost_model.epsilon)
        used = set(self.cost_model.terms)
        self._use_h, self._use_r, self._use_e, self._use_t = ("H" in used, "R" in used, "E" in used, "T" in used)
        self._t_raw = _frozen(duration_index_array(self.tasks, self.cost_model.duration_agent))
        self._wisha: WishaArrays | None = None
        self._e_static: np.ndarray | None = None
        if self.cost_model.ergonomics == "niosh":
            self._e_static = _frozen(niosh_index_array(self.tasks, self.epsilon, self.niosh_tables, destination_height))
        else:
            self._wisha = wisha_arrays(self.tasks, self.epsilon, self.wisha_tables)
        self._e_key: object = None
        self._e_all: np.ndarray | None = None
        self._allowed: dict[str, np.ndarray] = {}
        self.scheduler = WeightScheduler(schedule, enums, strict=strict)
        self._done_seen: list[Any] = []
        self._done_mask = np.zeros(n, dtype=bool)
        self._remaining = self._build_remaining()
        self._last_landmarks = LastValue()
        #: Remaining-task counts up to which the travel terms use Python floats (0: always numpy).
        self.small_task_count = SMALL_TASK_COUNT

    @classmethod
    def from_document(cls, document: Document, **options: Any) -> CostEvaluator:
        """The evaluator of a document with its includes: every task, the last cost model and
        schedule given (the main file's wins over its includes', as a later tree definition does).

        Args:
            document: the loaded document.
            **options: passed to the constructor.
        """
        docs = document.all_documents()
        cost_model = next((d.cost_model for d in reversed(docs) if d.cost_model is not None), None)
        schedule = next((d.schedule for d in reversed(docs) if d.schedule is not None), None)
        return cls(document.task_list(), cost_model, schedule, **options)

    # -- static parts -----------------------------------------------------------------------
    def allowed(self, agent: str) -> np.ndarray:
        """Boolean array: may ``agent`` do each task (cached)."""
        mask = self._allowed.get(agent)
        if mask is None:
            mask = _frozen(np.fromiter((agent in t.agents for t in self.tasks), dtype=bool, count=len(self.tasks)))
            self._allowed[agent] = mask
        return mask

    def candidates(self, ids: Iterable[str]) -> CandidateSet:
        """Resolve candidate ids once, for repeated :func:`select` / :func:`rank` calls."""
        ids = tuple(ids)
        index = np.fromiter((self.index.get(i, -1) for i in ids), dtype=np.intp, count=len(ids))
        where: dict[int, list[int]] = {}
        for k, i in enumerate(index.tolist()):
            where.setdefault(i, []).append(k)
        return CandidateSet(ids, _frozen(index), self, bool((index >= 0).all()), where)

    def _e_all_for(self, landmarks: Landmarks) -> np.ndarray:
        """E of every task: NIOSH's static array, or WISHA's for these landmarks (cached)."""
        if self._wisha is None:
            return self._e_static if self._e_static is not None else np.zeros(len(self.tasks))
        if self._e_all is None or self._e_key != landmarks:
            self._e_all = _frozen(wisha_index_array(self._wisha, landmarks))
            self._e_key = landmarks
        return self._e_all

    # -- the remaining tasks --------------------------------------------------------------
    def _build_remaining(self) -> _Remaining:
        index = np.flatnonzero(~self._done_mask)
        k = index.size
        position = np.full(len(self.tasks), -1, dtype=np.intp)
        position[index] = np.arange(k, dtype=np.intp)
        zeros = _frozen(np.zeros(k))
        t_raw = _frozen(self._t_raw[index])
        return _Remaining(
            index=_frozen(index),
            position=_frozen(position),
            ids=_frozen(self._ids[index]),
            coordinates=_frozen(np.ascontiguousarray(self.positions[index].T)),
            zeros=zeros,
            t_raw=t_raw,
            t_norm=_frozen(_normalized(t_raw, zeros)),
            points=tuple((float(x), float(y), float(z)) for x, y, z in self.positions[index].tolist()),
        )

    def _mark(self, ids: Iterable[Any]) -> bool:
        changed = False
        mask = self._done_mask
        get = self.index.get
        for tid in ids:
            i = get(tid) if isinstance(tid, str) else None
            if i is not None and not mask[i]:
                mask[i] = True
                changed = True
        return changed

    def _remaining_for(self, done: Sequence[str] | Iterable[str]) -> _Remaining:
        seq = done if isinstance(done, list) else list(done)
        prev = self._done_seen
        n_prev = len(prev)
        if len(seq) == n_prev and seq == prev:
            return self._remaining
        if len(seq) > n_prev and seq[:n_prev] == prev:
            changed = self._mark(seq[n_prev:])
        else:
            self._done_mask[:] = False
            self._mark(seq)
            changed = True
        self._done_seen = list(seq)
        if changed:
            self._remaining = self._build_remaining()
        return self._remaining

    def _e_terms(self, rem: _Remaining, landmarks: Landmarks) -> tuple[np.ndarray, np.ndarray]:
        key = landmarks if self._e_static is None else None
        if rem.e_raw is None or rem.e_norm is None or rem.e_key != key:
            e_raw = _frozen(self._e_all_for(landmarks)[rem.index])
            rem.e_raw = e_raw
            rem.e_norm = _frozen(_normalized(e_raw, rem.zeros, nonnegative=True))
            rem.e_key = key
        return rem.e_raw, rem.e_norm

    def _static_costs(self, rem: _Remaining, w: Weights, e: np.ndarray, t: np.ndarray) -> np.ndarray:
        """ξ·E + υ·T, cached while the remaining tasks, the landmarks and ξ, υ stay the same.

        The cache key holds ``e`` and ``t`` themselves, so the identity test cannot be fooled by a
        reused ``id``.
        """
        key = rem.static_key
        static = rem.static
        if static is not None and isinstance(key, tuple) and key[:2] == (w.xi, w.upsilon):
            if key[2] is e and key[3] is t:
                return static
        static = rem.zeros
        for weight, term in ((w.xi, e), (w.upsilon, t)):
            if weight != 0.0 and term is not rem.zeros:
                static = term * weight if static is rem.zeros else static + term * weight
        if static is not rem.zeros:
            _frozen(static)
        rem.static, rem.static_key = static, (w.xi, w.upsilon, e, t)
        return static

    # -- per tick ---------------------------------------------------------------------------
    def _missing(self, key: str, missing: list[str], need: _Need | None, unavailable: list[_Need]) -> None:
        if self.strict:
            raise CostInputError(key, "not set on the blackboard")
        missing.append(key)
        if need is not None:
            unavailable.append(need)

    def _needs(self, w: Weights, rem: _Remaining, human_present: bool) -> list[_Need]:
        """The world inputs this tick's costs need: a used term, weighted non-zero, with tasks left."""
        if not rem.index.size:
            return []
        needs = []
        if self._use_r and w.rho != 0.0:
            needs.append(_Need(ROBOT_POSITION, "R", "rho", w.rho))
        if self._use_h and w.eta != 0.0 and human_present:
            needs.append(_Need(HUMAN_POSITION, "H", "eta", w.eta))
        return needs

    def missing_inputs(self, bb: Blackboard) -> tuple[str, ...]:
        """The blackboard entries this tick's costs need (see the module docstring) that are not set.

        For a backend to wait for before the tick; an empty tuple when the costs can be computed.

        Raises:
            CostInputError: a world-state entry has the wrong shape or type.
        """
        w = self.scheduler.choose(bb).weights
        rem = self._remaining_for(read_done(bb))
        needs = self._needs(w, rem, read_bool(bb, HUMAN_PRESENT))
        return tuple(n.key for n in needs if read_position(bb, n.key) is None)

    def _landmarks(self, bb: Blackboard) -> Landmarks:
        """``human_landmarks`` (parsed once per value the backend stores, see :class:`LastValue`)."""
        value = bb.get(HUMAN_LANDMARKS, None)
        hit, parsed = self._last_landmarks.get(value)
        if hit:
            return parsed  # type: ignore[return-value]
        landmarks = parse_landmarks(value, self.default_landmarks)
        self._last_landmarks.remember(value, landmarks)
        return landmarks

    def evaluate(self, bb: Blackboard, *, write: bool = True) -> CostResult:
        """Evaluate the cost model on ``bb`` (the root blackboard) for this tick.

        Args:
            bb: the root blackboard with the world state.
            write: also write ``task_costs``, ``task_cost_terms`` and ``cost_weights`` to ``bb``.

        Returns:
            The costs, terms, weights and views of this tick.

        Raises:
            CostInputError: a world-state entry has the wrong shape or type (or, with
                ``strict``, is missing).
        """
        choice = self.scheduler.choose(bb)
        w = choice.weights
        rem = self._remaining_for(read_done(bb))
        zeros = rem.zeros
        missing: list[str] = []
        unavailable: list[_Need] = []
        human_present = read_bool(bb, HUMAN_PRESENT)
        needs = {n.key: n for n in self._needs(w, rem, human_present)}
        h_raw = h = r_raw = r = e_raw = e = t_raw = t = zeros
        if self._use_r:
            robot = read_position(bb, ROBOT_POSITION)
            if robot is None:
                self._missing(ROBOT_POSITION, missing, needs.get(ROBOT_POSITION), unavailable)
            elif 0 < rem.index.size <= self.small_task_count:
                r_raw, r = _travel_small(rem.points, robot, None)
            elif rem.index.size:
                r_raw = distances(rem.coordinates, robot)
                r = _normalized(r_raw, zeros, nonnegative=True)
        if self._use_h and human_present:
            human = read_position(bb, HUMAN_POSITION)
            if human is None:
                self._missing(HUMAN_POSITION, missing, needs.get(HUMAN_POSITION), unavailable)
            elif 0 < rem.index.size <= self.small_task_count:
                h_raw, h = _travel_small(rem.points, human, self.epsilon)
            elif rem.index.size:
                h_raw = 1.0 / (distances(rem.coordinates, human) + self.epsilon)
                h = _normalized(h_raw, zeros, nonnegative=True)
        if self._use_e:
            landmarks = self._landmarks(bb) if self._e_static is None else self.default_landmarks
            e_raw, e = self._e_terms(rem, landmarks)
        if self._use_t:
            t_raw, t = rem.t_raw, rem.t_norm
        costs = self._static_costs(rem, w, e, t)
        for weight, term in ((w.rho, r), (w.eta, h)):
            if weight != 0.0 and term is not zeros:
                scaled = term * weight
                if costs is not zeros:
                    scaled += costs
                costs = scaled
        _frozen(costs)  # may be the cached static part or zeros: read-only, shared, never written
        for arr in (h, r, h_raw, r_raw):
            if arr is not zeros:
                _frozen(arr)
        terms = {"H": h, "R": r, "E": e, "T": t}
        index, position, ids = self.index, rem.position, rem.ids
        task_costs = CostView(index, position, ids, costs, tuple(n.reason() for n in unavailable))
        term_views = {name: CostView(index, position, ids, arr) for name, arr in terms.items()}
        cost_weights = w.as_dict()
        claims = read_claims(bb)
        if write:
            bb.set(TASK_COSTS, task_costs)
            bb.set(TASK_COST_TERMS, term_views)
            bb.set(COST_WEIGHTS, cost_weights)
        return CostResult(
            ids=ids,
            index=rem.index,
            costs=costs,
            terms=terms,
            raw={"H": h_raw, "R": r_raw, "E": e_raw, "T": t_raw},
            weights=w,
            rule=choice.rule,
            task_costs=task_costs,
            task_cost_terms=term_views,
            cost_weights=cost_weights,
            claims=claims,
            missing=tuple(missing),
            schedule_errors=choice.errors,
            position=position,
            evaluator=self,
            unavailable=tuple(n.key for n in unavailable),
        )


def _candidate_costs(
    result: CostResult, candidates: CandidateSet | Iterable[str], agent: str | None
) -> tuple[tuple[str, ...], np.ndarray]:
    if result.unavailable:
        raise CostInputError(result.unavailable[0], "; ".join(result.task_costs.incomplete))
    ev = result.evaluator
    if not (isinstance(candidates, CandidateSet) and candidates.owner is ev):
        candidates = ev.candidates(candidates.ids if isinstance(candidates, CandidateSet) else candidates)
    ids, gidx = candidates.ids, candidates.index
    if not ids or result.costs.size == 0:
        return ids, np.full(len(ids), np.inf)
    memo = candidates.memo  # [position array, agent, pos, ok] of the last call
    if memo and memo[0] is result.position and memo[1] == agent:
        pos, ok = memo[2], memo[3]
    else:  # the remaining tasks changed (or the agent): recompute what does not depend on the tick
        pos = result.position[gidx]  # index -1 (an unknown id) reads the last task: masked below
        ok = pos >= 0
        if not candidates.all_known:
            ok &= gidx >= 0
        if agent is not None:
            ok &= ev.allowed(agent)[gidx]
        memo[:] = [result.position, agent, _frozen(pos), _frozen(ok)]
    claims = result.claims
    if agent is not None and claims:
        index, where = ev.index, candidates.where
        taken = [k for t, who in claims.items() if who != agent and t in index for k in where.get(index[t], ())]
        if taken:
            ok = ok.copy()
            ok[taken] = False
    return ids, np.where(ok, result.costs[pos], np.inf)


def select(result: CostResult, candidates: CandidateSet | Iterable[str], agent: str | None = "robot") -> str | None:
    """The candidate with the least cost; ties go to the earlier candidate.

    Candidates that are done, not tasks of the document, not doable by ``agent`` or claimed by
    another agent (``task_claims``) are skipped; ``agent=None`` skips only the first two kinds.

    Args:
        result: this tick's :class:`CostResult`.
        candidates: task ids in priority order (a node's children order), or a :class:`CandidateSet`.
        agent: the agent choosing (``robot``), or None.

    Returns:
        The chosen task id, or None when no candidate qualifies.

    Raises:
        CostInputError: the costs cannot be compared: a weighted term's world input is not set
            (:attr:`CostResult.unavailable`).
    """
    ids, cost = _candidate_costs(result, candidates, agent)
    if not ids:
        return None
    i = int(np.argmin(cost))
    return ids[i] if np.isfinite(cost[i]) else None


def rank(result: CostResult, candidates: CandidateSet | Iterable[str], agent: str | None = "robot") -> list[str]:
    """The qualifying candidates (see :func:`select`) by ascending cost, ties in candidate order: a plan.

    Raises:
        CostInputError: as :func:`select`.
    """
    ids, cost = _candidate_costs(result, candidates, agent)
    order = np.argsort(cost, kind="stable")
    return [ids[i] for i in order.tolist() if np.isfinite(cost[i])]
