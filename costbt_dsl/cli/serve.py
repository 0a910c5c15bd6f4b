"""``costbt serve FILE --backend sim|ros2 [--scenario SC.yaml] [--host H] [--port P]``: the worker's page.

Runs the tree on the backend at wall-clock pace and serves the worker's page (``/``) and the
operator's page (``/operator``) until Ctrl-C or SIGTERM, which halt the tree (the trace gets
``halt_tree`` and ``end``) and exit 0. Needs the ``[gui]`` extra (starlette, uvicorn; qrcode for
the QR code).
"""

from __future__ import annotations

import contextlib
import functools
import ipaddress
import signal
import socket
import sys
from typing import IO, TYPE_CHECKING, Annotated, cast

import typer

from costbt_dsl.cli.common import (
    EXIT_INVALID,
    EXIT_OK,
    AllowUnknownOption,
    NodesOption,
    OutputFormat,
    check_path_option,
    check_trace_option,
    fail,
    guarded,
    load_backend,
    load_for_run,
    make_factory,
    open_trace_file,
    print_diagnostics,
    trace_write_failure,
    usage_error,
)
from costbt_dsl.diagnostics import SourceSpan, error

if TYPE_CHECKING:
    from costbt_dsl.runtime.trace import TraceFile

__all__ = ["serve"]

#: Backends ``serve`` can drive.
SERVE_BACKENDS = ("sim", "ros2")


def serve(
    file: Annotated[str, typer.Argument(help="The document to run.", metavar="FILE")],
    backend: Annotated[str, typer.Option("--backend", help="sim, or ros2 (a ROS 2 robot over Cyclone DDS).")] = "sim",
    scenario: Annotated[
        str | None,
        typer.Option(
            "--scenario",
            help="Scenario (YAML): the sim's cell; on ros2 applied as by costbt run (workers, period, tasks, "
            "blackboard, landmarks).",
        ),
    ] = None,
    host: Annotated[
        str, typer.Option("--host", help="Address to listen on; anything but loopback needs the printed token.")
    ] = "127.0.0.1",
    port: Annotated[int, typer.Option("--port", min=0, max=65535, help="TCP port (0: any free port).")] = 8000,
    speed: Annotated[
        float, typer.Option("--speed", min=0.01, max=1000.0, help="Backend seconds per wall second (sim only).")
    ] = 1.0,
    seed: Annotated[
        int | None, typer.Option("--seed", help="Random seed (sim only; wins over the scenario's).")
    ] = None,
    trace: Annotated[str | None, typer.Option("--trace", help="Also write the JSON Lines trace here.")] = None,
    allow_unknown: AllowUnknownOption = False,
    nodes: NodesOption = None,
    fmt: Annotated[OutputFormat, typer.Option("--format", help="Diagnostics: text, full or json.")] = (
        OutputFormat.text
    ),
) -> None:
    """Run a tree and serve the worker's page: a button per task, presence, the robot's plan, live costs.

    Binds 127.0.0.1 unless --host says otherwise; from any other address the pages need the token
    printed at start (in the URL, and as a QR code for the phone). Ctrl-C halts the tree and exits 0.

    Example:

        costbt serve trees/paper/experiment.xml --backend sim --scenario trees/paper/cooperative.scenario.yaml
    """
    try:
        from costbt_dsl.gui.server import BindError, bind, make_server
    except ImportError as exc:
        usage_error(f"costbt serve needs the [gui] extra (pip install 'costbt[gui]'): {exc}")
    from costbt_dsl.compile.graph import graph_from_loaded
    from costbt_dsl.gui.app import ServeConfig, create_app
    from costbt_dsl.gui.events import TraceFanout
    from costbt_dsl.gui.live_state import LiveState
    from costbt_dsl.gui.security import new_token
    from costbt_dsl.gui.sessions import SessionOptions, SessionUnavailable, open_session
    from costbt_dsl.gui.tree_svg import draw_tree

    if backend not in SERVE_BACKENDS:
        usage_error(f"costbt serve drives {' or '.join(SERVE_BACKENDS)}, not '{backend}'")
    check_trace_option(trace)
    check_path_option(scenario, "--scenario")
    from costbt_dsl.backend import backend_factory

    be = load_backend(backend)
    factory = backend_factory(be, make_factory(nodes, fmt))
    options = SessionOptions(scenario=scenario, seed=seed, speed=speed, allow_unknown=allow_unknown, factory=factory)
    known = guarded(lambda: options.leaf_names(be), fmt)
    loaded, diags = load_for_run(file, known, allow_unknown, fmt, factory)
    if loaded.document is None or loaded.main_tree is None:
        fail(diags or [error("BLD001", "no main tree to run", SourceSpan(file, 1, 1))], fmt)
    print_diagnostics(diags, fmt)
    doc, main = loaded.document, loaded.main_tree
    graph = guarded(lambda: graph_from_loaded(doc, loaded.catalogue, main), fmt)
    try:
        sock = bind(host, port)
    except BindError as exc:
        usage_error(str(exc))
    with contextlib.ExitStack() as stack:
        stack.callback(sock.close)
        inputs = [file, *(f for f in (scenario,) if f), *(nodes or ())]
        inputs.extend(d.path for d in doc.all_documents())
        # held: the file keeps its content until the session (the scenario) is accepted; strict: the
        # fan-out hears a write failure where it happens, drops the trace and the run goes on
        stream = open_trace_file(stack, trace, fmt, inputs, held=True, strict=True) if trace else None
        drawing = draw_tree(graph)
        state = LiveState([t.id for t in doc.task_list()], (), main, backend)
        failed = functools.partial(_trace_failed, stream, fmt)
        fanout = TraceFanout(state, cast("IO[str] | None", stream), on_tee_error=failed)
        try:
            session = guarded(lambda: open_session(backend, loaded, options, fanout), fmt)
        except SessionUnavailable as exc:
            usage_error(str(exc))
        if stream is not None:
            fanout.to_tee(stream.begin)  # before the first tick: the ticker starts with the server
        state.workers = session.info.workers
        state.presence_settable = session.info.presence_settable
        token = new_token()
        app = create_app(session, fanout, drawing, ServeConfig(token=token))
        server = make_server(app, fanout)
        # A signal before uvicorn installs its own handlers (while announcing) must stop just as cleanly.
        previous = {sig: signal.signal(sig, server.handle_exit) for sig in (signal.SIGINT, signal.SIGTERM)}
        stack.callback(lambda: [signal.signal(sig, h) for sig, h in previous.items()])
        try:
            _announce(session.info.tree, backend, session.info.workers, host, sock, token, drawing.reason)
            server.run(sockets=[sock])
        finally:
            session.stop()
        how = "the run had ended" if session.ended_by_itself else "the tree was halted"
        sys.stdout.write(f"stopped: {how} after {state.tick} tick(s)\n")
        sys.stdout.flush()
    raise typer.Exit(EXIT_OK if fanout.tee_error is None else EXIT_INVALID)


def _trace_failed(stream: TraceFile | None, fmt: OutputFormat, _exc: OSError) -> None:
    """Say once, when it happens, that the trace stopped (RUN006); the run and the server go on, exit 1 at the end."""
    failure = trace_write_failure(stream)
    if failure is not None:
        print_diagnostics([failure], fmt)
        sys.stderr.flush()


def _announce(
    tree: str,
    backend: str,
    workers: tuple[str, ...],
    host: str,
    sock: socket.socket,
    token: str,
    diagram_reason: str | None,
) -> None:
    """Print where the pages are (with the token and a QR code when reachable from other hosts)."""
    from costbt_dsl.gui.security import is_loopback

    port = int(sock.getsockname()[1])
    local = is_loopback(host)
    shown = host if local else _reachable_address(host)
    authority = f"[{shown}]:{port}" if ":" in shown else f"{shown}:{port}"
    suffix = "" if local else f"?token={token}"
    worker_url = f"http://{authority}/{suffix}"
    out = sys.stdout
    out.write(f"costbt serve: tree '{tree}' on {backend}; workers: {', '.join(workers) or 'none'}\n")
    out.write(f"  worker page:   {worker_url}\n")
    out.write(f"  operator page: http://{authority}/operator{suffix}\n")
    if diagram_reason:
        out.write(f"  (the operator page has no tree diagram: {diagram_reason})\n")
    if not local:
        out.write("  from another device the pages need the token in that URL; scan it on the phone:\n")
        out.write(_qr_text(worker_url))
    out.write("Ctrl-C halts the tree and stops the server.\n")
    out.flush()


def _reachable_address(host: str) -> str:
    """The address other devices reach: ``host`` itself, or for a wildcard bind this machine's main address."""
    try:
        wildcard = ipaddress.ip_address(host).is_unspecified
    except ValueError:
        return host
    if not wildcard:
        return host
    with contextlib.suppress(OSError), socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.connect(("10.255.255.255", 1))  # no packet is sent: this only picks the outgoing interface
        return str(probe.getsockname()[0])
    return socket.gethostname()


def _qr_text(data: str) -> str:
    """``data`` as a QR code drawn with text blocks, or a line saying why there is none."""
    try:
        import qrcode
    except ImportError:
        return "  (no QR code: the qrcode package is not installed; pip install 'costbt[gui]')\n"
    import io

    qr = qrcode.QRCode(border=2)
    qr.add_data(data)
    qr.make(fit=True)
    buf = io.StringIO()
    qr.print_ascii(out=buf, invert=True)
    return buf.getvalue()
