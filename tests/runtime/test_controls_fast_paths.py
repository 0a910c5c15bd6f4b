"""The controls' fast paths against their general paths, on random trees.

An uninstrumented tree runs the fast paths (the straight-line ticks generated for 1..8 children,
the IDLE-store resets); the same tree with an observer attached runs the general paths (an
instrumented child has no plain ``reset``, so every control falls back to the ``_reset_*`` helpers
and the loops). Both are ticked with the same skip/while flags and must agree, tick by tick, on
the returned status (or the exception), every node's status, every leaf's tick count, the
control nodes' memory (index, skip count) and the halt counter that ``_onHalted`` scripts keep.
"""

from __future__ import annotations

import random

import pytest

from costbt_dsl.ir.document import Node
from costbt_dsl.runtime.blackboard import Blackboard
from costbt_dsl.runtime.controls import MAX_UNROLLED, SequenceNode, linear_source, reactive_source
from costbt_dsl.runtime.controls_base import has_plain_reset
from costbt_dsl.runtime.engine import Tree
from costbt_dsl.runtime.node import NodeRuntimeError, RuntimeNode
from costbt_dsl.runtime.status import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS
from costbt_dsl.testing.build import build, node
from costbt_dsl.testing.scripted import ScriptedAction

MODES = ("once", "exactly-once")
TICKS = 40
FLAGS = 4
CONTROLS = (
    "Sequence",
    "Fallback",
    "ReactiveSequence",
    "ReactiveFallback",
    "AsyncSequence",
    "AsyncFallback",
    "SequenceWithMemory",
    "Parallel",
)
ARITIES = (1, 2, 3, 4, 5, 8, 9, 11)
#: Decorators between controls (as children they take the same reset paths as any other node).
DECORATORS: tuple[tuple[str, dict[str, str]], ...] = (
    ("Inverter", {}),
    ("ForceSuccess", {}),
    ("ForceFailure", {}),
    ("Repeat", {"num_cycles": "2"}),
    ("RetryUntilSuccessful", {"num_attempts": "2"}),
    ("RunOnce", {"then_skip": "true"}),
)


def _leaf_script(rng: random.Random, with_idle: bool) -> list[str]:
    """A script longer than the run (so a leaf's script index is its exact tick count)."""
    pool = ["SUCCESS", "FAILURE", "RUNNING"]
    weights = [rng.random() + 0.1 for _ in pool]
    out = rng.choices(pool, weights, k=TICKS * 3)
    if with_idle and rng.random() < 0.2:
        out[rng.randrange(len(out))] = "IDLE"  # a child returning IDLE: the parent raises
    return out


def _attrs(rng: random.Random) -> dict[str, str]:
    """Pre-condition and _onHalted attributes that make children skip, get halted, count halts."""
    attrs: dict[str, str] = {}
    r = rng.random()
    if r < 0.15:
        attrs["_skipIf"] = f"f{rng.randrange(FLAGS)} == 1"
    elif r < 0.22:
        attrs["_while"] = f"f{rng.randrange(FLAGS)} == 0"
    if rng.random() < 0.3:
        attrs["_onHalted"] = "halts := halts + 1"
    return attrs


def _random_tree(rng: random.Random, depth: int, leaves: dict[str, object], with_idle: bool) -> Node:
    if depth == 0 or rng.random() < 0.25:
        name = f"L{len(leaves)}"
        leaves[name] = _leaf_script(rng, with_idle)
        return node(name, **_attrs(rng))
    if rng.random() < 0.15:
        deco, deco_attrs = rng.choice(DECORATORS)
        return node(deco, _random_tree(rng, depth - 1, leaves, with_idle), **deco_attrs, **_attrs(rng))
    kind = rng.choice(CONTROLS)
    arity = rng.choice(ARITIES)
    children = [_random_tree(rng, depth - 1, leaves, with_idle) for _ in range(arity)]
    attrs = _attrs(rng)
    if kind == "Parallel":
        attrs["success_count"] = str(rng.choice([-1, 1, max(1, arity // 2)]))
        attrs["failure_count"] = str(rng.choice([1, -1]))
    return node(kind, *children, **attrs)


def _state(tree: Tree) -> list[object]:
    """Everything that must agree: statuses, leaf tick counts, control memory, the blackboard."""
    out: list[object] = []
    for n in tree.nodes:
        out.append(n.status)
        if isinstance(n, ScriptedAction):
            out.append(n.index)
        for attr in ("_idx", "_skipped", "_successes", "_failures"):
            if hasattr(n, attr):
                out.append(getattr(n, attr))
    out.append(sorted(tree.blackboard.snapshot().items()))
    return out


def _tick(tree: Tree, mode: str) -> object:
    try:
        return tree.tick(mode)
    except NodeRuntimeError as exc:
        return f"raised: {exc.message}"


def _pair(root: Node, leaves: dict[str, object]) -> tuple[Tree, Tree]:
    trees = []
    for record in (False, True):
        bb = Blackboard()
        bb.set("halts", 0)
        for f in range(FLAGS):
            bb.set(f"f{f}", 0)
        tree, _ = build(root, leaves=leaves, blackboard=bb, record=record)  # type: ignore[arg-type]
        trees.append(tree)
    return trees[0], trees[1]


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("seed", range(60))
def test_fast_paths_match_the_general_paths(mode: str, seed: int) -> None:
    rng = random.Random(seed)
    leaves: dict[str, object] = {}
    root = _random_tree(rng, rng.choice([2, 3, 4]), leaves, with_idle=seed % 3 == 0)
    plain, observed = _pair(root, leaves)
    assert all(has_plain_reset(n) for n in plain.nodes)
    assert not any(has_plain_reset(n) for n in observed.nodes)
    flags = random.Random(seed + 1000)
    for i in range(TICKS):
        for f in range(FLAGS):
            v = 1 if flags.random() < 0.25 else 0
            plain.blackboard.set(f"f{f}", v)
            observed.blackboard.set(f"f{f}", v)
        assert _tick(plain, mode) == _tick(observed, mode), f"tick {i}"
        assert _state(plain) == _state(observed), f"tick {i}"
        if flags.random() < 0.08:
            plain.halt_tree()
            observed.halt_tree()
            assert _state(plain) == _state(observed), f"halt after tick {i}"


def _generated(n: RuntimeNode) -> bool:
    tick = vars(n).get("execute_tick")
    return tick is not None and tick.__func__.__code__.co_filename.startswith("<costbt ")


def test_generated_ticks_are_installed_for_small_child_counts_only() -> None:
    for kind in ("Sequence", "Fallback", "ReactiveSequence", "ReactiveFallback"):
        for n in (1, MAX_UNROLLED, MAX_UNROLLED + 1):
            tree, _ = build(node(kind, *[node(f"L{i}") for i in range(n)]), record=False)
            assert _generated(tree.root) == (n <= MAX_UNROLLED), (kind, n)
    tree, _ = build(node("AsyncSequence", node("A")), record=False)
    assert not _generated(tree.root)


def test_a_subclass_that_overrides_the_tick_keeps_it() -> None:
    class Custom(SequenceNode):
        def execute_tick(self) -> int:
            self.status = FAILURE
            return FAILURE

    assert Custom.unrolled is not None and Custom.unrolled.general is not Custom.execute_tick
    tree, _ = build(node("Sequence", node("A")), record=False)
    seq = tree.root
    custom = Custom(seq.ctx, "c", "Sequence", "c", seq.bb, {}, seq.children, None)
    assert "execute_tick" not in vars(custom)
    assert custom.execute_tick() == FAILURE


def test_generated_sources_compile_and_name_their_statuses() -> None:
    for n in range(1, MAX_UNROLLED + 1):
        for src in (linear_source(SUCCESS, FAILURE, n), reactive_source(FAILURE, SUCCESS, n)):
            assert src.startswith("# ")
            assert "SUCCESS=2" in src
            compile(src, "<test>", "exec")


def test_a_generated_tick_shows_its_source_in_tracebacks() -> None:
    import traceback

    tree, _ = build(node("Sequence", node("A"), node("I")), leaves={"I": ["IDLE"]}, record=False, leaf_impl="scripted")
    with pytest.raises(NodeRuntimeError) as info:
        tree.tick_exactly_once()
    text = "".join(traceback.format_exception(info.value))
    assert "<costbt Sequence tick, 2 children>" in text
    assert "raise self._bad_status(1, st)" in text
    assert tree.root._idx == 1  # type: ignore[attr-defined]


@pytest.mark.parametrize("record", [False, True], ids=["fast", "general"])
@pytest.mark.parametrize(
    ("kind", "go_on"),
    [
        ("Sequence", "SUCCESS"),
        ("Fallback", "FAILURE"),
        ("ReactiveSequence", "SUCCESS"),
        ("ReactiveFallback", "FAILURE"),
    ],
)
def test_skipped_children_after_one_that_went_on(kind: str, go_on: str, record: bool) -> None:
    # [go_on, skipped, skipped]: go_on (not SKIPPED); [skipped, skipped]: SKIPPED.
    tree, _ = build(
        node(kind, node("A"), node("B", _skipIf="true"), node("C", _skipIf="true")),
        leaves={"A": [go_on]},
        record=record,
    )
    assert tree.tick_exactly_once() == (SUCCESS if go_on == "SUCCESS" else FAILURE)
    assert [n.status for n in tree.nodes] == [IDLE] * 4
    tree, _ = build(node(kind, node("B", _skipIf="true"), node("C", _skipIf="true")), record=record)
    assert tree.tick_exactly_once() == SKIPPED
    assert tree.root.status == RUNNING  # the RUNNING pre-store is kept (BT.CPP quirk)
