"""The paper's cost-ordered controls: ``SequenceCosts`` (Algorithm 2, →$) and ``FallbackCosts`` (SPEC §4).

Both nodes name one task per child (``tasks="a;b;c"``, in child order) and order their children by
the cost of those tasks (``costs``, default ``{task_costs}``, which the engine's cost model writes
before every root tick; SPEC §5). Every tick the node ticks, it reads the costs again and sorts the
*pending* tasks ascending (ties: lower child index); that order is the node's **plan**, and a
``plan`` event (``node``, ``path``, ``order``) is sent to ``ctx.events`` whenever it differs from
the plan this node last sent.

Each tick, in order:

1. **The world**, from the root blackboard (SPEC §5): a task listed in ``tasks_done`` was finished
   by someone, so it is treated exactly as if its child had returned SUCCESS, without ticking it (a
   RUNNING child of such a task is halted first): in ``SequenceCosts`` it counts as done, in
   ``FallbackCosts`` the node succeeds at once. A task that ``task_claims`` gives to an agent other
   than ``"robot"`` (and that is not done) is *held by that agent*: it is left out of the plan and
   not ticked (a RUNNING child of it is halted: the robot leaves the task to the human), but it is
   not done either, so the node cannot finish while it waits for it. The claim is read again every
   tick: when it is withdrawn the task is pending again and the robot may do it; when the task
   shows up in ``tasks_done`` it is done. So a ``SequenceCosts`` whose remaining tasks are all held
   by others returns RUNNING (with no child running) until they are done by anyone — the paper's
   "the overall sequence completes when all tasks are done"; a ``FallbackCosts`` whose untried
   alternatives are all held likewise waits for one of them to be done.
2. **The plan**: the remaining tasks (not done, not held) sorted by cost. A pending task without a
   cost (or with a cost that is not a number, or NaN) is a :class:`NodeRuntimeError` that names the
   task, the node and its source location. Tasks that are done or held need no cost (the cost
   model gives done tasks none). Costs that cannot be compared because a world input of a weighted
   term is not set (``task_costs.incomplete``, see :mod:`costbt_dsl.cost.model`: R without
   ``robot_position``, H without ``human_position`` while the human is present) are a
   :class:`NodeRuntimeError` too, naming the entry, never a plan made on a silent zero.
3. **The running child** (the one that returned RUNNING on the previous tick) is ticked again —
   unless ``replan`` is true and the cheapest *other* pending task is cheaper than it by strictly
   more than ``hysteresis`` (``cost(running) - cost(best) > hysteresis``; exactly at the threshold
   there is no switch). Then the running child is halted (``reset()``: its ``halt()`` and
   ``_onHalted`` run), its task is pending again (it may be started again from scratch later, also
   in the same tick), and the cheaper one is started.
4. **The rest of the plan**, in order, in the same tick. ``SequenceCosts``: RUNNING → RUNNING;
   SUCCESS or SKIPPED → the task is done, go on; FAILURE → reset all children, forget progress,
   FAILURE. When every task is done: reset all, SUCCESS (SKIPPED when every child was skipped).
   ``FallbackCosts`` mirrors it: FAILURE or SKIPPED → go on with the next cheapest; SUCCESS →
   reset all, SUCCESS; every child failed (or was skipped) → reset all, FAILURE (SKIPPED when all
   were skipped).

Like BT.CPP's Sequence and Fallback (``controls.py``): completed children keep their status until
the node finishes; the node's own status is set RUNNING before it ticks children, so one that
returns SKIPPED keeps RUNNING stored and is later halted by its parent; ``halt()`` halts the
running child, resets the others and forgets all progress (the last *emitted* plan is kept, so a
new run that plans the same order emits nothing). The nodes never yield (no wake-up), so both tick
modes behave the same.

Ports are read like the built-ins read theirs: a literal once, at construction (``tasks`` is
checked there: one task id per child, no duplicates, no empty ids; ``hysteresis`` ≥ 0), a
``{key}`` on every tick. ``costs`` may be any mapping (only ``.get`` is used, so a numpy-backed
view works) or a ``json:{...}`` literal; ``tasks`` from the blackboard may be a ``;``-separated
string or a list of ids.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from typing import Any, ClassVar

from costbt_dsl.runtime.blackboard import EMPTY
from costbt_dsl.runtime.controls_base import BuiltinControl
from costbt_dsl.runtime.node import Port, RuntimeNode
from costbt_dsl.runtime.status import FAILURE, RUNNING, SKIPPED, SUCCESS

#: The agent id of the robot this tree drives; tasks claimed by anyone else are left to them.
ROBOT_AGENT = "robot"
#: Root blackboard entry: task id → agent id of the agent that took the task.
CLAIMS_KEY = "task_claims"
#: Root blackboard entry: the task ids finished by anyone.
DONE_KEY = "tasks_done"


def split_tasks(text: str) -> list[str]:
    """Split a ``;``-separated task list (spaces around ids ignored, one trailing ``;`` allowed)."""
    ids = [t.strip() for t in text.split(";")]
    if len(ids) > 1 and ids[-1] == "":
        ids.pop()
    return ids


class _CostOrderedControl(BuiltinControl):
    """The shared tick of SequenceCosts and FallbackCosts; see the module docstring.

    Subclasses set :attr:`go_on` (the child status that moves on to the next cheapest child) and
    :attr:`stop_with` (the child status that ends the node with it).
    """

    go_on: ClassVar[int] = SUCCESS
    stop_with: ClassVar[int] = FAILURE

    def setup(self) -> None:
        """Set up this node's own state."""
        super().setup()
        n = self._n
        #: Per child: done in this run (go_on, SKIPPED, or — SequenceCosts — done by someone).
        self._closed = [False] * n
        self._nclosed = 0
        self._skipped = 0
        #: The child that returned RUNNING on the last tick, or -1.
        self._running = -1
        #: Scratch: the cost of each pending child this tick (the sort key).
        self._cost = [0.0] * n
        #: The plan (child indices) this node last emitted; None before the first.
        self._last_plan: list[int] | None = None

        # tasks: literal → checked now; {key} → read and checked every tick (parse cached).
        self._tasks_port = self.ports.get("tasks")
        self._tasks: tuple[str, ...] | None = None
        self._tasks_src: object = EMPTY
        self._tasks_last: tuple[str, ...] | None = None
        if self._tasks_port is None or not self._tasks_port.is_set:
            raise self.fail(f"{self._who()}: port 'tasks' is required (one task id per child)")
        if self._tasks_port.is_literal:
            self._tasks = self._check_tasks(split_tasks(str(self._tasks_port.value)), self._who())

        # costs: a json:{...} literal is parsed now; any other literal cannot be a map.
        self._costs_port = self.ports.get("costs")
        self._costs_literal: Any = None
        if self._costs_port is not None and self._costs_port.is_literal:
            self._costs_literal = self._parse_costs_literal(self._costs_port.value)

        replan = self.ports.get("replan")
        self._replan_port: Port | None = None
        self._replan_literal = False
        if replan is not None and replan.is_set:
            if replan.is_literal:
                self._replan_literal = bool(replan.value)
            else:
                self._replan_port = replan

        hysteresis = self.ports.get("hysteresis")
        self._hysteresis_port: Port | None = None
        self._hysteresis_literal = 0.0
        if hysteresis is not None and hysteresis.is_set:
            if hysteresis.is_literal:
                self._hysteresis_literal = self._check_hysteresis(hysteresis.value, self._who())
            else:
                self._hysteresis_port = hysteresis

    # -- state --------------------------------------------------------------------------------
    def clear(self) -> None:
        """Forget the progress of the current run (done tasks, skip count, running child)."""
        closed = self._closed
        for i in range(self._n):
            closed[i] = False
        self._nclosed = 0
        self._skipped = 0
        self._running = -1

    def _stop(self, status: int) -> int:
        """End the run with ``status`` (``stop_with``, or SUCCESS for a Fallback task done by someone)."""
        self._reset_all()
        self.clear()
        self.status = status
        return status

    def _finish(self) -> int:
        """Every task is done: reset all; SKIPPED if every child was skipped, else ``go_on``."""
        all_skipped = self._skipped == self._n
        self._reset_all()
        self.clear()
        if all_skipped:
            return SKIPPED
        st = self.go_on
        self.status = st
        return st

    # -- the tick -----------------------------------------------------------------------------
    def execute_tick(self) -> int:
        """One tick: read the world and the costs, plan, tick the running or the cheapest child."""
        tasks = self._tasks if self._tasks is not None else self._read_tasks()
        self.status = RUNNING
        root = self.ctx.root_blackboard
        claims: Any = root.get(CLAIMS_KEY, None)
        finished: Any = root.get(DONE_KEY, None)
        if isinstance(finished, str):
            finished = split_tasks(finished)
        claimed_by = None
        if claims is not None:
            claimed_by = getattr(claims, "get", None)
            if claimed_by is None:
                raise self.fail(f"{self._where()}: '{CLAIMS_KEY}' must be a map task id -> agent id")
        closed = self._closed
        running = self._running
        sequence = self.go_on == SUCCESS
        pending: list[int] = []

        # 1. the world: tasks done by anyone, tasks held by another agent.
        i = -1
        for tid in tasks:
            i += 1
            if finished is not None and tid in finished:
                if sequence:
                    if not closed[i]:
                        if i == running:
                            self._reset_child(i)
                            running = self._running = -1
                        closed[i] = True
                        self._nclosed += 1
                    continue
                return self._stop(SUCCESS)
            if closed[i]:
                continue
            if claimed_by is not None:
                agent = claimed_by(tid)
                if agent and agent != ROBOT_AGENT:
                    if i == running:
                        self._reset_child(i)
                        running = self._running = -1
                    continue
            pending.append(i)

        # 2. the plan.
        cost = self._cost
        if pending:
            self._read_costs(tasks, pending)
            if len(pending) > 1:
                pending.sort(key=cost.__getitem__)  # stable: equal costs keep the lower index first
        events = self.ctx.events
        if events is not None and pending != self._last_plan:
            self._last_plan = pending
            events("plan", node=self.name, path=self.path, order=[tasks[j] for j in pending])

        # 3. the running child, unless a cheaper one takes over.
        ticks = self._ticks
        go_on = self.go_on
        if running >= 0:
            if self._replan():
                best = pending[0] if pending[0] != running else (pending[1] if len(pending) > 1 else -1)
                if best >= 0 and cost[running] - cost[best] > self._hysteresis():
                    self._reset_child(running)
                    running = self._running = -1
            if running >= 0:
                st = ticks[running]()
                if st == RUNNING:
                    return RUNNING
                self._running = -1
                if st == go_on:
                    closed[running] = True
                    self._nclosed += 1
                elif st == SKIPPED:
                    closed[running] = True
                    self._nclosed += 1
                    self._skipped += 1
                elif st == self.stop_with:
                    return self._stop(st)
                else:
                    raise self._bad_status(running, st)

        # 4. the rest of the plan, cheapest first, in this tick.
        for j in pending:
            if closed[j]:
                continue
            st = ticks[j]()
            if st == RUNNING:
                self._running = j
                return RUNNING
            if st == go_on:
                closed[j] = True
                self._nclosed += 1
            elif st == SKIPPED:
                closed[j] = True
                self._nclosed += 1
                self._skipped += 1
            elif st == self.stop_with:
                return self._stop(st)
            else:
                raise self._bad_status(j, st)
        if self._nclosed == self._n:
            return self._finish()
        return RUNNING  # what is left is held by other agents: wait for them

    # -- ports --------------------------------------------------------------------------------
    def _who(self) -> str:
        """``SequenceCosts 'name'`` for build-time messages (the lowering adds the location)."""
        return f"{self.id} '{self.name}'"

    def _where(self) -> str:
        """``SequenceCosts 'name' at file:line:col`` for run-time messages."""
        at = f" at {self.span}" if self.span is not None else ""
        return f"{self.id} '{self.name}'{at}"

    def _check_tasks(self, ids: Sequence[str], where: str) -> tuple[str, ...]:
        """Validate a task list against the children: one id per child, non-empty, unique."""
        if len(ids) != self._n:
            raise self.fail(
                f"{where}: 'tasks' names {len(ids)} task(s) ({';'.join(ids)!r}) but the node has "
                f"{self._n} child(ren); give one task id per child, in child order"
            )
        seen: set[str] = set()
        for k, tid in enumerate(ids):
            if not tid:
                raise self.fail(f"{where}: 'tasks' has an empty task id at position {k + 1}")
            if tid in seen:
                raise self.fail(f"{where}: task id '{tid}' appears more than once in 'tasks'")
            seen.add(tid)
        return tuple(ids)

    def _read_tasks(self) -> tuple[str, ...]:
        """The task ids of a ``{key}`` ``tasks`` port (parsed again only when the entry's value changed)."""
        port = self._tasks_port
        assert port is not None
        e = port.entry()
        if e is None or e.value is EMPTY:
            raise self.fail(f"{self._where()}: port 'tasks': blackboard entry '{port.key}' is not set")
        value = e.value
        cached = self._tasks_src
        if value is cached or (isinstance(value, str) and isinstance(cached, str) and value == cached):
            assert self._tasks_last is not None
            return self._tasks_last
        if isinstance(value, str):
            ids = split_tasks(value)
        elif isinstance(value, list | tuple):
            ids = [str(v) for v in value]
        else:
            raise self.fail(f"{self._where()}: port 'tasks' must be a ';'-separated string, got {value!r}")
        self._tasks_last = self._check_tasks(ids, self._where())
        self._tasks_src = value
        return self._tasks_last

    def _parse_costs_literal(self, value: object) -> Any:
        """A literal ``costs``: only ``json:{"a": 1.0, ...}`` can be a map."""
        text = str(value).strip()
        if text.startswith("json:"):
            try:
                parsed = json.loads(text[5:])
            except (ValueError, RecursionError) as exc:  # not JSON, an integer over 4300 digits, too deep
                raise self.fail(f"{self._who()}: port 'costs': {exc}") from None
            if isinstance(parsed, dict):
                return parsed
        raise self.fail(
            f"{self._who()}: port 'costs' must be a map task id -> cost: a blackboard entry such as "
            "'{task_costs}' or a 'json:{...}' literal"
        )

    def _read_costs(self, tasks: Sequence[str], pending: list[int]) -> None:
        """Fill ``self._cost[i]`` for every pending child ``i``; raise naming the first task without one."""
        costs = self._costs_literal
        port = self._costs_port
        if costs is None:
            if port is None:
                raise self.fail(f"{self._where()}: pending task '{tasks[pending[0]]}' has no cost (no 'costs' port)")
            costs = port.get_or(None)
            if costs is None:
                raise self.fail(
                    f"{self._where()}: pending task '{tasks[pending[0]]}' has no cost: "
                    f"blackboard entry '{port.key}' is not set"
                )
        get = getattr(costs, "get", None)
        if get is None or isinstance(costs, str):
            raise self.fail(f"{self._where()}: port 'costs' must be a map task id -> cost, got {costs!r}")
        source = port.text if port is not None and port.text else "'costs'"
        incomplete = getattr(costs, "incomplete", ())
        if incomplete:
            raise self.fail(
                f"{self._where()}: cannot order the pending tasks: the costs in {source} are incomplete: "
                + "; ".join(str(r) for r in incomplete)
            )
        cost = self._cost
        for i in pending:
            raw = get(tasks[i])
            if raw is None:
                raise self.fail(f"{self._where()}: pending task '{tasks[i]}' has no cost in {source}")
            try:
                c = float(raw)
            except (TypeError, ValueError):
                raise self.fail(
                    f"{self._where()}: the cost of task '{tasks[i]}' in {source} is not a number: {raw!r}"
                ) from None
            if c != c:
                raise self.fail(f"{self._where()}: the cost of task '{tasks[i]}' in {source} is NaN")
            cost[i] = c

    def _replan(self) -> bool:
        """The ``replan`` port (a literal read at construction)."""
        port = self._replan_port
        if port is None:
            return self._replan_literal
        return bool(port.get())

    def _check_hysteresis(self, value: object, where: str) -> float:
        """``hysteresis`` as a float ≥ 0 (NaN and negative values are errors)."""
        h = float(value)  # type: ignore[arg-type]
        if math.isnan(h) or h < 0:
            raise self.fail(f"{where}: port 'hysteresis' must be >= 0, got {value!r}")
        return h

    def _hysteresis(self) -> float:
        """The ``hysteresis`` port (a literal read at construction)."""
        port = self._hysteresis_port
        if port is None:
            return self._hysteresis_literal
        return self._check_hysteresis(port.get(), self._where())


class SequenceCostsNode(_CostOrderedControl):
    """``SequenceCosts`` (the paper's →$, Algorithm 2): do every task, cheapest pending task first.

    Each tick the running child is resumed (or, with ``replan``, halted for a pending child cheaper
    by more than ``hysteresis``), else the pending child with the least cost (ties: lower index) is
    ticked; a SUCCESS moves on to the next cheapest in the same tick. FAILURE resets every child and
    fails; when every task is done (SUCCESS, SKIPPED, or listed in ``tasks_done``) every child is
    reset and the node succeeds (SKIPPED if every child was skipped). Tasks held by another agent
    in ``task_claims`` are left out of the plan and waited for. See the module docstring.
    """

    go_on = SUCCESS
    stop_with = FAILURE


class FallbackCostsNode(_CostOrderedControl):
    """``FallbackCosts``: try the alternatives from the cheapest to the most expensive until one succeeds.

    The mirror of :class:`SequenceCostsNode`: a FAILURE moves on to the next cheapest child in the
    same tick; SUCCESS (or a task listed in ``tasks_done``) resets every child and succeeds; when
    every child has failed (or was skipped) every child is reset and the node fails (SKIPPED if
    every child was skipped). Same ports, replanning, claims and plan events.
    """

    go_on = FAILURE
    stop_with = SUCCESS


#: costbt's cost-ordered control node IDs → their runtime classes.
NODES: dict[str, type[RuntimeNode]] = {
    "SequenceCosts": SequenceCostsNode,
    "FallbackCosts": FallbackCostsNode,
}

__all__ = [
    "CLAIMS_KEY",
    "DONE_KEY",
    "NODES",
    "ROBOT_AGENT",
    "FallbackCostsNode",
    "SequenceCostsNode",
    "split_tasks",
]
