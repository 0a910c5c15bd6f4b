"""What every command shares: printing diagnostics, exit codes, turning user errors into them."""

from __future__ import annotations

import contextlib
import functools
import os
import sys
from collections.abc import Callable, Collection, Iterable
from enum import Enum
from typing import TYPE_CHECKING, Annotated, NoReturn, ParamSpec, TypeVar

import typer

from costbt_dsl.diagnostics import (
    Diagnostic,
    DiagnosticError,
    SourceSpan,
    error,
    has_errors,
    render_concise,
    render_full,
    render_json,
    sort_key,
)

if TYPE_CHECKING:
    from costbt_dsl.api.factory import Factory
    from costbt_dsl.backend import Backend
    from costbt_dsl.ir.document import Document
    from costbt_dsl.loader import Loaded
    from costbt_dsl.runtime.interrupt import SignalGate
    from costbt_dsl.runtime.trace import TraceFile

EXIT_OK = 0
EXIT_INVALID = 1
EXIT_USAGE = 2
EXIT_FAILURE = 3
EXIT_RAISED = 4

T = TypeVar("T")
P = ParamSpec("P")

#: The ``--allow-unknown`` option every command that loads a document takes.
AllowUnknownOption = Annotated[
    bool, typer.Option("--allow-unknown", help="Accept node IDs without a model (a warning each).")
]
#: The ``--nodes`` option of every command that reads node types: node packages to load.
NodesOption = Annotated[
    list[str] | None,
    typer.Option(
        "--nodes",
        help="Load a node package: a module (pkg.nodes) or a .py file defining register(factory). Repeatable; "
        "installed packages (entry point group costbt_dsl.nodes) load automatically.",
        metavar="PKG_OR_FILE",
    ),
]
#: ``--interfaces DIR`` (repeatable): folders of ROS interface packages (or one package), besides the
#: document's own ``RosInterfaces`` folders, ``$COSTBT_INTERFACE_PATH`` and a sourced workspace.
InterfacesOption = Annotated[
    list[str] | None,
    typer.Option(
        "--interfaces",
        help="A folder of ROS interface packages (or one package: msg/, srv/, action/) for declared ROS "
        "leaves and their type checks; repeatable.",
        metavar="DIR",
    ),
]
#: Set this environment variable to 0 to stop commands loading installed node packages.
AUTOLOAD_ENV = "COSTBT_AUTOLOAD_NODES"

#: The ``-o``/``--output`` option of commands that print one text or write it to a file.
OutputFileOption = Annotated[
    str | None, typer.Option("-o", "--output", help="Write here instead of to stdout.", metavar="OUT")
]


class OutputFormat(str, Enum):
    """How diagnostics and results are printed."""

    text = "text"
    full = "full"
    json = "json"


def print_diagnostics(diags: Iterable[Diagnostic], fmt: OutputFormat = OutputFormat.text) -> None:
    """Write diagnostics to stderr (text: one line each; full: with source and caret) or JSON to stdout."""
    items = list(diags)
    if fmt is OutputFormat.json:
        sys.stdout.write(render_json(items) + "\n")
        return
    sources: dict[str, list[str]] = {}
    for d in items:
        text = render_full(d, sources) if fmt is OutputFormat.full else render_concise(d)
        sys.stderr.write(text + "\n")


def fail(diags: Iterable[Diagnostic], fmt: OutputFormat = OutputFormat.text) -> NoReturn:
    """Print the diagnostics and exit 1."""
    print_diagnostics(diags, fmt)
    raise typer.Exit(EXIT_INVALID)


def usage_error(message: str) -> NoReturn:
    """Print a usage error and exit 2."""
    sys.stderr.write(f"error: {message}\n")
    raise typer.Exit(EXIT_USAGE)


def interruptible(command: Callable[P, T]) -> Callable[P, T]:
    """``command`` with SIGINT and SIGTERM as clean stops: exit 130 or 143 with one line on stderr.

    Inside, both signals raise :class:`~costbt_dsl.runtime.interrupt.Interrupted`; a run halts its
    tree and writes ``halt_tree`` … ``end`` itself (:func:`interrupted_exit`), anything else stops
    where it is. Never a traceback (typer alone would exit 130 silently, and die at once on SIGTERM).
    The console script (:mod:`costbt_dsl.cli.main`) installs the same handlers before typer starts.
    """
    from costbt_dsl.runtime.interrupt import stop_signals

    @functools.wraps(command)
    def wrapper(*args: P.args, **kwargs: P.kwargs) -> T:
        with stop_signals() as gate:
            try:
                return command(*args, **kwargs)
            except KeyboardInterrupt as exc:
                _interrupted(exc, gate, "")
        raise AssertionError("unreachable")  # pragma: no cover

    return wrapper


def interrupted_exit(signum: int, ticks: int) -> NoReturn:
    """A run stopped by ``signum`` after ``ticks`` root tick calls: say so on stderr, exit 128+N."""
    from costbt_dsl.runtime.interrupt import Interrupted, signal_gate

    _interrupted(Interrupted(signum), signal_gate(), f" at tick {ticks}; every running node was halted")


def _interrupted(exc: KeyboardInterrupt, gate: SignalGate | None, detail: str) -> NoReturn:
    """One line on stderr (unless already said for this stop), then exit 128+N."""
    from costbt_dsl.runtime.interrupt import exit_code, signal_name, signum_of

    signum = signum_of(exc)
    if gate is None or not gate.reported:
        sys.stderr.write(f"costbt: interrupted by {signal_name(signum)}{detail}\n")
    if gate is not None:
        gate.reported = True
    raise typer.Exit(exit_code(signum))


def guarded(fn: Callable[[], T], fmt: OutputFormat = OutputFormat.text) -> T:
    """Run ``fn``; a DiagnosticError becomes printed diagnostics and exit 1."""
    try:
        return fn()
    except DiagnosticError as exc:
        fail(exc.diagnostics, fmt)


def exit_for(diags: list[Diagnostic]) -> int:
    """1 when any diagnostic is an error, else 0."""
    return EXIT_INVALID if has_errors(diags) else EXIT_OK


def load_backend(name: str) -> Backend:
    """The backend called ``name``, ready to run here; an unknown or unusable one is a usage error (exit 2)."""
    from costbt_dsl.backend import BackendNotFound, load

    try:
        backend = load(name)
    except BackendNotFound as exc:
        usage_error(str(exc))
    reason = backend.check()
    if reason:
        usage_error(f"backend '{name}' cannot run here: {reason}")
    return backend


def make_factory(nodes: Collection[str] | None, fmt: OutputFormat = OutputFormat.text) -> Factory:
    """A factory with the installed node packages and those of ``--nodes``; a failing one is exit 1.

    Every failing package is reported (one ``NODE001`` line each), not just the first.
    """
    from costbt_dsl.api.factory import Factory

    factory = Factory()
    problems: list[Diagnostic] = []
    if os.environ.get(AUTOLOAD_ENV, "1") != "0":
        try:
            factory.load_installed()
        except DiagnosticError as exc:
            problems.extend(exc.diagnostics)
    for source in nodes or ():
        try:
            factory.load_nodes(source)
        except DiagnosticError as exc:
            problems.extend(exc.diagnostics)
    if problems:
        fail(problems, fmt)
    return factory


def load_for_run(
    file: str,
    known_leaves: Collection[str],
    allow_unknown: bool,
    fmt: OutputFormat,
    factory: Factory | None = None,
    interfaces: Collection[str] = (),
) -> tuple[Loaded, list[Diagnostic]]:
    """Load ``file`` for a backend whose scripted or simulated leaves are ``known_leaves``.

    Node IDs without a model are accepted when the backend names leaves or ``--allow-unknown`` is
    given (a warning each only with the option). Node types are ``factory``'s (default: the
    built-ins). ``interfaces`` are ``--interfaces`` folders for the type checks of declared ROS
    leaves. Errors are printed and exit 1; the other diagnostics (the factory's own warnings among
    them) come back sorted by place, for the caller to print.
    """
    from costbt_dsl.loader import load

    loaded = load(
        file,
        allow_unknown=bool(known_leaves) or allow_unknown,
        known_leaves=known_leaves,
        warn_unknown=allow_unknown,
        catalogue=factory.catalogue if factory is not None else None,
        interfaces=tuple(interfaces),
    )
    extra = factory.diagnostics if factory is not None else []
    diags = sorted([*extra, *loaded.diagnostics], key=sort_key)
    if has_errors(diags):
        fail(diags, fmt)
    return loaded, diags


def check_trace_option(trace: str | None, option: str = "--trace") -> None:
    """An empty ``--trace`` is a usage error (exit 2): it used to write nothing, silently."""
    check_path_option(trace, option)


def check_path_option(value: object, option: str, what: str = "a file name") -> None:
    """An empty path option (``--plots ''``, ``-o ''``) is a usage error (exit 2), not a silent no-op."""
    if value is not None and not str(value).strip():
        usage_error(f"{option} needs {what} (got an empty one)")


def open_trace_file(
    stack: contextlib.ExitStack,
    path: str,
    fmt: OutputFormat,
    inputs: Iterable[str] = (),
    held: bool = False,
    strict: bool = False,
) -> TraceFile:
    """``path`` opened for one run's trace (its folder made, locked), closed with ``stack``.

    Args:
        stack: closes the file.
        path: the trace file.
        fmt: how to print a refusal.
        inputs: the run's input files; a trace that is one of them is refused (RUN004).
        held: keep the file's content until :meth:`TraceFile.begin` (see :class:`TraceFile`).
        strict: writes raise their OSError (else it is kept for :func:`trace_write_failure`).

    A file that cannot be opened is RUN002, one another run writes is RUN005; each one located
    line and exit 1, with the file untouched.
    """
    from costbt_dsl.runtime.trace import TraceFile, TraceFileError

    try:
        folder = os.path.dirname(path)
        if folder:
            os.makedirs(folder, exist_ok=True)
        trace = TraceFile.open(path, inputs, held=held, strict=strict)
    except OSError as exc:
        fail([error("RUN002", f"cannot write the trace: {exc.strerror or exc}", SourceSpan(path, 1, 1))], fmt)
    except TraceFileError as exc:
        fail([error(exc.code, exc.message, SourceSpan(path, 1, 1))], fmt)
    stack.callback(trace.close)
    return trace


def trace_write_failure(trace: TraceFile | None) -> Diagnostic | None:
    """RUN006 when writing ``trace`` failed (a full disk, an I/O error): the run went on, the trace stopped."""
    if trace is None or trace.error is None:
        return None
    reason = trace.error.strerror or str(trace.error)
    message = f"cannot write the trace: {reason}; it ends after its last complete line"
    return error("RUN006", message, SourceSpan(trace.path, 1, 1))


def read_document(path: str) -> Document:
    """The document at ``path`` in any syntax; one that cannot be read prints its diagnostics and exits 1.

    Warnings are printed (each once, sorted by place) and the document is returned.
    """
    from costbt_dsl.frontends import load_document

    document, diagnostics = load_document(path)
    diagnostics = sorted(dict.fromkeys(diagnostics), key=sort_key)
    if document is None or has_errors(diagnostics):
        fail(diagnostics, OutputFormat.text)
    print_diagnostics(diagnostics, OutputFormat.text)
    return document


def write_text(path: str, text: str, inputs: Iterable[str] = ()) -> None:
    """Write ``text`` to ``path`` (folders made, ``\\n`` line ends), never into an input, a FIFO or a device.

    A refusal or a failure is one located line (``OUT001``–``OUT003``, :mod:`costbt_dsl.cli.output`)
    and exit 1; an existing file is untouched by a refusal.
    """
    from costbt_dsl.cli.output import OutputError, write_output

    try:
        write_output(path, text.encode("utf-8"), inputs)
    except OutputError as exc:
        fail([error(exc.code, exc.message, SourceSpan(path, 1, 1))])


def check_output_file(path: str, inputs: Iterable[str] = ()) -> None:
    """Refuse ``path`` for a file another program writes (not regular, an input: one located line, exit 1)."""
    from costbt_dsl.cli.output import OutputError, check_output

    try:
        check_output(path, inputs)
    except OutputError as exc:
        fail([error(exc.code, exc.message, SourceSpan(path, 1, 1))])


def document_inputs(file: str | None, document: Document | None, *others: str | None) -> list[str]:
    """Every file a command reads: ``file``, the document's includes, and the other files given."""
    out = [f for f in (file, *others) if f]
    if document is not None:
        out.extend(d.path for d in document.all_documents())
    return out
