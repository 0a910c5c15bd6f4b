"""Which weight rules a sweep overrides, and the document with the swept weights in them.

Semantics: ``--rule NAME`` (repeatable) picks rules of the document's effective weight schedule
by name (the default rule by its name or as ``default``). Without ``--rule`` every conditional
rule is overridden (every ``<costbt:Rule when=…>``, not the default): whichever rule applies in
the scenario (the worker present; the weight setting a scenario selects) gets the swept weights,
and the robot-alone default keeps its own. A schedule with no conditional rule has its default
overridden. Weights the grid does not name keep each rule's own values.

The effective schedule is the one the cost model uses: the main file's, else the last include's
(:meth:`costbt_dsl.cost.CostEvaluator.from_document`); the modified schedule is set on the main
document, where it wins.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

from costbt_dsl.diagnostics import DiagnosticError, SourceSpan, error
from costbt_dsl.ir.document import Document
from costbt_dsl.ir.tasks import WeightRule, WeightSchedule

__all__ = ["DEFAULT_RULE", "effective_schedule", "override_weights", "resolve_rules"]

#: ``--rule default`` names the schedule's default rule whatever its name.
DEFAULT_RULE = "default"


def effective_schedule(document: Document) -> WeightSchedule | None:
    """The schedule the cost model uses: the main file's, else the last include's."""
    docs = document.all_documents()
    return next((d.schedule for d in reversed(docs) if d.schedule is not None), None)


def _rule_names(schedule: WeightSchedule) -> list[str]:
    return [r.name or f"#{i + 1}" for i, r in enumerate(schedule.rules)] + [schedule.default.name or DEFAULT_RULE]


def resolve_rules(document: Document, names: Sequence[str]) -> tuple[int, ...]:
    """Indices of the rules to override (``len(schedule.rules)`` stands for the default).

    Raises:
        DiagnosticError: ``SWEEP004`` the document has no weight schedule; ``SWEEP003`` a name matches no rule.
    """
    schedule = effective_schedule(document)
    if schedule is None:
        raise DiagnosticError(
            [error("SWEEP004", "the document has no weight schedule to sweep", SourceSpan(document.path, 1, 1))]
        )
    default_index = len(schedule.rules)
    if not names:
        conditional = tuple(i for i, r in enumerate(schedule.rules) if r.when is not None)
        return conditional or (default_index,)
    chosen: list[int] = []
    problems = []
    for n, name in enumerate(names, start=1):
        hits = [i for i, r in enumerate(schedule.rules) if r.name == name]
        if name in (DEFAULT_RULE, schedule.default.name):
            hits.append(default_index)
        if not hits:
            known = ", ".join(f"'{r}'" for r in _rule_names(schedule))
            problems.append(
                error(
                    "SWEEP003",
                    f"no rule named '{name}' in the weight schedule (rules: {known})",
                    SourceSpan("--rule", n, 1),
                )
            )
        chosen += [i for i in hits if i not in chosen]
    if problems:
        raise DiagnosticError(problems)
    return tuple(chosen)


def _with_weights(rule: WeightRule, weights: Sequence[tuple[str, float]]) -> WeightRule:
    return dataclasses.replace(rule, weights=dataclasses.replace(rule.weights, **dict(weights)))


def override_weights(document: Document, rules: Sequence[int], weights: Sequence[tuple[str, float]]) -> Document:
    """``document`` with ``weights`` (name, value) set in the rules ``rules`` of its effective schedule.

    Raises:
        DiagnosticError: ``SWEEP004`` the document has no weight schedule.
    """
    schedule = effective_schedule(document)
    if schedule is None:
        raise DiagnosticError(
            [error("SWEEP004", "the document has no weight schedule to sweep", SourceSpan(document.path, 1, 1))]
        )
    picked = set(rules)
    new_rules = tuple(_with_weights(r, weights) if i in picked else r for i, r in enumerate(schedule.rules))
    default = _with_weights(schedule.default, weights) if len(schedule.rules) in picked else schedule.default
    return dataclasses.replace(document, schedule=dataclasses.replace(schedule, rules=new_rules, default=default))
