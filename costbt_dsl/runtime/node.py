"""The runtime node contract: what every executable node is, and how the engine watches it.

A compiled tree is a graph of :class:`RuntimeNode` objects. The contract, which every node kind
(built-in, costbt's, a backend's leaf) follows:

* ``execute_tick()`` does one tick of the node (BT.CPP's ``executeTick`` minus the pre/post
  scripts, which :func:`install_conditions` wraps around it), **stores** the new status in
  ``self.status`` unless it is SKIPPED, and returns it. It never returns IDLE.
* ``halt()`` is the node-specific halt: cancel what runs, reset own counters, ``reset()`` every
  child, set ``self.status = IDLE``. Only called while the node is RUNNING.
* ``reset()`` is what a parent calls on a child (BT.CPP's ``haltChild``): if the child is RUNNING,
  ``halt()`` it and run its ``_onHalted`` script; in every case set it IDLE. A node never writes
  another node's ``status``; parents always go through ``reset()``.
* ``prepare()`` is called once by the engine after the whole tree exists and after observers
  wrapped their nodes; controls cache ``tuple(c.execute_tick for c in children)`` there, never
  earlier (an observer may have replaced a child's ``execute_tick``).
* Nodes never log and never read the wall clock: time comes from ``ctx.clock``; observers are
  told about ticks, halts and status changes by :func:`instrument`, and only when attached.

Statuses are the ints of :mod:`costbt_dsl.runtime.status`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any, ClassVar, Protocol, cast

from costbt_dsl.diagnostics import SourceSpan
from costbt_dsl.runtime.blackboard import EMPTY, Blackboard, Entry
from costbt_dsl.runtime.convert import ConversionError, coerce
from costbt_dsl.runtime.status import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS, status_name
from costbt_dsl.scripting.errors import ScriptRuntimeError

if TYPE_CHECKING:
    from costbt_dsl.runtime.clock import Clock


class NodeRuntimeError(Exception):
    """A node failed at run time (a script error, a missing port value, a wrong child count …).

    ``node`` is the node that raised, when known; the engine fills it in for leaf exceptions.
    ``source`` is where in the user's own Python code it happened (the line that raised, or the
    registration of a node that returned a wrong value), for nodes written with the public API.
    """

    def __init__(self, message: str, node: RuntimeNode | None = None, source: SourceSpan | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.node = node
        self.source = source


class PostConditionError(NodeRuntimeError):
    """A post-condition script (``_onSuccess``, ``_onFailure``, ``_post``) of ``node`` raised.

    The node's tick had completed by then: ``status`` is what it returned (and stored), so an observer
    can still report the tick before the error.
    """

    def __init__(self, message: str, node: RuntimeNode, status: int) -> None:
        super().__init__(message, node)
        self.status = status


class CompiledScript(Protocol):
    """A parsed BT.CPP script (see :mod:`costbt_dsl.scripting`)."""

    source: str

    def run(self, bb: Blackboard) -> object:
        """Execute every statement; return the value of the last one."""
        ...

    def test(self, bb: Blackboard) -> bool:
        """Execute and cast the result to bool with BT.CPP's checked conversion."""
        ...


class Observer(Protocol):
    """Receives what the engine reports. Every method is optional in practice (see :class:`NullObserver`)."""

    def on_leaf(self, node: RuntimeNode, status: int) -> None:
        """A leaf was ticked and returned ``status``."""

    def on_halt(self, node: RuntimeNode) -> None:
        """A RUNNING node is about to be halted."""

    def on_status(self, node: RuntimeNode, old: int, new: int) -> None:
        """A node's stored status changed."""


class NullObserver:
    """An observer that ignores everything; subclass it and override what you need."""

    def on_leaf(self, node: RuntimeNode, status: int) -> None:
        """Ignore."""

    def on_halt(self, node: RuntimeNode) -> None:
        """Ignore."""

    def on_status(self, node: RuntimeNode, old: int, new: int) -> None:
        """Ignore."""


class EventSink(Protocol):
    """Receives named run events with their fields (the trace writer's ``custom``)."""

    def __call__(self, event: str, **fields: Any) -> None:
        """Record ``event``."""
        ...


class TreeContext:
    """State shared by every node of one tree: the clock, the wake-up flag, the root blackboard.

    ``woken`` is set by :meth:`emit_wakeup` (BT.CPP's ``emitWakeUpSignal``); ``tickOnce`` re-ticks
    the root at once while it is set after a RUNNING result.
    """

    __slots__ = ("clock", "woken", "root_blackboard", "services", "events", "async_driver")

    def __init__(self, clock: Clock, root_blackboard: Blackboard) -> None:
        self.clock = clock
        self.woken = False
        self.root_blackboard = root_blackboard
        self.services: dict[str, Any] = {}
        #: Where nodes report run events other than ticks (``plan``, ``task``); None: nobody listens.
        self.events: EventSink | None = None
        #: Runs the tree's asyncio actions (:class:`costbt_dsl.api.asyncio_driver.AsyncDriver`); None
        #: until the first async action is built, so trees without one pay nothing.
        self.async_driver: Any = None

    def emit_wakeup(self) -> None:
        """Ask the engine to tick the root again at once (``once`` tick mode)."""
        self.woken = True


# --------------------------------------------------------------------------------------------
# Ports
# --------------------------------------------------------------------------------------------


class Port:
    """A compiled port of one node instance: a literal, a blackboard reference, or nothing.

    ``get()`` returns the typed value or raises :class:`NodeRuntimeError`; ``set()`` writes through a
    blackboard reference. ``key`` is None for literals. Nodes read ``is_literal``/``value`` at
    construction to skip the lookup on every tick when the value is fixed.
    """

    __slots__ = ("name", "type", "key", "value", "bb", "owner", "text")

    def __init__(
        self,
        name: str,
        type_name: str,
        bb: Blackboard,
        key: str | None = None,
        value: object = EMPTY,
        text: str | None = None,
    ) -> None:
        self.name = name
        self.type = type_name
        self.bb = bb
        self.key = key
        self.value = value
        self.text = text
        self.owner: RuntimeNode | None = None

    @property
    def is_literal(self) -> bool:
        """True when the value is fixed at compile time."""
        return self.key is None and self.value is not EMPTY

    @property
    def is_set(self) -> bool:
        """False when the port has neither a value nor a default."""
        return self.key is not None or self.value is not EMPTY

    def entry(self) -> Entry | None:
        """The blackboard entry a reference resolves to (None for literals or missing entries)."""
        return self.bb.entry(self.key) if self.key is not None else None

    def get(self) -> Any:
        """The port's value converted to its type; raises NodeRuntimeError when absent or unconvertible."""
        if self.key is None:
            if self.value is EMPTY:
                raise NodeRuntimeError(f"port '{self.name}' has no value and no default", self.owner)
            return self.value
        e = self.bb.entry(self.key)
        if e is None or e.value is EMPTY:
            raise NodeRuntimeError(f"port '{self.name}': blackboard entry '{self.key}' is not set", self.owner)
        try:
            return coerce(e.value, self.type)
        except ConversionError as exc:
            raise NodeRuntimeError(f"port '{self.name}': {exc}", self.owner) from None

    def get_or(self, default: object) -> Any:
        """Like :meth:`get`, but ``default`` when the value is absent (conversion errors still raise)."""
        if self.key is None:
            return default if self.value is EMPTY else self.value
        e = self.bb.entry(self.key)
        if e is None or e.value is EMPTY:
            return default
        try:
            return coerce(e.value, self.type)
        except ConversionError as exc:
            raise NodeRuntimeError(f"port '{self.name}': {exc}", self.owner) from None

    def set(self, value: object) -> None:
        """Write ``value`` to the referenced entry; raises when the port is a literal."""
        if self.key is None:
            raise NodeRuntimeError(f"output port '{self.name}' is not mapped to a blackboard entry", self.owner)
        self.bb.set(self.key, value)


# --------------------------------------------------------------------------------------------
# Nodes
# --------------------------------------------------------------------------------------------


class RuntimeNode:
    """Base of every executable node. See the module docstring for the contract.

    Args:
        ctx: the tree's shared context.
        name: instance name (the ``name`` attribute, else the ID).
        node_id: the registered type ID.
        path: the full path (``subtree path/name``), unique in the tree.
        bb: the blackboard of the tree instance the node belongs to.
        ports: compiled ports by name.
        children: child nodes in order.
        span: where the node is written.
        params: keyword arguments for :meth:`setup` (a registration's parameters).
    """

    kind: ClassVar[str] = "action"
    #: Set True on node classes that are leaves as far as the trace is concerned.
    is_leaf: ClassVar[bool] = True
    #: The pre-condition attribute (``_failureIf``, ``_successIf``, ``_skipIf``, ``_while``) that decided
    #: the node's last tick instead of its own tick (which was then not run, as in BT.CPP); None when
    #: its own tick ran. Set by :func:`install_conditions` on every tick of a node that has
    #: pre/post-conditions; the class default (None) stands for every other node.
    precondition_fired: str | None = None

    def __init__(
        self,
        ctx: TreeContext,
        name: str,
        node_id: str,
        path: str,
        bb: Blackboard,
        ports: dict[str, Port] | None = None,
        children: Sequence[RuntimeNode] = (),
        span: SourceSpan | None = None,
        params: Mapping[str, Any] | None = None,
    ) -> None:
        self.ctx = ctx
        self.name = name
        self.id = node_id
        self.path = path
        self.bb = bb
        self.ports: dict[str, Port] = ports or {}
        for p in self.ports.values():
            p.owner = self
        self.children: tuple[RuntimeNode, ...] = tuple(children)
        self.span = span
        self.status = IDLE
        self.halted_script: CompiledScript | None = None
        self.uid = 0
        if params:  # only public-API nodes take parameters (their setup(**params), see costbt_dsl.api)
            cast(Any, self).setup(**params)
        else:
            self.setup()

    def setup(self) -> None:
        """Set up node-specific state; called once at the end of ``__init__``.

        ``self.ports``, ``self.children``, ``self.bb`` … are set by then. Subclasses override this
        (calling ``super().setup()`` first) instead of re-declaring the constructor to add state.
        """

    # -- the tick contract -------------------------------------------------------------------
    def execute_tick(self) -> int:
        """Tick once, store the status (unless SKIPPED), return it. Subclasses override."""
        raise NodeRuntimeError(f"node type '{self.id}' has no tick implementation", self)

    def halt(self) -> None:
        """Node-specific halt (called only while RUNNING): reset children and counters, go IDLE."""
        for c in self.children:
            c.reset()
        self.status = IDLE

    def reset(self) -> None:
        """BT.CPP's ``haltChild``: halt if RUNNING (then ``_onHalted``), then IDLE."""
        if self.status == RUNNING:
            self.halt()
            if self.halted_script is not None:
                try:
                    self.halted_script.run(self.bb)
                except ScriptRuntimeError as exc:  # a script error, attributed to this node
                    raise NodeRuntimeError(f"_onHalted: {exc}", self) from None
        self.status = IDLE

    def reset_children(self) -> None:
        """Reset every child (BT.CPP's ``resetChildren``)."""
        for c in self.children:
            c.reset()

    def prepare(self) -> None:
        """Called once after the tree is built and instrumented; cache child tick callables here."""

    # -- helpers ----------------------------------------------------------------------------
    def port(self, name: str) -> Port:
        """The compiled port ``name``; raises NodeRuntimeError when the node has no such port."""
        p = self.ports.get(name)
        if p is None:
            raise NodeRuntimeError(f"node '{self.name}' has no port '{name}'", self)
        return p

    def fail(self, message: str) -> NodeRuntimeError:
        """A NodeRuntimeError about this node (``raise self.fail(...)``)."""
        return NodeRuntimeError(message, self)

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.path} {status_name(self.status)}>"


class ControlNode(RuntimeNode):
    """Base of control nodes: ``halt()`` resets own state (override :meth:`clear`) and all children."""

    kind = "control"
    is_leaf = False

    def clear(self) -> None:
        """Forget node-specific progress (index, counters). Called by halt()."""

    def halt(self) -> None:
        """Reset counters, reset every child, go IDLE."""
        self.clear()
        for c in self.children:
            c.reset()
        self.status = IDLE


class DecoratorNode(ControlNode):
    """Base of decorators: exactly one child, ``self.child``."""

    kind = "decorator"

    @property
    def child(self) -> RuntimeNode:
        """The only child."""
        return self.children[0]


class ActionNode(RuntimeNode):
    """Base of action leaves."""

    kind = "action"


class ConditionNode(RuntimeNode):
    """Base of condition leaves."""

    kind = "condition"


class StatefulActionNode(ActionNode):
    """BT.CPP's ``StatefulActionNode``: ``on_start`` when IDLE, ``on_running`` when RUNNING.

    Quirk kept: ticked while it still holds SUCCESS/FAILURE (the parent never reset it), it returns
    that stale status without calling anything.
    """

    def on_start(self) -> int:
        """Start the action; return RUNNING, SUCCESS or FAILURE."""
        return SUCCESS

    def on_running(self) -> int:
        """Called on ticks while RUNNING."""
        return SUCCESS

    def on_halted(self) -> None:  # type: ignore[override]
        """Called when halted while RUNNING."""

    def execute_tick(self) -> int:
        """Dispatch to on_start / on_running."""
        prev = self.status
        if prev == IDLE:
            st = self.on_start()
        elif prev == RUNNING:
            st = self.on_running()
        else:
            return prev
        if st == IDLE or st == SKIPPED:
            raise self.fail(f"action '{self.name}' returned {status_name(st)}")
        self.status = st
        return st

    def halt(self) -> None:
        """Call on_halted, go IDLE."""
        self.on_halted()
        self.status = IDLE


# --------------------------------------------------------------------------------------------
# Pre/post-condition scripts (reference §A.10)
# --------------------------------------------------------------------------------------------


def install_conditions(node: RuntimeNode, scripts: dict[str, CompiledScript]) -> None:
    """Wrap ``node.execute_tick`` with its pre/post-condition scripts, if it has any.

    ``scripts`` maps attribute names (``_failureIf`` …) to compiled scripts. ``_onHalted`` is kept
    on the node (``reset()`` runs it); the others become a wrapper around the node's own tick.

    When a pre-condition decides a tick, the node's own tick is not called (BT.CPP's ``executeTick``):
    the wrapper stores the status (not SKIPPED) and records the attribute in
    ``node.precondition_fired``, which it sets back to None on every tick the node's own tick runs.
    A post-condition that raises is a :class:`PostConditionError` carrying the tick's status.
    """
    node.halted_script = scripts.get("_onHalted")
    failure_if = scripts.get("_failureIf")
    success_if = scripts.get("_successIf")
    skip_if = scripts.get("_skipIf")
    while_ = scripts.get("_while")
    on_success = scripts.get("_onSuccess")
    on_failure = scripts.get("_onFailure")
    post = scripts.get("_post")
    if not any((failure_if, success_if, skip_if, while_, on_success, on_failure, post)):
        return
    inner: Callable[[], int] = node.execute_tick
    bb = node.bb
    has_post = on_success is not None or on_failure is not None or post is not None

    def post_scripts(st: int) -> None:
        try:
            if st == SUCCESS:
                if on_success is not None:
                    on_success.run(bb)
                if post is not None:
                    post.run(bb)
            elif st == FAILURE:
                if on_failure is not None:
                    on_failure.run(bb)
                if post is not None:
                    post.run(bb)
        except ScriptRuntimeError as exc:  # the tick itself completed: say with which status
            raise PostConditionError(str(exc), node, st) from None

    def execute_tick() -> int:
        prev = node.status
        st = IDLE
        fired: str | None = None
        if prev == IDLE or prev == SKIPPED:
            if failure_if is not None and failure_if.test(bb):
                st, fired = FAILURE, "_failureIf"
            elif success_if is not None and success_if.test(bb):
                st, fired = SUCCESS, "_successIf"
            elif skip_if is not None and skip_if.test(bb):
                st, fired = SKIPPED, "_skipIf"
            elif while_ is not None and not while_.test(bb):
                st, fired = SKIPPED, "_while"
        elif prev == RUNNING and while_ is not None and not while_.test(bb):
            node.precondition_fired = "_while"
            node.reset()
            return SKIPPED
        node.precondition_fired = fired
        if fired is None:
            st = inner()
        elif st == SKIPPED:
            return SKIPPED
        else:
            node.status = st
        if has_post:
            post_scripts(st)
        return st

    def guarded_tick() -> int:
        try:
            return execute_tick()
        except ScriptRuntimeError as exc:  # from a pre/post script of this node
            raise NodeRuntimeError(str(exc), node) from None

    node.execute_tick = guarded_tick  # type: ignore[method-assign]


# --------------------------------------------------------------------------------------------
# Observation (only when an observer is attached)
# --------------------------------------------------------------------------------------------


def instrument(node: RuntimeNode, observer: Observer) -> None:
    """Wrap one node so that ``observer`` hears its leaf ticks, halts and status changes.

    Call on every node before :meth:`RuntimeNode.prepare`; un-observed trees pay nothing.

    Each status change is reported once: a node reset inside its own tick (a ``_while`` that turned
    false halts it) has reported its change to IDLE already. A leaf whose post-condition raised after
    its tick completed (:class:`PostConditionError`) is still reported (``on_leaf``, ``on_status``)
    before the error goes on.
    """
    inner_tick: Callable[[], int] = node.execute_tick
    inner_reset: Callable[[], None] = node.reset
    on_status = observer.on_status
    on_halt = observer.on_halt
    resets = 0  # resets of this node so far: one during its own tick reported the change to IDLE

    def completed(exc: PostConditionError, old: int, leaf: bool) -> None:
        """Report the tick that completed before its post-condition raised."""
        if exc.node is node:
            if leaf:
                observer.on_leaf(node, exc.status)
            new = node.status
            if new != old:
                on_status(node, old, new)

    if node.is_leaf:
        on_leaf = observer.on_leaf

        def execute_tick() -> int:
            old = node.status
            seen = resets
            try:
                st = inner_tick()
            except PostConditionError as exc:
                completed(exc, old, True)
                raise
            on_leaf(node, st)
            base = old if seen == resets else IDLE
            new = node.status
            if new != base:
                on_status(node, base, new)
            return st

    else:

        def execute_tick() -> int:
            old = node.status
            seen = resets
            try:
                st = inner_tick()
            except PostConditionError as exc:
                completed(exc, old, False)
                raise
            base = old if seen == resets else IDLE
            new = node.status
            if new != base:
                on_status(node, base, new)
            return st

    def reset() -> None:
        nonlocal resets
        old = node.status
        if old == RUNNING:
            on_halt(node)
        resets += 1
        inner_reset()
        if old != IDLE:
            on_status(node, old, IDLE)

    node.execute_tick = execute_tick  # type: ignore[method-assign]
    node.reset = reset  # type: ignore[method-assign]


def walk(node: RuntimeNode) -> list[RuntimeNode]:
    """Every node of the subtree rooted at ``node``, depth first, parents before children."""
    out: list[RuntimeNode] = []
    stack = [node]
    while stack:
        n = stack.pop()
        out.append(n)
        stack.extend(reversed(n.children))
    return out
