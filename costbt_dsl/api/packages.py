"""Node packages: Python code that registers node types, found by name, by file, or by entry point.

A node package is a module with a function ``register(factory)`` that registers its nodes. It is
found three ways:

* installed with pip, declaring an entry point in the group ``costbt_dsl.nodes``
  (``my_robot = "my_robot.nodes:register"``): every command loads it automatically;
* by module name (``--nodes my_robot.nodes`` or ``my_robot.nodes:register_all``);
* by file (``--nodes ./my_nodes.py``).

A package that fails to import, has no ``register``, or raises while registering is one ``NODE001``
diagnostic located at the failing line of its own code, never a traceback.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import os
import sys
import traceback
from collections.abc import Callable
from importlib.metadata import EntryPoint, entry_points
from types import ModuleType
from typing import TYPE_CHECKING, Any

from costbt_dsl.diagnostics import Diagnostic, DiagnosticError, SourceSpan, error

if TYPE_CHECKING:
    from costbt_dsl.api.factory import Factory
    from costbt_dsl.api.registration import Registration

__all__ = ["ENTRY_POINT_GROUP", "installed_packages", "load_installed", "load_source"]

#: The entry-point group node packages declare.
ENTRY_POINT_GROUP = "costbt_dsl.nodes"


def installed_packages() -> list[EntryPoint]:
    """The installed node packages' entry points (not imported), by name."""
    return sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda ep: ep.name)


def _where(exc: BaseException, fallback: str) -> SourceSpan:
    """The line of the package's own code that failed (a SyntaxError's place, else the innermost frame)."""
    if isinstance(exc, SyntaxError) and exc.filename:
        return SourceSpan(exc.filename, exc.lineno or 1, exc.offset or 1)
    frames = traceback.extract_tb(exc.__traceback__)
    costbt = os.path.dirname(os.path.dirname(os.path.abspath(__file__))) + os.sep
    for frame in reversed(frames):
        name = frame.filename
        if not name.startswith("<") and not os.path.abspath(name).startswith(costbt):
            if "importlib" not in name:
                return SourceSpan(name, frame.lineno or 1, 1)
    return SourceSpan(fallback, 1, 1)


def _failure(what: str, exc: BaseException, fallback: str) -> DiagnosticError:
    if isinstance(exc, DiagnosticError):  # a registration problem, located already
        return exc
    message = f"cannot load the node package {what}: {type(exc).__name__}: {exc}"
    return DiagnosticError([error("NODE001", " ".join(message.split()), _where(exc, fallback))])


def _import_file(path: str) -> ModuleType:
    real = os.path.realpath(path)
    digest = hashlib.sha1(real.encode()).hexdigest()[:10]
    name = f"costbt_nodes_{os.path.splitext(os.path.basename(real))[0]}_{digest}"
    module = sys.modules.get(name)
    if module is not None:
        return module
    spec = importlib.util.spec_from_file_location(name, real)
    if spec is None or spec.loader is None:
        raise ImportError(f"{path} is not a Python file")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    folder = os.path.dirname(real)
    if folder not in sys.path:  # its own imports find the modules beside it, as when run as a script
        sys.path.insert(0, folder)
    try:
        spec.loader.exec_module(module)
    except BaseException:
        sys.modules.pop(name, None)
        raise
    return module


def _register_function(target: object, what: str, where: SourceSpan) -> Callable[[Factory], Any]:
    fn = target if not isinstance(target, ModuleType) else getattr(target, "register", None)
    if not callable(fn):
        raise DiagnosticError(
            [error("NODE001", f"the node package {what} defines no register(factory) function", where)]
        )
    return fn  # type: ignore[return-value]


def _run(
    factory: Factory, register: Callable[[Factory], Any], origin: str, what: str, fallback: str
) -> list[Registration]:
    code = getattr(register, "__code__", None)
    if code is not None:  # the same function however the package was reached (file, module, entry point)
        key = (os.path.realpath(code.co_filename), str(code.co_firstlineno))
    else:
        key = (str(getattr(register, "__module__", "")), str(getattr(register, "__qualname__", id(register))))
    if key in factory.loaded_packages:  # installed and named by --nodes too: once is enough
        return []
    factory.loaded_packages.add(key)
    before = dict(factory.registrations)
    try:
        with factory.registering_as(origin):
            register(factory)
    except Exception as exc:  # the package's own code raised
        raise _failure(what, exc, fallback) from None
    return [r for i, r in factory.registrations.items() if before.get(i) is not r]


def _distribution_of(module_name: str) -> str:
    """The name of the installed distribution that provides ``module_name`` (else its top-level package),
    so that a package reads the same in ``costbt nodes`` whether it came by entry point or by ``--nodes``."""
    from importlib.metadata import packages_distributions

    top = module_name.partition(".")[0]
    names = packages_distributions().get(top)
    return names[0] if names else top


def load_source(factory: Factory, source: str) -> list[Registration]:
    """Load the node package ``source`` (a ``.py`` file, a module, or ``module:function``) into ``factory``.

    Raises:
        DiagnosticError: ``NODE001`` as the module docstring says, or what registering raised.
    """
    is_file = source.endswith(".py") or os.sep in source or os.path.isfile(source)
    if is_file:
        what = f"'{source}'"
        if not os.path.isfile(source):
            raise DiagnosticError([error("NODE001", f"no such node package file: {source}", SourceSpan(source, 1, 1))])
        try:
            module = _import_file(source)
        except Exception as exc:
            raise _failure(what, exc, source) from None
        register = _register_function(module, what, SourceSpan(source, 1, 1))
        origin = os.path.basename(source)
        fallback = source
    else:
        module_name, _, attr = source.partition(":")
        what = f"'{source}'"
        try:
            module = importlib.import_module(module_name)
        except Exception as exc:
            raise _failure(what, exc, f"<{module_name}>") from None
        fallback = getattr(module, "__file__", None) or f"<{module_name}>"
        target = getattr(module, attr, None) if attr else module
        if attr and target is None:
            raise DiagnosticError([error("NODE001", f"{module_name} has no '{attr}'", SourceSpan(fallback, 1, 1))])
        register = _register_function(target, what, SourceSpan(fallback, 1, 1))
        origin = _distribution_of(module_name)
    return _run(factory, register, origin, what, fallback)


def load_installed(factory: Factory) -> list[Registration]:
    """Load every installed node package into ``factory`` (entry point group ``costbt_dsl.nodes``).

    Raises:
        DiagnosticError: one ``NODE001`` per failing package, after loading all the others.
    """
    problems: list[Diagnostic] = []
    out: list[Registration] = []
    for ep in installed_packages():
        dist = getattr(ep, "dist", None)
        origin = getattr(dist, "name", None) or ep.name
        what = f"'{ep.name}' ({ep.value})"
        try:
            target = ep.load()
        except Exception as exc:
            problems.extend(_failure(what, exc, f"<{ep.value}>").diagnostics)
            continue
        try:
            register = _register_function(target, what, SourceSpan(f"<{ep.value}>", 1, 1))
            out.extend(_run(factory, register, origin, what, f"<{ep.value}>"))
        except DiagnosticError as exc:
            problems.extend(exc.diagnostics)
    if problems:
        raise DiagnosticError(problems)
    return out
