"""The field names of costbt's extension records, in their canonical order, shared by readers and writers.

A ``<costbt:Task>``, a DSL ``task { … }`` and a YAML task have the same fields; so do the cost model and
the weights of a rule. The readers accept these names and the writers, for a record built without a
source, write them in this order.
"""

from __future__ import annotations

__all__ = ["COST_MODEL_FIELDS", "TASK_FIELDS", "WEIGHT_FIELDS"]

#: The fields of a task.
TASK_FIELDS = (
    "id",
    "position",
    "weight",
    "duration",
    "mean_duration",
    "horizontal",
    "twist",
    "lifts_per_minute",
    "hours_per_day",
    "agents",
    "description",
)
#: The fields of the cost model.
COST_MODEL_FIELDS = ("terms", "epsilon", "ergonomics", "duration_agent")
#: The weights of a rule (η, ρ, ξ, υ).
WEIGHT_FIELDS = ("eta", "rho", "xi", "upsilon")
