"""Backends are plugins: found by name in the entry-point group ``costbt_dsl.backends``, loaded lazily.

The core never imports a backend by name. A backend supplies the leaf implementations, the world
state on the blackboard and the clock, and runs the tree (usually with
:func:`costbt_dsl.runtime.runner.run`). A backend that cannot run says why through
:meth:`Backend.check`; a plugin that fails to import is reported with its reason and skipped.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib.metadata import EntryPoint, entry_points
from typing import IO, TYPE_CHECKING, Any, Protocol, runtime_checkable

from costbt_dsl.runtime.runner import RunObserver, RunOptions, RunOutcome

if TYPE_CHECKING:
    from costbt_dsl.api.factory import Factory
    from costbt_dsl.diagnostics import Diagnostic
    from costbt_dsl.loader import Loaded

ENTRY_POINT_GROUP = "costbt_dsl.backends"


@dataclass(frozen=True)
class RunRequest:
    """Everything a user asked of a run, for the backend.

    ``options.ticks`` / ``options.tick_mode`` may be overridden by a backend's own script or scenario
    file, as SPEC.md §8 allows; flags given on the command line (``ticks_given`` …) win.
    ``factory`` holds the node types of the run (the user's registrations and node packages, with
    the backend's own leaves winning, see :func:`backend_factory`); None: the backend's own only.
    """

    options: RunOptions
    script: str | None = None
    scenario: str | None = None
    seed: int = 0
    trace: IO[str] | None = None
    plots: str | None = None
    allow_unknown: bool = False
    ticks_given: bool = False
    tick_mode_given: bool = False
    extra: dict[str, object] = field(default_factory=dict)
    factory: Any = None


@runtime_checkable
class Backend(Protocol):
    """What every backend offers."""

    name: str
    description: str

    def check(self) -> str | None:
        """None when the backend can run here, else why not (e.g. which package is missing)."""
        ...

    def run(self, loaded: Loaded, request: RunRequest, observer: RunObserver | None = None) -> RunOutcome:
        """Run the loaded document's main tree, reporting to ``observer`` (a trace writer, say).

        Raises DiagnosticError for invalid backend input (a script, a scenario).
        """
        ...

    def leaf_names(self, request: RunRequest) -> set[str]:
        """Leaf names or IDs the backend implements without a node model (dry-run: the scripted ones)."""
        ...


def backend_warnings(backend: Backend, loaded: Loaded, request: RunRequest) -> list[Diagnostic]:
    """What the backend warns about its own input against the document, before the run.

    Optional for a backend: one that defines ``warnings(loaded, request)`` returns diagnostics (the
    dry-run warns of a script leaf the tree does not have, DRY007). Raises DiagnosticError for bad input.
    """
    method = getattr(backend, "warnings", None)
    return list(method(loaded, request)) if callable(method) else []


def backend_factory(backend: Backend, factory: Factory | None = None) -> Factory:
    """``factory`` (default: a new one) with the backend's own node types added; they win over the user's.

    A backend lists its node types through an optional ``node_types()`` method (classes written
    with the public API); an ID the user's factory also implements gets a ``NODE004`` warning in the
    result's ``diagnostics``, and ``costbt nodes --backend NAME`` shows which implementation is used.
    Their specs have the origin ``backend``: a document may define a tree with the ID of a backend
    leaf (the paper's ``PickAndPlace`` subtree beside the sim's ``PickAndPlace`` action).
    """
    import dataclasses

    from costbt_dsl.api.factory import Factory
    from costbt_dsl.api.registration import registration_for

    base = factory if factory is not None else Factory()
    method = getattr(backend, "node_types", None)
    if not callable(method):
        return base
    origin = f"{backend.name} backend"
    registrations = []
    for cls in method():
        reg = registration_for(cls, origin=origin)
        # origin "backend": a document's tree of the same ID wins over the leaf (no BT123/SUB308)
        registrations.append(dataclasses.replace(reg, spec=dataclasses.replace(reg.spec, origin="backend")))
    return base.with_backend(backend.name, registrations)


def effective_tick_mode(backend: Backend, request: RunRequest) -> str:
    """The tick mode a run of ``request`` will use: a backend's script or scenario may set it (SPEC.md §8).

    A backend tells through an optional ``tick_mode(request)`` method; without one, the request's.

    Raises:
        DiagnosticError: the backend's script or scenario is invalid.
    """
    method = getattr(backend, "tick_mode", None)
    return str(method(request)) if callable(method) else request.options.tick_mode


@dataclass(frozen=True)
class BackendInfo:
    """A discovered backend: its name, entry point, and (once loaded) the object or the load error."""

    name: str
    entry_point: EntryPoint
    backend: Backend | None = None
    error: str | None = None


class BackendNotFound(LookupError):
    """No backend of that name is installed (or it failed to load); the message says which exist."""


def discover() -> dict[str, EntryPoint]:
    """Installed backends by name (not imported)."""
    return {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP)}


def load(name: str) -> Backend:
    """Import and instantiate the backend ``name``.

    Raises:
        BackendNotFound: no such backend, or its plugin failed to import (the reason is in the message).
    """
    eps = discover()
    ep = eps.get(name)
    if ep is None:
        known = ", ".join(sorted(eps)) or "none"
        raise BackendNotFound(f"no backend named '{name}' (installed: {known})")
    try:
        factory = ep.load()
        backend = factory()
    except Exception as exc:  # a broken plugin is reported, never fatal to the core
        raise BackendNotFound(f"backend '{name}' failed to load: {type(exc).__name__}: {exc}") from None
    return backend  # type: ignore[no-any-return]


def list_backends() -> list[BackendInfo]:
    """Every installed backend, loaded, each with its viability or load error."""
    out: list[BackendInfo] = []
    for name, ep in sorted(discover().items()):
        try:
            backend = load(name)
        except BackendNotFound as exc:
            out.append(BackendInfo(name, ep, None, str(exc)))
            continue
        out.append(BackendInfo(name, ep, backend, backend.check()))
    return out
