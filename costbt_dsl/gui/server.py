"""Running the app under uvicorn: a socket bound up front, a clean stop on Ctrl-C or SIGTERM.

:func:`bind` opens the listening socket before anything else starts, so a busy port or a bad
address is one clear error, and port 0 gives a free port whose number is known before the URL is
printed. :class:`ServeServer` is :class:`uvicorn.Server` with one change to the signal handling:
the first SIGINT/SIGTERM ends every event stream (so no open page holds the shutdown up), lets
uvicorn finish and run the app's shutdown, which halts the tree, and is *not* re-raised
afterwards, so ``costbt serve`` exits 0 after a Ctrl-C. A second SIGINT forces the exit.
"""

from __future__ import annotations

import signal
import socket
from types import FrameType

import uvicorn
from starlette.applications import Starlette

from costbt_dsl.gui.events import TraceFanout

__all__ = ["BindError", "ServeServer", "bind", "make_server"]

#: Seconds uvicorn waits for open requests after a stop before it cancels them.
GRACEFUL_S = 3


class BindError(OSError):
    """The address cannot be listened on; the message says why in one line."""


def bind(host: str, port: int) -> socket.socket:
    """A listening TCP socket on ``host:port`` (``port`` 0: any free port).

    Raises:
        BindError: the host does not resolve or the port cannot be bound.
    """
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    except socket.gaierror as exc:
        raise BindError(f"cannot resolve host {host!r}: {exc.strerror}") from None
    family, kind, proto, _, address = infos[0]
    sock = socket.socket(family, kind, proto)
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind(address)
        sock.listen(128)
    except OSError as exc:
        sock.close()
        raise BindError(f"cannot listen on {host}:{port}: {exc.strerror or exc}") from None
    sock.set_inheritable(True)
    return sock


class ServeServer(uvicorn.Server):
    """uvicorn's server that stops cleanly on a signal and exits normally (see the module docstring).

    Args:
        config: uvicorn's configuration.
        fanout: the trace fan-out whose streams are ended when a stop is asked for.
    """

    def __init__(self, config: uvicorn.Config, fanout: TraceFanout) -> None:
        super().__init__(config)
        self.fanout = fanout
        #: The signal that stopped the server, if one did.
        self.stopped_by: int | None = None

    def request_stop(self) -> None:
        """Ask the server to stop (from any thread): end the streams, then shut down."""
        self.fanout.close()
        self.should_exit = True

    def handle_exit(self, sig: int, frame: FrameType | None) -> None:
        """Signal handler: the first signal stops gracefully, a second SIGINT forces the exit."""
        if self.should_exit and sig == signal.SIGINT:
            self.force_exit = True
            return
        self.stopped_by = sig
        self.request_stop()


def make_server(app: Starlette, fanout: TraceFanout, *, log_level: str = "warning") -> ServeServer:
    """A :class:`ServeServer` for ``app`` (sockets are passed to ``run``/``serve``)."""
    config = uvicorn.Config(
        app,
        log_level=log_level,
        access_log=False,
        timeout_graceful_shutdown=GRACEFUL_S,
        lifespan="on",
        proxy_headers=False,
        server_header=False,
    )
    return ServeServer(config, fanout)
