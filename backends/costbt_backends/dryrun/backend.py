"""The dry-run backend: leaves are scripted; the clock is virtual.

A leaf the script names (by instance name or ID) is scripted. Any other leaf is the user's node
when one is registered for its ID (``--nodes``, an installed node package, ``Factory.register``),
else a scripted leaf returning the script's ``default``. Built-in nodes are always the built-ins.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from costbt_backends.dryrun.script import DryRunScript, ScriptEvent, load_script
from costbt_dsl.backend import RunRequest
from costbt_dsl.diagnostics import Diagnostic, warning
from costbt_dsl.ir.catalogue import NodeSpec
from costbt_dsl.runtime.blackboard import Blackboard
from costbt_dsl.runtime.clock import VirtualClock
from costbt_dsl.runtime.engine import Tree
from costbt_dsl.runtime.node import Observer
from costbt_dsl.runtime.runner import RunObserver, RunOptions, RunOutcome, halt_tree, run
from costbt_dsl.testing.scripted import LeafScript, scripted_leaf_factory

if TYPE_CHECKING:
    from costbt_dsl.api.factory import Factory
    from costbt_dsl.loader import Loaded


class DryRunBackend:
    """Runs a tree with scripted leaves (SPEC.md §8): a unit test for a tree, no robot."""

    name = "dry-run"
    description = "scripted leaves and a virtual clock (--script S.yaml)"

    def check(self) -> str | None:
        """Always available."""
        return None

    def script_for(self, request: RunRequest) -> DryRunScript:
        """The request's script (an empty one when none was given). Raises DiagnosticError."""
        return load_script(request.script) if request.script else DryRunScript("<none>")

    def leaf_names(self, request: RunRequest) -> set[str]:
        """Names and IDs the script scripts: such leaves need no node model."""
        return set(self.script_for(request).leaves)

    def warnings(self, loaded: Loaded, request: RunRequest) -> list[Diagnostic]:
        """A DRY007 warning at each leaf the script names that no node of the document has (by name or ID).

        A misspelt leaf (``Grsp`` for ``Grasp``) would otherwise be silently ignored, and the real leaf
        run with the script's ``default``. Raises DiagnosticError for a bad script.
        """
        script = self.script_for(request)
        if loaded.document is None or not script.leaves:
            return []
        names: set[str] = set()
        for doc in loaded.document.all_documents():
            for tree in doc.trees:
                stack = [tree.root] if tree.root is not None else []
                while stack:
                    node = stack.pop()
                    names.update((node.id, node.instance_name))
                    stack.extend(node.children)
        out = []
        for leaf, span in script.leaf_spans.items():
            if leaf not in names:
                msg = f"the script names leaf '{leaf}', but no node of the tree has that name or ID; check the spelling"
                out.append(warning("DRY007", msg, span))
        return out

    def build(
        self, loaded: Loaded, script: DryRunScript, observers: list[Observer], factory: Factory | None = None
    ) -> Tree:
        """Build the tree with scripted leaves (and ``factory``'s nodes) and the script's initial blackboard."""
        from costbt_dsl.api.factory import Factory

        default = LeafScript.of([script.default])

        def script_for(spec: NodeSpec, name: str) -> LeafScript:
            s = script.leaves.get(name) or script.leaves.get(spec.id)
            if s is None:
                kind = "condition" if spec.kind == "condition" else "action"
                s = LeafScript(kind, default.returns)
            return s

        bb = Blackboard()
        for k, v in script.blackboard.items():
            bb.set(k, v)
        return (factory or Factory()).build(
            loaded,
            leaf_factory=scripted_leaf_factory(script_for),
            leaf_first=set(script.leaves),
            clock=VirtualClock(),
            blackboard=bb,
            observers=observers,
        )

    def tick_mode(self, request: RunRequest) -> str:
        """The script's ``tick_mode`` unless ``--tick-mode`` was given. Raises DiagnosticError."""
        script = self.script_for(request)
        mode = request.options.tick_mode
        return mode if request.tick_mode_given or script.tick_mode is None else script.tick_mode

    def run(self, loaded: Loaded, request: RunRequest, observer: RunObserver | None = None) -> RunOutcome:
        """Run the main tree under the script. Raises DiagnosticError for a bad script or document."""
        script = self.script_for(request)
        opts = request.options
        options = RunOptions(
            ticks=opts.ticks if request.ticks_given or script.ticks is None else script.ticks,
            until_done=opts.until_done,
            tick_mode=opts.tick_mode if request.tick_mode_given or script.tick_mode is None else script.tick_mode,
            period=script.period,
        )
        node_observers: list[Observer] = [observer] if observer is not None else []  # type: ignore[list-item]
        tree = self.build(loaded, script, node_observers, request.factory)
        before = _events(script.events, "before_tick")
        after = _events(script.events, "after_tick")

        def apply(events: list[ScriptEvent]) -> None:
            for ev in events:
                for k, v in ev.set.items():
                    tree.blackboard.set(k, v)
                if ev.halt_tree:
                    halt_tree(tree, observer)

        return run(
            tree,
            options,
            observer,
            before_tick=(lambda k: apply(before.get(k, []))) if before else None,
            after_tick=(lambda k: apply(after.get(k, []))) if after else None,
        )


def _events(events: tuple[ScriptEvent, ...], when: str) -> dict[int, list[ScriptEvent]]:
    out: dict[int, list[ScriptEvent]] = {}
    for ev in events:
        if ev.when == when:
            out.setdefault(ev.tick, []).append(ev)
    return out
