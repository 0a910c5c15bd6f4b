"""The node catalogue as data: a :class:`NodeSpec` for every node type costbt knows.

Built-in specs follow BehaviorTree.CPP 4.10's own ``<TreeNodesModel>`` (ports, types, defaults,
descriptions); costbt's own nodes (the paper's) are reserved here too. Custom types come from a
document's ``<TreeNodesModel>`` (:meth:`Catalogue.with_models`). Arity checks, port checks, the
``costbt nodes`` palette and the generated schemas all read this one table.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field, replace

from costbt_dsl.ir.document import Kind, NodeModel, PortDirection
from costbt_dsl.ir.ros import NAME_KEYS, RosLeaf

#: Canonical port value types. ``any`` is never converted or checked.
PortType = str
PORT_TYPES = ("int", "unsigned", "double", "bool", "string", "NodeStatus", "any")

_CPP_TYPES: dict[str, PortType] = {
    "int": "int",
    "int32_t": "int",
    "int64_t": "int",
    "long": "int",
    "int8": "int",
    "int16": "int",
    "int32": "int",
    "int64": "int",
    "unsigned int": "unsigned",
    "unsigned": "unsigned",
    "uint8": "unsigned",
    "uint16": "unsigned",
    "uint32": "unsigned",
    "uint64": "unsigned",
    "uint8_t": "unsigned",
    "uint16_t": "unsigned",
    "uint32_t": "unsigned",
    "uint64_t": "unsigned",
    "unsigned long": "unsigned",
    "size_t": "unsigned",
    "double": "double",
    "float": "double",
    "bool": "bool",
    "std::string": "string",
    "string": "string",
    "BT::NodeStatus": "NodeStatus",
    "NodeStatus": "NodeStatus",
}


def port_type_from_cpp(cpp_type: str | None) -> PortType:
    """Map a C++ type name as BT.CPP (or Nav2) writes it to a canonical port type; unknown → ``any``."""
    if not cpp_type:
        return "any"
    return _CPP_TYPES.get(cpp_type.strip(), "any")


@dataclass(frozen=True, slots=True)
class PortSpec:
    """A typed port of a node type.

    ``default`` is the default text (may itself be ``{key}``); None means the port is required.
    """

    name: str
    direction: PortDirection = "input"
    type: PortType = "any"
    default: str | None = None
    doc: str = ""
    cpp_type: str | None = None

    @property
    def required(self) -> bool:
        """True when the port has no default."""
        return self.default is None


@dataclass(frozen=True, slots=True)
class NodeSpec:
    """What a node type is: its kind, how many children it takes, and its ports.

    ``max_children`` None means unbounded. ``tick_arity`` is True for nodes whose child count BT.CPP
    checks only when ticked (IfThenElse, WhileDoElse, SwitchN); costbt still checks them at load time
    but as a separate diagnostic code. ``origin`` is ``builtin``, ``costbt``, ``custom`` (a document's model or
    a type registered in Python) or ``backend`` (a backend's own leaf).
    """

    id: str
    kind: Kind
    ports: tuple[PortSpec, ...] = ()
    min_children: int = 0
    max_children: int | None = 0
    doc: str = ""
    origin: str = "builtin"
    tick_arity: bool = False
    v4_only: bool = False
    free_ports: bool = False
    metadata: tuple[tuple[str, str], ...] = field(default=())
    _by_name: dict[str, PortSpec] = field(init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        by_name: dict[str, PortSpec] = {}
        for p in self.ports:  # the first port of a name wins, as a scan in declaration order would find it
            by_name.setdefault(p.name, p)
        object.__setattr__(self, "_by_name", by_name)

    def port(self, name: str) -> PortSpec | None:
        """The port named ``name``, if the type has one (a dict built once, so a node with many ports is linear)."""
        return self._by_name.get(name)


_STATUS_DOC = "Status to return if queue is empty: SUCCESS, FAILURE, SKIPPED"


def _control(id: str, doc: str, *ports: PortSpec, lo: int = 1, hi: int | None = None, **kw: object) -> NodeSpec:
    return NodeSpec(id, "control", tuple(ports), lo, hi, doc, **kw)  # type: ignore[arg-type]


def _decorator(id: str, doc: str, *ports: PortSpec, **kw: object) -> NodeSpec:
    return NodeSpec(id, "decorator", tuple(ports), 1, 1, doc, **kw)  # type: ignore[arg-type]


def _action(id: str, doc: str, *ports: PortSpec, **kw: object) -> NodeSpec:
    return NodeSpec(id, "action", tuple(ports), 0, 0, doc, **kw)  # type: ignore[arg-type]


def _loop(suffix: str, value_type: PortType, cpp: str) -> NodeSpec:
    return _decorator(
        f"Loop{suffix}",
        f"Pop one {cpp} from a queue per tick into `value` and tick the child.",
        PortSpec("value", "output", value_type, None, "", cpp),
        PortSpec("if_empty", "input", "NodeStatus", "SUCCESS", _STATUS_DOC, "BT::NodeStatus"),
        PortSpec("queue", "inout", "any", None, "", "BT::AnyTypeAllowed"),
        v4_only=True,
    )


def _switch(n: int) -> NodeSpec:
    ports = [PortSpec("variable", "input", "string", None, "", "std::string")]
    ports += [PortSpec(f"case_{i}", "input", "string", None, "", "std::string") for i in range(1, n + 1)]
    return _control(
        f"Switch{n}",
        f"Tick the child whose case_i equals `variable` ({n} cases + default).",
        *ports,
        lo=n + 1,
        hi=n + 1,
        tick_arity=True,
    )


_ENTRY_DOC = "Entry to check"

BUILTIN_SPECS: tuple[NodeSpec, ...] = (
    _action("AlwaysFailure", "Return FAILURE."),
    _action("AlwaysSuccess", "Return SUCCESS."),
    _control(
        "AsyncFallback",
        "Fallback that yields (RUNNING + wake-up) after each synchronous failure.",
        v4_only=True,
    ),
    _control(
        "AsyncSequence",
        "Sequence that yields (RUNNING + wake-up) after each synchronous success.",
        v4_only=True,
    ),
    _decorator(
        "Delay",
        "Tick the child after a delay.",
        PortSpec("delay_msec", "input", "unsigned", None, "Tick the child after a few milliseconds", "unsigned int"),
    ),
    _control("Fallback", "Tick children in order until one succeeds (remembers the running child)."),
    _decorator("ForceFailure", "Return FAILURE when the child completes."),
    _decorator("ForceSuccess", "Return SUCCESS when the child completes."),
    _control("IfThenElse", "If child 1 succeeds tick child 2, else child 3.", lo=2, hi=3, tick_arity=True),
    _decorator("Inverter", "Swap SUCCESS and FAILURE."),
    _decorator("KeepRunningUntilFailure", "Return RUNNING until the child fails."),
    _loop("Bool", "bool", "bool"),
    _loop("Double", "double", "double"),
    _loop("Int", "int", "int"),
    _loop("String", "string", "std::string"),
    _control(
        "Parallel",
        "Tick all children; succeed or fail when the thresholds are reached.",
        PortSpec(
            "failure_count",
            "input",
            "int",
            "1",
            "number of children that need to fail to trigger a FAILURE",
            "int",
        ),
        PortSpec(
            "success_count",
            "input",
            "int",
            "-1",
            "number of children that need to succeed to trigger a SUCCESS",
            "int",
        ),
    ),
    _control(
        "ParallelAll",
        "Tick all children until all complete; fail if max_failures failed.",
        PortSpec(
            "max_failures",
            "input",
            "int",
            "1",
            "If the number of children returning FAILURE exceeds this value, ParallelAll returns FAILURE",
            "int",
        ),
        v4_only=True,
    ),
    _decorator(
        "Precondition",
        "Tick the child only if the script `if` is true, else return `else`.",
        PortSpec("else", "input", "NodeStatus", "FAILURE", "Return status if condition is false", "BT::NodeStatus"),
        PortSpec("if", "input", "string", None, "", "std::string"),
        v4_only=True,
    ),
    _control("ReactiveFallback", "Fallback re-evaluated from the first child every tick."),
    _control("ReactiveSequence", "Sequence re-evaluated from the first child every tick."),
    _decorator(
        "Repeat",
        "Repeat a successful child num_cycles times.",
        PortSpec(
            "num_cycles",
            "input",
            "int",
            None,
            "Repeat a successful child up to N times. Use -1 to create an infinite loop.",
            "int",
        ),
    ),
    _decorator(
        "RetryUntilSuccessful",
        "Retry a failing child num_attempts times.",
        PortSpec(
            "num_attempts",
            "input",
            "int",
            None,
            "Execute again a failing child up to N times. Use -1 to create an infinite loop.",
            "int",
        ),
    ),
    _decorator(
        "RunOnce",
        "Tick the child until it completes once; afterwards skip (or repeat its status).",
        PortSpec(
            "then_skip",
            "input",
            "bool",
            "true",
            "If true, skip after the first execution, otherwise return the same NodeStatus returned once by the child.",
            "bool",
        ),
        v4_only=True,
    ),
    _action(
        "Script",
        "Run a script; SUCCESS.",
        PortSpec("code", "input", "string", None, "Piece of code that can be parsed", "std::string"),
        v4_only=True,
    ),
    NodeSpec(
        "ScriptCondition",
        "condition",
        (
            PortSpec(
                "code",
                "input",
                "any",
                None,
                "Piece of code that can be parsed. Must return false or true",
                "BT::AnyTypeAllowed",
            ),
        ),
        doc="SUCCESS iff the script's value is true.",
        v4_only=True,
    ),
    _control("Sequence", "Tick children in order until one fails (remembers the running child)."),
    _control("SequenceWithMemory", "Sequence that keeps its place across halts and failures."),
    _action(
        "SetBlackboard",
        "Write `value` into the entry named by `output_key`.",
        PortSpec(
            "output_key",
            "inout",
            "any",
            None,
            "Name of the blackboard entry where the value should be written",
            "BT::AnyTypeAllowed",
        ),
        PortSpec("value", "input", "any", None, "Value to be written into the output_key", "BT::AnyTypeAllowed"),
    ),
    _decorator(
        "SkipUnlessUpdated",
        "Skip unless the entry was written since the last tick.",
        PortSpec("entry", "input", "any", None, _ENTRY_DOC, "BT::Any"),
        v4_only=True,
    ),
    _action(
        "Sleep",
        "RUNNING for msec milliseconds, then SUCCESS.",
        PortSpec("msec", "input", "unsigned", None, "", "unsigned int"),
        v4_only=True,
    ),
    NodeSpec(
        "SubTree",
        "subtree",
        (
            PortSpec(
                "_autoremap",
                "input",
                "bool",
                "false",
                "If true, all the ports with the same name will be remapped",
                "bool",
            ),
        ),
        doc="Instantiate another tree with its own blackboard.",
        free_ports=True,
    ),
    _switch(2),
    _switch(3),
    _switch(4),
    _switch(5),
    _switch(6),
    _decorator(
        "Timeout",
        "Halt the child and fail if it runs longer than msec.",
        PortSpec(
            "msec",
            "input",
            "unsigned",
            None,
            "After a certain amount of time, halt() the child if it is still running.",
            "unsigned int",
        ),
    ),
    _control(
        "TryCatch",
        "Run children 0..N-2 as a sequence; on failure run the last child and fail.",
        PortSpec(
            "catch_on_halt",
            "input",
            "bool",
            "false",
            "If true, execute the catch child when the node is halted during the try-block",
            "bool",
        ),
        lo=2,
        v4_only=True,
    ),
    _action(
        "UnsetBlackboard",
        "Remove an entry from the blackboard.",
        PortSpec("key", "input", "string", None, "Key of the entry to remove", "std::string"),
        v4_only=True,
    ),
    _decorator(
        "WaitValueUpdate",
        "RUNNING until the entry is written, then tick the child.",
        PortSpec("entry", "input", "any", None, _ENTRY_DOC, "BT::Any"),
        v4_only=True,
    ),
    _action(
        "WasEntryUpdated",
        "SUCCESS if the entry was written since this node's last tick.",
        PortSpec("entry", "input", "any", None, _ENTRY_DOC, "BT::Any"),
        v4_only=True,
    ),
    _control(
        "WhileDoElse",
        "While child 1 succeeds tick child 2, else child 3 (reactive).",
        lo=2,
        hi=3,
        tick_arity=True,
    ),
)

_COST_PORTS = (
    PortSpec(
        "tasks",
        "input",
        "string",
        None,
        "one task id per child, in child order, ';'-separated",
        "std::string",
    ),
    PortSpec("costs", "input", "any", "{task_costs}", "map task id -> cost", "BT::Any"),
    PortSpec("replan", "input", "bool", "false", "halt the running child when another is cheaper", "bool"),
    PortSpec("hysteresis", "input", "double", "0", "how much cheaper another child must be to replan", "double"),
)

#: The paper's nodes. Their semantics are implemented with the cost model.
COSTBT_SPECS: tuple[NodeSpec, ...] = (
    _control(
        "SequenceCosts",
        "Tick pending children cheapest first (the paper's →$).",
        *_COST_PORTS,
        origin="costbt",
    ),
    _control(
        "FallbackCosts",
        "Try children from cheapest to most expensive until one succeeds.",
        *_COST_PORTS,
        origin="costbt",
    ),
    _decorator(
        "KeepRunningUntilSuccess",
        "RUNNING until the child succeeds; a failed child is reset and retried (the paper's ↻).",
        origin="costbt",
    ),
)

#: v3 names BT.CPP 4 no longer registers, with their v4 replacement.
V3_RENAMES: dict[str, str] = {"SequenceStar": "SequenceWithMemory", "SubTreePlus": "SubTree"}

_KIND_CHILDREN: dict[str, tuple[int, int | None]] = {
    "action": (0, 0),
    "condition": (0, 0),
    "control": (1, None),
    "decorator": (1, 1),
    "subtree": (0, 0),
}


def spec_from_model(model: NodeModel) -> NodeSpec:
    """The NodeSpec for a custom ``<TreeNodesModel>`` entry."""
    lo, hi = _KIND_CHILDREN[model.kind]
    ports = tuple(
        PortSpec(p.name, p.direction, port_type_from_cpp(p.type), p.default, p.description, p.type) for p in model.ports
    )
    return NodeSpec(model.id, model.kind, ports, lo, hi, origin="custom", metadata=model.metadata)


_ROS_NAME_WHAT = {"action": "action", "service": "service", "publisher": "topic", "subscriber": "topic"}
_ROS_FIELD_PLACE = {
    ("action", "input"): "goal",
    ("action", "output"): "result",
    ("action", "feedback"): "feedback",
    ("service", "input"): "request",
    ("service", "output"): "response",
    ("publisher", "input"): "message",
    ("subscriber", "output"): "message",
}


def spec_from_ros_leaf(leaf: RosLeaf) -> NodeSpec:
    """The NodeSpec of a ROS leaf declared in a document (:mod:`costbt_dsl.ir.ros`).

    A subscriber is a condition, the other kinds are actions. Its ports: each mapping's port (an
    input for ``input``, an output for ``output`` and ``feedback``; an input with a default is
    optional), then the port naming the action, service or topic, whose default is the declared
    name. Types are ``any``: the interface type's field types are checked with the interface
    files (``costbt_backends.ros2.declared.check_types``). The origin is ``custom``, as for a
    ``<TreeNodesModel>`` entry, so a dry-run scripts it like any leaf.
    """
    ports: list[PortSpec] = []
    for m in leaf.ports:
        place = _ROS_FIELD_PLACE.get((leaf.kind, m.role), "message")
        if m.role == "input":
            ports.append(PortSpec(m.port, "input", "any", m.default, f"sets the {place} field {m.field}"))
        else:
            ports.append(PortSpec(m.port, "output", "any", None, f"the {place} field {m.field}"))
    name_key = NAME_KEYS.get(leaf.kind, "topic_name")
    what = _ROS_NAME_WHAT.get(leaf.kind, "topic")
    ports.append(PortSpec(name_key, "input", "string", leaf.ros_name, f"the {what} name", "std::string"))
    kind: Kind = "condition" if leaf.kind == "subscriber" else "action"
    doc = f"ROS {leaf.kind} {leaf.type} on '{leaf.ros_name}'"
    if leaf.description:
        doc += f": {leaf.description}"
    return NodeSpec(leaf.id, kind, tuple(ports), 0, 0, doc, origin="custom")


class Catalogue(Mapping[str, NodeSpec]):
    """An immutable mapping node ID → NodeSpec."""

    def __init__(self, specs: Iterable[NodeSpec]) -> None:
        self._specs: dict[str, NodeSpec] = {s.id: s for s in specs}

    @classmethod
    def builtin(cls) -> Catalogue:
        """BT.CPP 4.10's built-ins plus costbt's own nodes."""
        return cls(BUILTIN_SPECS + COSTBT_SPECS)

    def __getitem__(self, key: str) -> NodeSpec:
        return self._specs[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._specs)

    def __len__(self) -> int:
        return len(self._specs)

    def with_specs(self, specs: Iterable[NodeSpec]) -> Catalogue:
        """A new catalogue with ``specs`` added (a spec replaces one of the same ID)."""
        merged = dict(self._specs)
        for s in specs:
            merged[s.id] = s
        return Catalogue(merged.values())

    def with_models(self, models: Iterable[NodeModel]) -> Catalogue:
        """A new catalogue with the custom (non-SubTree) models added; built-ins are never replaced."""
        extra = [spec_from_model(m) for m in models if m.kind != "subtree" and m.id not in self._specs]
        return self.with_specs(extra)

    def with_ros_leaves(self, leaves: Iterable[RosLeaf]) -> Catalogue:
        """A new catalogue with the declared ROS leaves added.

        Existing types are never replaced, but a backend's own leaf gives way to a declared leaf of
        its ID (as it gives way to a tree).
        """
        specs = self._specs
        extra = [
            spec_from_ros_leaf(leaf) for leaf in leaves if leaf.id not in specs or specs[leaf.id].origin == "backend"
        ]
        return self.with_specs(extra) if extra else self

    def with_document(self, models: Iterable[NodeModel], leaves: Iterable[RosLeaf]) -> Catalogue:
        """A new catalogue with a document's declared ROS leaves and then its node models added.

        A declared leaf wins over a ``<TreeNodesModel>`` entry of the same ID (the validator reports
        the clash); neither replaces a type the catalogue has.
        """
        return self.with_ros_leaves(leaves).with_models(models)

    def permissive_leaf(self, node_id: str, port_names: Iterable[str]) -> NodeSpec:
        """The spec ``--allow-unknown`` gives an unknown ID: an action whose ports are the attributes it carries."""
        ports = tuple(PortSpec(n, "inout", "any", None) for n in port_names)
        return replace(NodeSpec(node_id, "action", ports, 0, 0, "unknown node (permissive)", origin="custom"))
