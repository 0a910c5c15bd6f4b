#!/usr/bin/env python3
"""User-defined Python leaves, written with the public API only, measured in the same run (``make bench``).

1. costbt vs py_trees 2.6, user leaves: the same tree shapes, with leaves written as users write them.
   costbt: ``@factory.action`` (a function returning ``NodeStatus.SUCCESS``), ``@factory.condition``
   (functions returning ``True``/``False``) and a ``StatefulActionNode`` subclass (RUNNING on the first
   tick of an activation, SUCCESS on the second); py_trees: the equivalent ``Behaviour`` subclasses.
   Families (every size is the exact node count, the root included):

   * ``flat-action``: a Sequence of user actions; ``flat-cond``: a Sequence of user conditions;
   * ``parallel-stateful``: a Parallel (all must succeed) of stateful actions: every node is ticked on
     every root tick, the root alternates RUNNING and SUCCESS;
   * ``mix``: a complete 4-ary tree, Sequence at even depth and Fallback at odd depth, the leaves'
     results chosen so that every node is ticked once per root activation (a Sequence that must fail
     gets a failing last child, a Fallback that must succeed a succeeding last one); the leaves are
     actions, conditions (succeeding and failing) and three stateful actions, so an activation takes
     four root ticks, resuming at the RUNNING leaf (BT.CPP's Sequence/Fallback; py_trees' ``memory=True``).

   costbt is timed through ``tree.engine.tick_once`` (BT.CPP's tickOnce without the public ``Tree``'s
   per-root-tick bookkeeping, as py_trees is timed through ``root.tick_once()``); the public
   ``Tree.tick_once`` is shown beside it. Target: py_trees / costbt ≥ 30× per node-tick.
2. A user leaf vs the built-in ``AlwaysSuccess``, costbt only: the same flat Sequence and complete 4-ary
   tree of Sequences (every node ticked on every root tick), leaves replaced by a user action function
   returning ``NodeStatus.SUCCESS``, a user condition function returning ``True``, and ``SyncActionNode``
   / ``ConditionNode`` subclasses. Target: user / built-in ≤ 1.5× per node-tick.
3. Where a user leaf's time goes: one leaf's ``execute_tick()`` called in a loop, per variant, beside
   the bare user function and the Python expressions it evaluates.

Node ticks are counted, never assumed: a counting instance of each tree (every costbt node's
``execute_tick`` wrapped; py_trees' ``root.tick()`` yields every ticked node once) runs root ticks until
the root completes, three times over; the activation must repeat exactly and both engines must agree on
every root tick's node-tick count and root status. The timed schedule (warm-up and repetitions) is a
whole number of activations, so a repetition's node ticks are known exactly, and the timed instances
are counted again afterwards to check they are still in step. ns per node-tick = wall time of a
repetition / its node ticks; the median of the repetitions is reported, engines interleaved per
repetition; the garbage collector runs as usual (collected before each tree). Prints tables and verdicts,
writes every record to ``bench/results/bench-nodes-<time>.json``. Never asserts a time.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from functools import partial
from importlib.metadata import version
from pathlib import Path
from typing import Any, cast

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = HERE / "results"
sys.path.insert(0, str(ROOT))

import py_trees  # noqa: E402
from py_trees.common import Status  # noqa: E402

from costbt_dsl import (  # noqa: E402
    ConditionNode,
    Factory,
    NodeStatus,
    StatefulActionNode,
    SyncActionNode,
    Tree,
    TreeNode,
    VirtualClock,
)

#: Target of section 1: py_trees / costbt per node-tick at least this.
RATIO_TARGET = 30.0
#: Target of section 2: user leaf / built-in leaf per node-tick at most this.
USER_TARGET = 1.5
#: Children per inner node of the 4-ary trees.
BRANCHING = 4
#: Stateful leaves in a ``mix`` tree (an activation takes this many root ticks plus one).
MIX_STEPS = 3
#: Root ticks after which a counting run gives up waiting for the root to complete.
MAX_ACTIVATION = 100_000


# ------------------------------------------------------------------------------------------------
# Tree shapes (engine-neutral)
# ------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Spec:
    """One node of an engine-neutral tree: its kind (a control or a leaf ID) and its children."""

    kind: str
    children: tuple[Spec, ...] = ()

    def count(self) -> int:
        """The number of nodes in this subtree."""
        return 1 + sum(c.count() for c in self.children)

    def leaves(self) -> Iterator[Spec]:
        """The leaves, left to right."""
        if not self.children:
            yield self
        for c in self.children:
            yield from c.leaves()


def flat(control: str, leaf: str, size: int) -> Spec:
    """``control`` with ``size - 1`` ``leaf`` children (``size`` nodes)."""
    return Spec(control, tuple(Spec(leaf) for _ in range(size - 1)))


def _heap(size: int, make: Callable[[int, int, tuple[Spec, ...]], Spec]) -> Spec:
    """A complete ``BRANCHING``-ary tree of ``size`` nodes in heap order; ``make(index, depth, children)``."""

    def node(i: int, depth: int) -> Spec:
        first = BRANCHING * i + 1
        kids = tuple(node(j, depth + 1) for j in range(first, min(first + BRANCHING, size)))
        return make(i, depth, kids)

    return node(0, 0)


def nested(leaf: str, size: int) -> Spec:
    """A complete 4-ary tree of Sequences with ``leaf`` leaves: every node is ticked on every root tick."""
    return _heap(size, lambda _i, _d, kids: Spec("Sequence", kids) if kids else Spec(leaf))


def mix(size: int) -> Spec:
    """Sequence (even depth) / Fallback (odd depth), wanted results propagated so every node runs once per activation.

    A leaf that must fail is ``IsBad``; one that must succeed is ``Act`` or ``IsOk`` in turn, except
    ``MIX_STEPS`` of them spread evenly, which are the stateful ``Step``.
    """
    # Pass 1: the wanted result of every node, and the shape.
    wanted: dict[int, bool] = {0: True}
    inner: dict[int, bool] = {}

    def shape(i: int, depth: int) -> None:
        first = BRANCHING * i + 1
        kids = list(range(first, min(first + BRANCHING, size)))
        if not kids:
            return
        seq = depth % 2 == 0
        inner[i] = seq
        want = wanted[i]
        for j in kids:
            last = j == kids[-1]
            # Sequence: all succeed, or the last fails; Fallback: all fail, or the last succeeds.
            wanted[j] = want if last else seq
            shape(j, depth + 1)

    shape(0, 0)
    good = sorted(i for i, w in wanted.items() if w and i not in inner)
    steps = {good[(k + 1) * len(good) // (MIX_STEPS + 1)] for k in range(MIX_STEPS)} if good else set()
    turn = {i: n for n, i in enumerate(good)}

    def make(i: int, _depth: int, kids: tuple[Spec, ...]) -> Spec:
        if kids:
            return Spec("Sequence" if inner[i] else "Fallback", kids)
        if not wanted[i]:
            return Spec("IsBad")
        if i in steps:
            return Spec("Step")
        return Spec("Act" if turn[i] % 2 == 0 else "IsOk")

    return _heap(size, make)


#: Section 1's families: name → tree of a size.
FAMILIES: dict[str, Callable[[int], Spec]] = {
    "flat-action": lambda n: flat("Sequence", "Act", n),
    "flat-cond": lambda n: flat("Sequence", "IsOk", n),
    "parallel-stateful": lambda n: flat("Parallel", "Step", n),
    "mix": mix,
}
#: Section 2's shapes: name → (leaf, size) → tree.
SHAPES: dict[str, Callable[[str, int], Spec]] = {
    "flat": lambda leaf, n: flat("Sequence", leaf, n),
    "nested": nested,
}
#: Section 2's leaves: ID → what it is. The first is the baseline.
LEAF_VARIANTS: dict[str, str] = {
    "AlwaysSuccess": "built-in",
    "Act": "@factory.action fn -> NodeStatus.SUCCESS",
    "IsOk": "@factory.condition fn -> True",
    "ActClass": "SyncActionNode.tick -> NodeStatus.SUCCESS",
    "IsOkClass": "ConditionNode.tick -> True",
}


# ------------------------------------------------------------------------------------------------
# costbt: user leaves with the public API
# ------------------------------------------------------------------------------------------------


class Step(StatefulActionNode):
    """RUNNING on the first tick of an activation, SUCCESS on the second."""

    def on_start(self) -> NodeStatus:
        """Start: RUNNING."""
        return NodeStatus.RUNNING

    def on_running(self) -> NodeStatus:
        """Done: SUCCESS."""
        return NodeStatus.SUCCESS


class ActClass(SyncActionNode):
    """A synchronous action written as a class: SUCCESS."""

    def tick(self) -> NodeStatus:
        """SUCCESS."""
        return NodeStatus.SUCCESS


class IsOkClass(ConditionNode):
    """A condition written as a class: True."""

    def tick(self) -> bool:
        """True."""
        return True


def act(node: TreeNode) -> NodeStatus:
    """A synchronous action: SUCCESS."""
    return NodeStatus.SUCCESS


def is_ok(node: TreeNode) -> bool:
    """A condition that holds."""
    return True


def is_bad(node: TreeNode) -> bool:
    """A condition that does not hold."""
    return False


def make_factory() -> Factory:
    """A factory with every user leaf of this bench registered through the public API."""
    factory = Factory()
    factory.action("Act")(act)
    factory.condition("IsOk")(is_ok)
    factory.condition("IsBad")(is_bad)
    factory.register(Step)
    factory.register(ActClass)
    factory.register(IsOkClass)
    return factory


def to_xml(spec: Spec) -> str:
    """The BT.CPP 4 XML document with ``spec`` as its only tree."""

    def node(s: Spec) -> str:
        if not s.children:
            return f"<{s.kind}/>"
        attrs = ' success_count="-1" failure_count="1"' if s.kind == "Parallel" else ""
        return f"<{s.kind}{attrs}>" + "".join(node(c) for c in s.children) + f"</{s.kind}>"

    head = '<root BTCPP_format="4" main_tree_to_execute="MainTree"><BehaviorTree ID="MainTree">'
    return f"{head}{node(spec)}</BehaviorTree></root>"


def costbt_tree(factory: Factory, spec: Spec) -> Tree:
    """The public API's tree for ``spec`` (a virtual clock)."""
    return factory.create_tree_from_text(to_xml(spec), clock=VirtualClock())


def costbt_counter(tree: Tree) -> Callable[[], tuple[int, int, str]]:
    """Wrap every node's ``execute_tick`` to count; a root tick ``() -> (node ticks, leaf ticks, root status)``."""
    engine = tree.engine
    counts = [0, 0]

    def wrap(inner: Callable[[], int], leaf: bool) -> Callable[[], int]:
        def counted() -> int:
            counts[0] += 1
            counts[1] += leaf
            return inner()

        return counted

    for node in engine.nodes:
        node.execute_tick = wrap(node.execute_tick, not node.children)  # type: ignore[method-assign]
    for node in engine.nodes:
        node.prepare()  # controls cache their children's (now counting) ticks again

    def tick() -> tuple[int, int, str]:
        counts[0] = counts[1] = 0
        st = engine.tick_once()
        return counts[0], counts[1], NodeStatus(st).name

    return tick


# ------------------------------------------------------------------------------------------------
# py_trees: the equivalent Behaviour subclasses
# ------------------------------------------------------------------------------------------------


class PtAct(py_trees.behaviour.Behaviour):
    """Action: SUCCESS."""

    def update(self) -> Status:
        """SUCCESS."""
        return Status.SUCCESS


class PtIsOk(py_trees.behaviour.Behaviour):
    """Condition: SUCCESS."""

    def update(self) -> Status:
        """SUCCESS."""
        return Status.SUCCESS


class PtIsBad(py_trees.behaviour.Behaviour):
    """Condition: FAILURE."""

    def update(self) -> Status:
        """FAILURE."""
        return Status.FAILURE


class PtStep(py_trees.behaviour.Behaviour):
    """RUNNING on the first tick of an activation (``initialise`` starts one), SUCCESS on the second."""

    started = False

    def initialise(self) -> None:
        """A new activation."""
        self.started = False

    def update(self) -> Status:
        """RUNNING, then SUCCESS."""
        if not self.started:
            self.started = True
            return Status.RUNNING
        return Status.SUCCESS


PT_LEAVES: dict[str, type[py_trees.behaviour.Behaviour]] = {
    "Act": PtAct,
    "IsOk": PtIsOk,
    "IsBad": PtIsBad,
    "Step": PtStep,
}


def pytrees_tree(spec: Spec) -> py_trees.behaviour.Behaviour:
    """The py_trees tree for ``spec``: Sequence/Selector with memory (BT.CPP's resume at the RUNNING child).

    A Parallel is ``SuccessOnAll(synchronise=True)``: children that succeeded are not ticked again in
    the activation (BT.CPP's Parallel); the first failure fails it (``failure_count`` 1).
    """
    name = spec.kind
    if not spec.children:
        return PT_LEAVES[name](name)
    kids = [pytrees_tree(c) for c in spec.children]
    if name == "Sequence":
        return py_trees.composites.Sequence(name, memory=True, children=kids)
    if name == "Fallback":
        return py_trees.composites.Selector(name, memory=True, children=kids)
    if name == "Parallel":
        policy = py_trees.common.ParallelPolicy.SuccessOnAll(synchronise=True)
        return py_trees.composites.Parallel(name, policy=policy, children=kids)
    raise ValueError(f"no py_trees equivalent for {name}")


def pytrees_counter(root: py_trees.behaviour.Behaviour) -> Callable[[], tuple[int, int, str]]:
    """A counted root tick: ``root.tick()`` yields every node it ticks, once."""

    def tick() -> tuple[int, int, str]:
        n = leaves = 0
        for node in root.tick():
            n += 1
            leaves += not node.children
        return n, leaves, root.status.name

    return tick


# ------------------------------------------------------------------------------------------------
# Counting and timing
# ------------------------------------------------------------------------------------------------


@dataclass
class Activation:
    """What one activation (root ticks until the root completes) does, per root tick."""

    node_ticks: list[int]
    leaf_ticks: list[int]
    statuses: list[str]

    @property
    def length(self) -> int:
        """Root ticks in the activation."""
        return len(self.node_ticks)

    @property
    def nodes(self) -> int:
        """Node ticks in the activation."""
        return sum(self.node_ticks)

    @property
    def leaves(self) -> int:
        """Leaf ticks in the activation."""
        return sum(self.leaf_ticks)


def activation(tick: Callable[[], tuple[int, int, str]]) -> Activation:
    """Root ticks until the root is not RUNNING."""
    act_ = Activation([], [], [])
    for _ in range(MAX_ACTIVATION):
        n, leaves, st = tick()
        act_.node_ticks.append(n)
        act_.leaf_ticks.append(leaves)
        act_.statuses.append(st)
        if st != "RUNNING":
            return act_
    raise SystemExit(f"the root did not complete within {MAX_ACTIVATION} root ticks")


def counted_activation(label: str, tick: Callable[[], tuple[int, int, str]], repeats: int = 3) -> Activation:
    """The activation of a fresh tree, checked to repeat exactly ``repeats`` times."""
    first = activation(tick)
    for _ in range(repeats - 1):
        again = activation(tick)
        if again != first:
            raise SystemExit(f"{label}: the activation does not repeat ({first} then {again})")
    return first


@dataclass
class Schedule:
    """The timed schedule: ``warmup`` and ``k`` root ticks per repetition, whole activations."""

    warmup: int
    k: int
    node_ticks: int
    leaf_ticks: int


def schedule(act_: Activation, target: int) -> Schedule:
    """Whole activations giving at least ``target`` node ticks per repetition; a fifth as warm-up."""
    per_rep = max(1, math.ceil(target / act_.nodes))
    warm = max(1, math.ceil(per_rep / 5))
    return Schedule(warm * act_.length, per_rep * act_.length, per_rep * act_.nodes, per_rep * act_.leaves)


def time_ticks(fn: Callable[[], object], k: int) -> int:
    """Nanoseconds for ``k`` calls of ``fn``."""
    rng = range(k)
    t0 = time.perf_counter_ns()
    for _ in rng:
        fn()
    return time.perf_counter_ns() - t0


def interleaved(fns: dict[str, Callable[[], object]], sched: Schedule, reps: int) -> dict[str, list[float]]:
    """Warm each up, then ``reps`` rounds of ``sched.k`` root ticks of each in turn; ns per node-tick."""
    gc.collect()
    for fn in fns.values():
        time_ticks(fn, sched.warmup)
    out: dict[str, list[float]] = {name: [] for name in fns}
    for _ in range(reps):
        for name, fn in fns.items():
            out[name].append(time_ticks(fn, sched.k) / sched.node_ticks)
    return out


def verdict(ok: bool) -> str:
    """``ok`` or ``below target``."""
    return "ok" if ok else "below target"


# ------------------------------------------------------------------------------------------------
# The sections
# ------------------------------------------------------------------------------------------------


@dataclass
class Row:
    """One tree's record (written to the JSON results)."""

    section: str
    tree: str
    nodes: int
    activation: dict[str, Any]
    schedule: dict[str, int]
    ns_per_node_tick: dict[str, list[float]] = field(default_factory=dict)
    median: dict[str, float] = field(default_factory=dict)
    extra: dict[str, Any] = field(default_factory=dict)


def section_pytrees(factory: Factory, sizes: list[int], target: int, reps: int) -> list[Row]:
    """Section 1: user leaves in costbt vs the same leaves in py_trees, same shapes."""
    print(
        f"{'family':<18} {'nodes':>6} {'ticks/act':>9} {'node-ticks/tick':>15}  {'py_trees':>8} {'costbt':>7} "
        f"{'Tree.tick_once':>14}  {'ratio':>6}  verdict"
    )
    rows = []
    for family, make in FAMILIES.items():
        for size in sizes:
            spec = make(size)
            label = f"{family}-{size}"
            c_act = counted_activation(label, costbt_counter(costbt_tree(factory, spec)))
            p_act = counted_activation(label, pytrees_counter(pytrees_tree(spec)))
            if c_act != p_act:
                raise SystemExit(f"{label}: costbt and py_trees tick differently:\n  {c_act}\n  {p_act}")
            sched = schedule(c_act, target)
            ctree = costbt_tree(factory, spec)
            proot = pytrees_tree(spec)
            fns: dict[str, Callable[[], object]] = {
                "py_trees": proot.tick_once,
                "costbt": ctree.engine.tick_once,
                "costbt_api": ctree.tick_once,
            }
            times = interleaved(fns, sched, reps)
            # The timed instances must still be in step: one more counted activation of each.
            if counted_activation(label, costbt_counter(ctree), 1) != c_act or (
                counted_activation(label, pytrees_counter(proot), 1) != c_act
            ):
                raise SystemExit(f"{label}: a timed tree is out of step with its counting run")
            med = {k: statistics.median(v) for k, v in times.items()}
            ratio = med["py_trees"] / med["costbt"]
            row = Row(
                "pytrees",
                label,
                spec.count(),
                c_act.__dict__,
                sched.__dict__,
                times,
                med,
                {"family": family, "ratio": ratio, "ratio_api": med["py_trees"] / med["costbt_api"]},
            )
            rows.append(row)
            print(
                f"{family:<18} {row.nodes:>6} {c_act.length:>9} {c_act.nodes / c_act.length:>15.1f}  "
                f"{med['py_trees']:>8.0f} {med['costbt']:>7.1f} {med['costbt_api']:>14.1f}  {ratio:>5.1f}x  "
                f"{verdict(ratio >= RATIO_TARGET)}",
                flush=True,
            )
    return rows


def section_builtin(factory: Factory, sizes: list[int], target: int, reps: int) -> list[Row]:
    """Section 2: the same tree with a user leaf vs the built-in AlwaysSuccess (costbt only)."""
    base = next(iter(LEAF_VARIANTS))
    print(
        f"{'shape':<7} {'nodes':>6} {'leaf':<13} {'what':<42} {'ns/node-tick':>12} {'x built-in':>10} "
        f"{'+ns/leaf-tick':>13}  verdict"
    )
    rows = []
    for shape, make in SHAPES.items():
        for size in sizes:
            trees: dict[str, Tree] = {}
            acts: dict[str, Activation] = {}
            for leaf in LEAF_VARIANTS:
                spec = make(leaf, size)
                acts[leaf] = counted_activation(f"{shape}-{size}-{leaf}", costbt_counter(costbt_tree(factory, spec)))
                trees[leaf] = costbt_tree(factory, spec)
            ref = acts[base]
            for leaf, a in acts.items():
                if a != ref:
                    raise SystemExit(f"{shape}-{size}: {leaf} ticks differently from {base}:\n  {a}\n  {ref}")
            sched = schedule(ref, target)
            times = interleaved({leaf: t.engine.tick_once for leaf, t in trees.items()}, sched, reps)
            med = {k: statistics.median(v) for k, v in times.items()}
            row = Row("builtin", f"{shape}-{size}", make(base, size).count(), ref.__dict__, sched.__dict__, times, med)
            nodes_per_leaf = ref.nodes / ref.leaves
            for leaf in LEAF_VARIANTS:
                ratio = med[leaf] / med[base]
                extra_leaf = (med[leaf] - med[base]) * nodes_per_leaf
                row.extra[leaf] = {"ratio": ratio, "extra_ns_per_leaf_tick": extra_leaf}
                mark = "baseline" if leaf == base else verdict(ratio <= USER_TARGET)
                print(
                    f"{shape:<7} {row.nodes:>6} {leaf:<13} {LEAF_VARIANTS[leaf]:<42} {med[leaf]:>12.1f} "
                    f"{ratio:>9.2f}x {extra_leaf:>13.1f}  {mark}",
                    flush=True,
                )
            rows.append(row)
    return rows


def per_call(cases: dict[str, Callable[[], object]], reps: int, n: int = 200_000) -> dict[str, float]:
    """ns per call of each case, the loop included: the minimum of ``reps`` rounds, the cases interleaved per round.

    The minimum (as ``timeit`` advises for micro-timings) is the least disturbed by other processes.
    """
    gc.collect()
    for fn in cases.values():
        time_ticks(fn, n // 5)
    best = {name: math.inf for name in cases}
    for _ in range(max(reps, 7)):
        for name, fn in cases.items():
            best[name] = min(best[name], time_ticks(fn, n) / n)
    return best


def section_breakdown(factory: Factory, reps: int) -> dict[str, float]:
    """Section 3: one leaf's ``execute_tick`` per call, per variant, and the pieces a user leaf is made of."""
    nodes = {leaf: costbt_tree(factory, flat("Sequence", leaf, 2)).engine.root.children[0] for leaf in LEAF_VARIANTS}
    step = costbt_tree(factory, flat("Sequence", "Step", 2)).engine.root.children[0]
    node = cast(TreeNode, nodes["Act"])
    cached = NodeStatus.SUCCESS
    by_int: dict[object, int] = {2: 2}  # a result table keyed by ints, as a status table is

    def empty() -> None:
        return None

    def returns_cached(node: TreeNode) -> NodeStatus:
        return cached

    def step_start() -> object:
        step.status = 0  # IDLE again: the next tick calls on_start
        return step.execute_tick()

    cases: dict[str, Callable[[], object]] = {
        "an empty Python function (loop + call)": empty,
        "act(node): the user fn, returns NodeStatus.SUCCESS": partial(act, node),
        "is_ok(node): the user fn, returns True": partial(is_ok, node),
        "a user fn returning a cached NodeStatus.SUCCESS": partial(returns_cached, node),
        "{2: 2}.get(NodeStatus.SUCCESS) (C calls only)": partial(by_int.get, cached),
        "{2: 2}.get(2) (C calls only)": partial(by_int.get, 2),
    }
    for leaf, what in LEAF_VARIANTS.items():
        cases[f"{leaf}.execute_tick() ({what})"] = nodes[leaf].execute_tick
    cases["Step.execute_tick() from IDLE (on_start -> RUNNING; + reset)"] = step_start
    out = per_call(cases, reps)
    empty_ns = out["an empty Python function (loop + call)"]
    print(f"{'call':<72} {'ns/call':>8} {'- empty fn':>10}")
    for name, ns in out.items():
        print(f"{name:<72} {ns:>8.1f} {ns - empty_ns:>10.1f}")
    return out


def main() -> None:
    """Run the sections and write ``bench/results/bench-nodes-<time>.json``."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", default="100,1000,10000", help="node counts (default 100,1000,10000)")
    ap.add_argument("--target-node-ticks", type=int, default=200_000, help="node ticks per timed repetition")
    ap.add_argument("--reps", type=int, default=5, help="timed repetitions (the median is reported)")
    ap.add_argument("--sections", default="1,2,3", help="which sections to run (default 1,2,3)")
    a = ap.parse_args()
    run = set(a.sections.split(","))
    sizes = [int(s) for s in a.sizes.split(",")]
    RESULTS.mkdir(exist_ok=True)
    factory = make_factory()
    py = platform.python_version()
    s1: list[Row] = []
    s2: list[Row] = []
    s3: dict[str, float] = {}
    if "1" in run:
        print(
            f"== 1. user leaves, costbt (engine.tick_once) vs py_trees {version('py_trees')} (root.tick_once); "
            f"python {py}; ns per node-tick, median of {a.reps} =="
        )
        s1 = section_pytrees(factory, sizes, a.target_node_ticks, a.reps)
    if "2" in run:
        print(
            f"== 2. user leaf vs built-in AlwaysSuccess (costbt engine.tick_once; ns/node-tick, median of {a.reps}) =="
        )
        s2 = section_builtin(factory, sizes, a.target_node_ticks, a.reps)
    if "3" in run:
        print(f"== 3. one leaf's tick, ns per call (loop included; minimum of {max(a.reps, 7)} interleaved rounds) ==")
        s3 = section_breakdown(factory, a.reps)
    out = RESULTS / f"bench-nodes-{time.strftime('%Y%m%d-%H%M%S')}.json"
    out.write_text(
        json.dumps(
            {
                "pytrees": [r.__dict__ for r in s1],
                "builtin": [r.__dict__ for r in s2],
                "breakdown_ns_per_call": s3,
                "targets": {"py_trees_over_costbt_min": RATIO_TARGET, "user_over_builtin_max": USER_TARGET},
                "versions": {"costbt": version("costbt"), "py_trees": version("py_trees")},
                "python": sys.version,
                "cpus": os.cpu_count(),
            },
            indent=1,
        )
    )
    summary = []
    if s1:
        worst_pt = min(r.extra["ratio"] for r in s1)
        summary.append(
            f"worst py_trees/costbt {worst_pt:.1f}x "
            f"(target >= {RATIO_TARGET:.0f}x: {verdict(worst_pt >= RATIO_TARGET)})"
        )
    if s2:
        base = next(iter(LEAF_VARIANTS))
        worst_user = max(v["ratio"] for r in s2 for k, v in r.extra.items() if k != base)
        summary.append(
            f"worst user/built-in {worst_user:.2f}x (target <= {USER_TARGET}x: {verdict(worst_user <= USER_TARGET)})"
        )
    print("; ".join([*summary, f"results in {out}"]))


if __name__ == "__main__":
    main()
