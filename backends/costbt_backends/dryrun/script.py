"""Dry-run scripts (SPEC.md §8): parsed from YAML with every problem located in the script file.

```yaml
tick_mode: exactly-once
ticks: 4
default: SUCCESS
period_ms: 10                 # virtual time between root tick calls (costbt's addition; default 10)
leaves:
  A: [SUCCESS]
  K: {kind: condition, returns: [SUCCESS, FAILURE], cycle: true}
blackboard: {x: 1}
events:
  - {before_tick: 2, set: {go: 0}}
  - {after_tick: 1, halt_tree: true}
```
"""

from __future__ import annotations

from dataclasses import dataclass, field

import yaml

from costbt_dsl.cost.world import HUMAN_POSITION, MAX_COORDINATE_M, ROBOT_POSITION
from costbt_dsl.diagnostics import SourceSpan
from costbt_dsl.frontends.yaml_located import LocatedYamlReader, is_number, read_located
from costbt_dsl.runtime.runner import MAX_TICKS
from costbt_dsl.testing.scripted import LEAF_STATUSES, LeafScript

CODES: dict[str, str] = {
    "DRY001": "the script file cannot be read, is not valid YAML, or holds YAML costbt refuses (an alias, a key "
    "written twice, a tag, deep nesting, a non-finite number, an integer over 64 bits)",
    "DRY002": "a script key is unknown or has the wrong type",
    "DRY003": "a leaf status is not SUCCESS, FAILURE or RUNNING",
    "DRY004": "an event is malformed (needs before_tick or after_tick, and set or halt_tree)",
    "DRY005": "a tick number or count is not a positive integer",
    "DRY006": "ticks is more than 1,000,000 root tick calls",
    "DRY007": "the script names a leaf the tree does not have (warning)",
    "DRY008": "a world position (robot_position, human_position) has a coordinate beyond ±1e6 m",
}

#: The longest period_ms: a day of virtual time per root tick call.
MAX_PERIOD_MS = 86_400_000

#: Blackboard keys holding a position the cost model reads (checked where the script is read).
_POSITION_KEYS = frozenset({ROBOT_POSITION, HUMAN_POSITION})

_TOP_KEYS = {"tick_mode", "ticks", "default", "leaves", "blackboard", "events", "period_ms"}


def _shown(value: object, limit: int = 60) -> str:
    """``repr(value)`` cut to ``limit`` characters: a message never echoes an unbounded value."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 1] + "…"


@dataclass(frozen=True)
class ScriptEvent:
    """Before or after root tick call ``tick``: write ``set`` to the root blackboard, or halt the tree."""

    when: str
    tick: int
    set: dict[str, object] = field(default_factory=dict)
    halt_tree: bool = False


@dataclass(frozen=True)
class DryRunScript:
    """A parsed dry-run script."""

    path: str
    tick_mode: str | None = None
    ticks: int | None = None
    default: str = "SUCCESS"
    period: float = 0.01
    leaves: dict[str, LeafScript] = field(default_factory=dict)
    blackboard: dict[str, object] = field(default_factory=dict)
    events: tuple[ScriptEvent, ...] = ()
    #: Where each key of ``leaves`` is written (for the DRY007 warning).
    leaf_spans: dict[str, SourceSpan] = field(default_factory=dict, compare=False)


class _Parser(LocatedYamlReader[DryRunScript]):
    """Walks the composed YAML node graph, collecting located diagnostics."""

    def __init__(self, path: str) -> None:
        super().__init__(path, "DRY001")

    def mapping(self, node: yaml.Node, what: str) -> list[tuple[yaml.Node, yaml.Node]]:
        if not isinstance(node, yaml.MappingNode):
            self.err("DRY002", f"{what} must be a mapping", node)
            return []
        return list(node.value)

    def positive_int(self, node: yaml.Node, what: str) -> int | None:
        v = self.value(node)
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            self.err("DRY005", f"{what} must be a positive integer, got {_shown(v)}", node)
            return None
        return v

    def entry(self, key_node: yaml.Node, node: yaml.Node) -> tuple[str, object]:
        """A blackboard entry written by the script; a world position's coordinates are bounded (DRY008)."""
        key, value = str(self.value(key_node)), self.value(node)
        if key in _POSITION_KEYS and isinstance(value, list) and all(is_number(v) for v in value):
            if any(abs(v) > MAX_COORDINATE_M for v in value):  # type: ignore[arg-type]
                self.err("DRY008", f"{key}: each coordinate must be metres within ±{MAX_COORDINATE_M:g}", node)
        return key, value

    def statuses(self, node: yaml.Node, what: str) -> list[str]:
        if isinstance(node, yaml.ScalarNode):
            items = [node]
        elif isinstance(node, yaml.SequenceNode) and node.value:
            items = list(node.value)
        else:
            self.err("DRY003", f"{what}: give a status or a non-empty list of statuses", node)
            return []
        out = []
        for item in items:
            v = self.value(item)
            if not isinstance(v, str) or v not in LEAF_STATUSES:
                self.err("DRY003", f"{what}: '{v}' is not SUCCESS, FAILURE or RUNNING", item)
            else:
                out.append(v)
        return out

    def leaf(self, name: str, node: yaml.Node) -> LeafScript | None:
        if not isinstance(node, yaml.MappingNode):
            st = self.statuses(node, f"leaf '{name}'")
            return LeafScript.of(st) if st else None
        kind, cycle, returns = "action", False, ["SUCCESS"]
        for k, v in node.value:
            key = self.value(k)
            if key == "kind":
                kv = self.value(v)
                if kv not in ("action", "condition"):
                    self.err("DRY002", f"leaf '{name}': kind must be action or condition, got {_shown(kv)}", v)
                else:
                    kind = str(kv)
            elif key == "returns":
                returns = self.statuses(v, f"leaf '{name}'")
            elif key == "cycle":
                cv = self.value(v)
                if not isinstance(cv, bool):
                    self.err("DRY002", f"leaf '{name}': cycle must be true or false", v)
                else:
                    cycle = cv
            else:
                self.err("DRY002", f"leaf '{name}': unknown key '{key}' (use kind, returns, cycle)", k)
        return LeafScript.of(returns, kind, cycle) if returns else None

    def event(self, node: yaml.Node) -> ScriptEvent | None:
        pairs = self.mapping(node, "an event")
        when: str | None = None
        tick: int | None = None
        values: dict[str, object] = {}
        halt = False
        action = False
        for k, v in pairs:
            key = self.value(k)
            if key in ("before_tick", "after_tick"):
                if when is not None:
                    self.err("DRY004", "an event has both before_tick and after_tick", k)
                when = str(key)
                tick = self.positive_int(v, str(key))
            elif key == "set":
                action = True
                for sk, sv in self.mapping(v, "set"):
                    name, val = self.entry(sk, sv)
                    values[name] = val
            elif key == "halt_tree":
                action = True
                hv = self.value(v)
                if not isinstance(hv, bool):
                    self.err("DRY004", "halt_tree must be true or false", v)
                else:
                    halt = hv
            else:
                self.err("DRY004", f"unknown event key '{key}' (use before_tick/after_tick, set, halt_tree)", k)
        if when is None or not action:
            if pairs:
                self.err("DRY004", "an event needs before_tick or after_tick, and set or halt_tree", node)
            return None
        if tick is None:
            return None
        return ScriptEvent(when, tick, values, halt)

    def parse(self, root: yaml.Node | None) -> DryRunScript:
        if root is None:
            return DryRunScript(self.path)
        fields: dict[str, object] = {}
        leaves: dict[str, LeafScript] = {}
        spans: dict[str, SourceSpan] = {}
        events: list[ScriptEvent] = []
        for k, v in self.mapping(root, "a dry-run script"):
            key = self.value(k)
            if key not in _TOP_KEYS:
                self.err("DRY002", f"unknown key '{key}' (expected one of {', '.join(sorted(_TOP_KEYS))})", k)
            elif key == "tick_mode":
                mode = self.tick_mode(v, "DRY002")
                if mode is not None:
                    fields["tick_mode"] = mode
            elif key == "ticks":
                count = self.positive_int(v, "ticks")
                if count is not None and count > MAX_TICKS:
                    self.err("DRY006", f"ticks is {count:,}; a run makes at most {MAX_TICKS:,} root tick calls", v)
                    count = None
                fields["ticks"] = count
            elif key == "period_ms":
                p = self.value(v)
                if not is_number(p) or not 0 <= p <= MAX_PERIOD_MS:
                    msg = (
                        f"period_ms must be a number of milliseconds from 0 to {MAX_PERIOD_MS} (a day), got {_shown(p)}"
                    )
                    self.err("DRY002", msg, v)
                else:
                    fields["period"] = float(p) / 1000.0
            elif key == "default":
                st = self.statuses(v, "default")
                if len(st) == 1:
                    fields["default"] = st[0]
            elif key == "leaves":
                for lk, lv in self.mapping(v, "leaves"):
                    name = str(self.value(lk))
                    made = self.leaf(name, lv)
                    if made is not None:
                        leaves[name] = made
                        spans[name] = self.span(lk)
            elif key == "blackboard":
                for bk, bv in self.mapping(v, "blackboard"):
                    name, val = self.entry(bk, bv)
                    fields.setdefault("blackboard", {})[name] = val  # type: ignore[index]
            elif key == "events":
                if not isinstance(v, yaml.SequenceNode):
                    self.err("DRY004", "events must be a list", v)
                else:
                    for item in v.value:
                        ev = self.event(item)
                        if ev is not None:
                            events.append(ev)
        return DryRunScript(self.path, leaves=leaves, events=tuple(events), leaf_spans=spans, **fields)  # type: ignore[arg-type]


def parse_script_text(text: str, path: str = "<script>") -> DryRunScript:
    """Parse a dry-run script. Raises DiagnosticError listing every problem."""
    return _Parser(path).parse_text(text)


def load_script(path: str) -> DryRunScript:
    """Read and parse a script file. Raises DiagnosticError (unreadable file, bad YAML, bad content)."""
    return parse_script_text(read_located(path, "DRY001", "script"), path)
