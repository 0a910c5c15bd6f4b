"""``Factory``: register node types from Python, load documents, create trees (BT.CPP's ``BehaviorTreeFactory``).

>>> from costbt_dsl import Factory, NodeStatus
>>> factory = Factory()
>>> @factory.condition("BatteryOk")
... def battery_ok(node):
...     return True
>>> tree = factory.create_tree_from_text(
...     '<root BTCPP_format="4"><BehaviorTree ID="Main"><BatteryOk/></BehaviorTree></root>')
>>> tree.tick_once()
<NodeStatus.SUCCESS: 2>

A factory holds the built-in nodes (BT.CPP 4.10's and costbt's) plus what you register. Its
:attr:`~Factory.catalogue` is what every document is checked against, so a tree that uses a port
your Python declaration lacks, or leaves a required one unset, gets the same located diagnostics
(``PORT201``, ``PORT202`` …) as a ``<TreeNodesModel>`` declaration would give; a declaration in
Python wins over a ``<TreeNodesModel>`` entry of the same ID. Every problem is raised as one
:class:`~costbt_dsl.DiagnosticError` carrying the list of diagnostics the command line prints.
"""

from __future__ import annotations

import io
import os
from collections.abc import Callable, Collection, Iterable, Mapping, Sequence
from dataclasses import replace
from typing import IO, TYPE_CHECKING, Any, TypeVar, cast, overload

from costbt_dsl.api.registration import Registration, caller_span, registration_for
from costbt_dsl.api.tree import Tree, node_observers, run_fanout
from costbt_dsl.diagnostics import Diagnostic, DiagnosticError, SourceSpan, error, sort_key, warning
from costbt_dsl.ir.catalogue import Catalogue, PortSpec

if TYPE_CHECKING:
    from costbt_dsl.compile.lower import LeafFactory
    from costbt_dsl.loader import Loaded
    from costbt_dsl.runtime.blackboard import Blackboard
    from costbt_dsl.runtime.clock import Clock
    from costbt_dsl.runtime.engine import Tree as EngineTree
    from costbt_dsl.runtime.node import RuntimeNode

__all__ = ["Factory"]

#: The methods an observer has (at least one of them).
_OBSERVER_METHODS = (
    "on_leaf",
    "on_halt",
    "on_status",
    "on_tick",
    "on_root",
    "on_halt_tree",
    "on_blackboard",
    "on_error",
    "on_end",
    "on_event",
)

F = TypeVar("F", bound=Callable[..., Any])
_SYNTAXES = ("xml", "yaml", "cbt")


class Factory:
    """Node types by ID, and the way from a document to a running tree.

    Example::

        factory = Factory()
        factory.register(Dock)                       # a StatefulActionNode subclass
        factory.load_nodes("my_robot_nodes")         # a node package (module, or a .py file)
        tree = factory.create_tree("trees/dock.xml")
        tree.tick_while_running(0.05)
    """

    def __init__(self) -> None:
        self._registrations: dict[str, Registration] = {}
        self._catalogue: Catalogue | None = None
        self._origin = "python"
        #: Warnings found while loading node packages (``NODE004``: an ID implemented twice).
        self.diagnostics: list[Diagnostic] = []
        #: The ``register`` functions already run (module, name): a package loads once however it is named.
        self.loaded_packages: set[tuple[str, str]] = set()

    # -- registering ---------------------------------------------------------------------------
    def register(
        self,
        target: type | Callable[..., Any],
        id: str | None = None,
        *,
        kind: str | None = None,
        ports: Sequence[PortSpec] | None = None,
        description: str | None = None,
        params: Mapping[str, Any] | None = None,
        replace: bool = False,
    ) -> Registration:
        """Register a node type (BT.CPP's ``registerNodeType<T>(id)``).

        Args:
            target: a subclass of a node base (:class:`~costbt_dsl.SyncActionNode`, …), or a function
                ``fn(node)`` (``async def`` for an async action).
            id: the node ID in trees (default: the class's ``node_id``, else its or the function's name).
            kind: for a function, ``action`` (default) or ``condition``; for a class it is checked.
            ports: the ports (default: the class's ``provided_ports``).
            description: shown by ``costbt nodes`` and in the palette (default: the docstring's first line).
            params: for a class, keyword arguments passed to every instance's ``setup(**params)``.
            replace: replace an earlier registration of the same ID instead of refusing it.

        Raises:
            DiagnosticError: ``NODE002`` (a built-in or already registered ID, not a node) or ``NODE003``
                (bad ports), located at the class or function.
        """
        reg = registration_for(
            target, id, kind=kind, ports=ports, description=description, params=params, origin=self._origin
        )
        builtin = Catalogue.builtin()
        if reg.id in builtin:
            where = reg.source or caller_span()
            raise DiagnosticError(
                [error("NODE002", f"'{reg.id}' is a built-in node type and cannot be replaced", where)]
            )
        old = self._registrations.get(reg.id)
        if old is not None and not replace:
            where = reg.source or caller_span()
            first = f" (first by {old.origin}" + (f" at {old.source}" if old.source else "") + ")"
            raise DiagnosticError([error("NODE002", f"'{reg.id}' is registered already{first}", where)])
        self._registrations[reg.id] = reg
        self._catalogue = None
        return reg

    @overload
    def action(self, id: F) -> F: ...

    @overload
    def action(
        self, id: str | None = None, *, ports: Sequence[PortSpec] = (), description: str | None = None
    ) -> Callable[[F], F]: ...

    def action(
        self, id: str | F | None = None, *, ports: Sequence[PortSpec] = (), description: str | None = None
    ) -> F | Callable[[F], F]:
        """Decorator: register a function ``fn(node)`` (or ``async def``) as an action.

        ``@factory.action`` uses the function's name as the ID; ``@factory.action("Say", ports=[...])``
        names it. The function is returned unchanged.
        """
        return self._function_decorator("action", id, ports, description)

    @overload
    def condition(self, id: F) -> F: ...

    @overload
    def condition(
        self, id: str | None = None, *, ports: Sequence[PortSpec] = (), description: str | None = None
    ) -> Callable[[F], F]: ...

    def condition(
        self, id: str | F | None = None, *, ports: Sequence[PortSpec] = (), description: str | None = None
    ) -> F | Callable[[F], F]:
        """Decorator: register a function ``fn(node)`` returning a status or a bool as a condition."""
        return self._function_decorator("condition", id, ports, description)

    def _function_decorator(
        self,
        kind: str,
        id: str | Callable[..., Any] | None,
        ports: Sequence[PortSpec],
        description: str | None,
    ) -> Any:
        if callable(id):  # used bare: @factory.action
            self.register(id, kind=kind)
            return id
        name = id

        def decorate(fn: F) -> F:
            self.register(fn, name, kind=kind, ports=list(ports), description=description)
            return fn

        return decorate

    def unregister(self, node_id: str) -> bool:
        """Forget the registration of ``node_id``; False when there was none."""
        found = self._registrations.pop(node_id, None) is not None
        self._catalogue = None
        return found

    @property
    def registrations(self) -> Mapping[str, Registration]:
        """Every registration by ID."""
        return dict(self._registrations)

    def registration(self, node_id: str) -> Registration | None:
        """The registration of ``node_id``, if any."""
        return self._registrations.get(node_id)

    @property
    def catalogue(self) -> Catalogue:
        """The built-in node types plus every registered one (what documents are checked against)."""
        if self._catalogue is None:
            self._catalogue = Catalogue.builtin().with_specs(r.spec for r in self._registrations.values())
        return self._catalogue

    def node_classes(self) -> dict[str, type[RuntimeNode]]:
        """Node ID → class for the built-ins and every registration (what the tree builder uses)."""
        from costbt_dsl.runtime.registry import builtin_node_classes

        classes = builtin_node_classes()
        classes.update((r.id, r.node_class) for r in self._registrations.values())
        return classes

    def copy(self) -> Factory:
        """A factory with the same registrations; registering in one does not change the other."""
        other = Factory()
        other._registrations = dict(self._registrations)
        other.diagnostics = list(self.diagnostics)
        other.loaded_packages = set(self.loaded_packages)
        return other

    def with_backend(self, backend: str, registrations: Iterable[Registration]) -> Factory:
        """A copy in which a backend's own leaves win (the documented rule: the backend's world wins).

        Each ID the user's factory also implements gets a ``NODE004`` warning in the copy's
        :attr:`diagnostics`, so the choice is visible.
        """
        other = self.copy()
        for reg in registrations:
            mine = other._registrations.get(reg.id)
            if mine is not None and mine.origin != reg.origin:
                where = mine.source or SourceSpan("<python>", 1, 1)
                message = f"'{reg.id}' from {mine.origin} is not used: the {backend} backend implements it"
                other.diagnostics.append(warning("NODE004", message, where))
            other._registrations[reg.id] = reg
        other._catalogue = None
        return other

    # -- node packages -------------------------------------------------------------------------
    def load_nodes(self, source: str) -> list[Registration]:
        """Load a node package: an importable module (``my_pkg.nodes``, ``my_pkg.nodes:register``) or a ``.py`` file.

        The module's ``register(factory)`` function is called with this factory. Returns what it
        registered.

        Raises:
            DiagnosticError: ``NODE001`` (it cannot be imported, has no ``register``, or raised), located
                at the failing line of the package when Python says which; or what ``register`` raised.
        """
        from costbt_dsl.api.packages import load_source

        return load_source(self, source)

    def load_installed(self) -> list[Registration]:
        """Load every installed node package (entry point group ``costbt_dsl.nodes``).

        Raises:
            DiagnosticError: one ``NODE001`` per package that fails; the others are loaded.
        """
        from costbt_dsl.api.packages import load_installed

        return load_installed(self)

    def registering_as(self, origin: str) -> _Origin:
        """Context manager: registrations made inside it record ``origin`` (a node package's name)."""
        return _Origin(self, origin)

    # -- documents -----------------------------------------------------------------------------
    def load(
        self,
        source: str | os.PathLike[str],
        *,
        allow_unknown: bool = False,
        known_leaves: Collection[str] | None = None,
        warn_unknown: bool | None = None,
        interfaces: Sequence[str] = (),
    ) -> Loaded:
        """Read and validate a document file (XML, YAML, ``.cbt``, or a ``.graph.json``); never raises.

        The result's ``diagnostics`` are what ``costbt validate`` prints; ``ok`` is False when one
        is an error. ``allow_unknown`` is ``--allow-unknown``; ``interfaces`` are ``--interfaces``
        folders (ROS interface packages for the checks of declared ROS leaves).
        """
        from costbt_dsl.loader import load

        return load(os.fspath(source), allow_unknown, known_leaves, warn_unknown, self.catalogue, interfaces)

    def load_text(self, text: str, syntax: str = "xml", *, path: str = "<text>", allow_unknown: bool = False) -> Loaded:
        """Read and validate a document given as text in ``syntax`` (``xml``, ``yaml`` or ``cbt``); never raises."""
        from costbt_dsl.frontends import parse_cbt_string, parse_xml_string, parse_yaml_string
        from costbt_dsl.loader import Loaded, load_checked

        parsers = {"xml": parse_xml_string, "yaml": parse_yaml_string, "cbt": parse_cbt_string}
        parse = parsers.get(syntax)
        if parse is None:
            diag = error("SRC002", f"unknown syntax '{syntax}' (xml, yaml or cbt)", SourceSpan(path, 1, 1))
            return Loaded(None, self.catalogue, None, [diag], False)
        document, diagnostics = parse(text, path)
        if document is None:
            ordered = sorted(dict.fromkeys(diagnostics), key=sort_key)
            return Loaded(None, self.catalogue, None, ordered, False)
        return load_checked(document, diagnostics, allow_unknown, catalogue=self.catalogue)

    def create_tree(
        self,
        source: Loaded | str | os.PathLike[str],
        *,
        main_tree: str | None = None,
        blackboard: Blackboard | Mapping[str, object] | None = None,
        clock: Clock | None = None,
        observers: Iterable[object] = (),
        trace: str | os.PathLike[str] | IO[str] | None = None,
        allow_unknown: bool = False,
    ) -> Tree:
        """Create the main tree (or ``main_tree``) of a document, ready to tick.

        Args:
            source: a file path, or what :meth:`load` / :meth:`load_text` returned.
            main_tree: the tree to create instead of the document's main tree.
            blackboard: the root blackboard, or initial values for it.
            clock: the tree's clock (default: wall time; pass a ``VirtualClock`` for simulated time).
            observers: :class:`~costbt_dsl.Observer` objects (yours, a trace writer …).
            trace: write costbt's JSONL trace here (a path, folders made, or an open text stream).
            allow_unknown: accept node IDs without a model (``--allow-unknown``).

        Raises:
            DiagnosticError: the document has errors, names an unknown tree, or cannot be built.
        """
        from costbt_dsl.runtime.blackboard import Blackboard
        from costbt_dsl.runtime.clock import WallClock

        loaded = source if not isinstance(source, str | os.PathLike) else self.load(source, allow_unknown=allow_unknown)
        loaded = self._checked(loaded, main_tree)
        if blackboard is None or isinstance(blackboard, Blackboard):
            bb = blackboard
        else:
            bb = Blackboard()
            for key, value in blackboard.items():
                bb.set(key, value)
        from costbt_dsl.runtime.trace import TraceWriter

        given = list(observers)
        for o in given:
            if not any(callable(getattr(o, m, None)) for m in _OBSERVER_METHODS):
                raise TypeError(f"{o!r} is not an observer: subclass costbt_dsl.Observer and override what you need")
        writer: TraceWriter | None = None
        if trace is not None:  # into memory until the tree is built: a tree that fails leaves the file alone
            into = io.StringIO() if isinstance(trace, str | os.PathLike) else trace
            writer = TraceWriter(into, loaded.main_tree or "", "python", "once")
            given.append(writer)
        engine = self.build(loaded, clock=clock or WallClock(), blackboard=bb, observers=given)
        owned: list[IO[str]] = []
        if writer is not None and isinstance(trace, str | os.PathLike):
            inputs = [d.path for d in loaded.document.all_documents()] if loaded.document is not None else []
            owned.append(self._open_trace(os.fspath(trace), writer, inputs))
        return Tree(engine, loaded, run_fanout(given), owned)

    def create_tree_from_text(self, text: str, syntax: str = "xml", *, path: str = "<text>", **options: Any) -> Tree:
        """:meth:`create_tree` of a document given as text (``syntax``: ``xml``, ``yaml`` or ``cbt``).

        ``path`` is the name diagnostics give the text; the other options are :meth:`create_tree`'s.
        """
        allow_unknown = bool(options.pop("allow_unknown", False))
        return self.create_tree(self.load_text(text, syntax, path=path, allow_unknown=allow_unknown), **options)

    def build(
        self,
        loaded: Loaded,
        *,
        leaf_factory: LeafFactory | None = None,
        leaf_first: Collection[str] = (),
        clock: Clock | None = None,
        blackboard: Blackboard | None = None,
        observers: Iterable[object] = (),
        services: Mapping[str, object] | None = None,
    ) -> EngineTree:
        """The runtime tree of a valid document, for backends (the public way is :meth:`create_tree`).

        ``leaf_factory`` builds the leaves no registration implements (a backend's scripted
        leaves); ``leaf_first`` names leaves it builds even when a registration exists; ``services``
        are a backend's objects its nodes find in ``ctx.services`` from ``setup()`` on.

        Raises:
            DiagnosticError: as :meth:`create_tree`.
        """
        from costbt_dsl.compile.build import build_program

        return build_program(
            loaded,
            leaf_factory or _no_leaf,  # type: ignore[arg-type]
            clock=clock,
            blackboard=blackboard,
            observers=node_observers(observers),  # type: ignore[arg-type]
            classes=self.node_classes(),
            leaf_first=leaf_first,
            services=services,
        )

    def _checked(self, loaded: Loaded, main_tree: str | None) -> Loaded:
        if not loaded.ok or loaded.document is None:
            raise DiagnosticError(loaded.diagnostics or [error("BLD001", "no document", SourceSpan("<input>", 1, 1))])
        if main_tree is not None and main_tree != loaded.main_tree:
            trees = loaded.document.tree_map()
            if main_tree not in trees:
                known = ", ".join(sorted(trees)) or "none"
                raise DiagnosticError(
                    [error("BT124", f"no tree '{main_tree}' in the document (trees: {known})", loaded.document.span)]
                )
            loaded = replace(loaded, main_tree=main_tree)
        return loaded

    @staticmethod
    def _open_trace(path: str, writer: object, inputs: list[str]) -> IO[str]:
        """Open ``path`` (folders made) for ``writer`` and write what it buffered (its ``start`` line).

        As the command line opens it (:class:`~costbt_dsl.runtime.trace.TraceFile`): one writer at a
        time (RUN005), never one of the tree's own files (RUN004); a write that fails (a full disk)
        raises its OSError, with the file cut back to its last whole line.
        """
        from costbt_dsl.runtime.trace import TraceFile, TraceFileError

        buffered = writer.stream  # type: ignore[attr-defined]
        folder = os.path.dirname(path)
        try:
            if folder:
                os.makedirs(folder, exist_ok=True)
            stream = TraceFile.open(path, inputs, strict=True)  # closed by Tree.close
        except OSError as exc:
            problem = error("RUN002", f"cannot write the trace: {exc}", SourceSpan(path, 1, 1))
            raise DiagnosticError([problem]) from None
        except TraceFileError as exc:
            raise DiagnosticError([error(exc.code, exc.message, SourceSpan(path, 1, 1))]) from None
        try:
            stream.write(buffered.getvalue())
            stream.flush()
        except OSError as exc:
            stream.close()
            problem = error("RUN006", f"cannot write the trace: {exc.strerror or exc}", SourceSpan(path, 1, 1))
            raise DiagnosticError([problem]) from None
        writer.stream = stream  # type: ignore[attr-defined]
        return cast("IO[str]", stream)

    def __repr__(self) -> str:
        return f"<Factory {len(self._registrations)} registered>"


class _Origin:
    """See :meth:`Factory.registering_as`."""

    def __init__(self, factory: Factory, origin: str) -> None:
        self.factory = factory
        self.origin = origin
        self.previous = factory._origin

    def __enter__(self) -> Factory:
        self.previous = self.factory._origin
        self.factory._origin = self.origin
        return self.factory

    def __exit__(self, *exc: object) -> None:
        self.factory._origin = self.previous


def _no_leaf(*args: object) -> None:
    """The leaf factory of a plain factory: nothing beyond the registrations."""
    return None
