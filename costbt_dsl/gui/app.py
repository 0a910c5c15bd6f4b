"""The ASGI app of ``costbt serve``: the worker's page, the operator's page, the API and the event stream.

Routes (every one behind :class:`~costbt_dsl.gui.access.AccessMiddleware`):

==================== ======= ================================================================
``/``                GET     the worker's page (phone-sized): one button per task, presence
``/operator``        GET     the operator's page: live costs chart, tree with statuses, trace
``/static/…``        GET     the pages' scripts and styles (served here: no CDN)
``/api/state``       GET     everything the pages show, as JSON (see LiveState.snapshot)
``/api/events``      GET     Server-Sent Events: ``state`` (a snapshot) first, then one
                             ``trace`` message per trace flush ``{"seq", "state", "events"}``
``/api/tree.svg``    GET     the tree, nodes tagged with ``data-path``
``/api/claim``       POST    ``{"worker": id, "task": id}`` → 202; the session queues the claim
``/api/release``     POST    ``{"worker": id, "task": id}`` → 202; the worker gives the task back
``/api/presence``    POST    ``{"worker": id, "present": bool}`` → 202
==================== ======= ================================================================

Refusals are JSON ``{"error": code, "message": …}`` with the status of
:data:`costbt_dsl.gui.api_errors.STATUS`, logged through a :class:`RefusalLog` (aggregated).
The first ``state`` message of a stream and ``/api/state`` come from a :class:`SnapshotCache`:
built off the event loop, once per trace batch, whatever the number of clients.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import math
import time
from collections.abc import AsyncIterator, Callable
from dataclasses import dataclass
from importlib.resources import files
from typing import Any

from starlette.applications import Starlette
from starlette.middleware import Middleware
from starlette.requests import Request
from starlette.responses import JSONResponse, Response, StreamingResponse
from starlette.routing import Route

from costbt_dsl.gui.access import LOG, TOKEN_SCOPE_KEY, AccessMiddleware, client_host
from costbt_dsl.gui.api_errors import ApiError
from costbt_dsl.gui.events import CLOSED, OVERFLOW, TraceFanout
from costbt_dsl.gui.refusal_log import RefusalLog
from costbt_dsl.gui.security import RateLimiter, TokenPolicy
from costbt_dsl.gui.session_protocol import IntentionError, LiveSession
from costbt_dsl.gui.snapshot_cache import SnapshotCache
from costbt_dsl.gui.tree_svg import TreeDrawing

__all__ = ["ServeConfig", "create_app"]

#: Seconds between keep-alive comments on an idle event stream.
KEEPALIVE_S = 15.0

_STATIC_TYPES = {".html": "text/html; charset=utf-8", ".js": "text/javascript", ".css": "text/css"}


@dataclass(frozen=True)
class ServeConfig:
    """How the server guards itself.

    Attributes:
        token: the access token (None: only loopback clients get in).
        loopback_exempt: loopback clients that address a loopback host need no token.
        claim_rate: claims (and releases) per second a client may make, sustained.
        claim_burst: claims (and releases) a client may make at once.
        presence_rate: presence changes per second a client may make, sustained.
        presence_burst: presence changes a client may make at once.
        failure_rate: failed token checks per second a client may make, sustained; beyond them
            it is refused ``rate-limited`` without its token being checked.
        failure_burst: failed token checks a client may make at once.
        max_body: the largest request body accepted, in bytes.
    """

    token: str | None = None
    loopback_exempt: bool = True
    claim_rate: float = 0.5
    claim_burst: int = 4
    presence_rate: float = 0.5
    presence_burst: int = 4
    failure_rate: float = 1.0
    failure_burst: int = 10
    max_body: int = 4096


def create_app(
    session: LiveSession,
    fanout: TraceFanout,
    drawing: TreeDrawing | None,
    config: ServeConfig,
    *,
    clock: Callable[[], float] = time.monotonic,
    start_session: bool = True,
) -> Starlette:
    """The app for one session.

    Args:
        session: the running tree; started at the app's startup, stopped at its shutdown.
        fanout: the stream the session writes its trace into (holds the live state).
        drawing: the tree's SVG (None: not drawn).
        config: the token and limits.
        clock: monotonic seconds for the rate limiters and the refusal log's windows.
        start_session: start the session's ticking at startup (tests that step it by hand say False).
    """
    refusals = RefusalLog(LOG, clock=clock)
    limits = _Limits(
        claims=RateLimiter(config.claim_rate, config.claim_burst, clock),
        presence=RateLimiter(config.presence_rate, config.presence_burst, clock),
    )
    handlers = _Handlers(session, fanout, drawing, config, limits)

    @contextlib.asynccontextmanager
    async def lifespan(app: Starlette) -> AsyncIterator[None]:
        if start_session and not session.running:
            session.start()
        try:
            yield
        finally:
            fanout.close()
            await asyncio.to_thread(session.stop)
            refusals.flush()

    async def api_error(request: Request, exc: Exception) -> Response:
        assert isinstance(exc, ApiError)
        refusals.refused(
            request.method, request.url.path, client_host(request.scope) or "?", exc.status, exc.code, exc.message
        )
        return JSONResponse({"error": exc.code, "message": exc.message}, exc.status, headers=exc.headers)

    routes = [
        Route("/", handlers.page("index.html"), methods=["GET"]),
        Route("/operator", handlers.page("operator.html"), methods=["GET"]),
        Route("/static/{name}", handlers.static, methods=["GET"]),
        Route("/api/state", handlers.get_state, methods=["GET"]),
        Route("/api/events", handlers.events, methods=["GET"]),
        Route("/api/tree.svg", handlers.tree_svg, methods=["GET"]),
        Route("/api/claim", handlers.claim, methods=["POST"]),
        Route("/api/release", handlers.release, methods=["POST"]),
        Route("/api/presence", handlers.presence, methods=["POST"]),
    ]
    policy = TokenPolicy(config.token, config.loopback_exempt)
    failures = RateLimiter(config.failure_rate, config.failure_burst, clock)
    access = Middleware(AccessMiddleware, policy=policy, refusals=refusals, failures=failures, pages=PAGES)
    app = Starlette(routes=routes, middleware=[access], exception_handlers={ApiError: api_error}, lifespan=lifespan)
    app.state.snapshots = handlers.snapshots  # how many snapshots were built, and where (tests)
    return app


#: The pages' paths (a ``?token=`` on them is moved into the cookie by a redirect).
PAGES = frozenset({"/", "/operator"})


@dataclass(frozen=True)
class _Limits:
    """The per-client rate limits of the state-changing requests."""

    claims: RateLimiter
    presence: RateLimiter


def _static_files() -> dict[str, tuple[bytes, str]]:
    """The pages' assets from the package (``costbt_dsl.gui/static``), read once."""
    out: dict[str, tuple[bytes, str]] = {}
    for entry in files("costbt_dsl.gui").joinpath("static").iterdir():
        suffix = "." + entry.name.rsplit(".", 1)[-1] if "." in entry.name else ""
        if entry.is_file() and suffix in _STATIC_TYPES:
            out[entry.name] = (entry.read_bytes(), _STATIC_TYPES[suffix])
    return out


class _Handlers:
    """The route handlers, sharing the session, the fan-out and the limits."""

    def __init__(
        self,
        session: LiveSession,
        fanout: TraceFanout,
        drawing: TreeDrawing | None,
        config: ServeConfig,
        limits: _Limits,
    ) -> None:
        self.session = session
        self.fanout = fanout
        self.state = fanout.state
        self.drawing = drawing
        self.config = config
        self.limits = limits
        self.assets = _static_files()
        self.snapshots = SnapshotCache(self._build_snapshot, lambda: self.state.version)

    # -- pages -----------------------------------------------------------------------------
    def page(self, name: str) -> Callable[[Request], Any]:
        """A handler serving the page ``name``."""

        async def handler(request: Request) -> Response:
            body, media = self.assets[name]
            token = request.scope.get(TOKEN_SCOPE_KEY)
            if isinstance(token, str):  # opened with the token: the script sends it on its POSTs
                body = body.replace(b"</head>", f'<meta name="costbt-token" content="{token}">\n</head>'.encode(), 1)
            return Response(body, media_type=media, headers=_NO_CACHE)

        return handler

    async def static(self, request: Request) -> Response:
        """An asset of the pages."""
        found = self.assets.get(request.path_params["name"])
        if found is None:
            return JSONResponse({"error": "not-found", "message": "no such file"}, 404)
        body, media = found
        return Response(body, media_type=media, headers=_NO_CACHE)

    # -- state -----------------------------------------------------------------------------
    async def get_state(self, request: Request) -> Response:
        """The live state."""
        text = await self.snapshots.get()
        return Response(text, media_type="application/json", headers=_NO_CACHE)

    def _build_snapshot(self) -> tuple[int, str]:
        """The full snapshot as JSON text and the state's ``version`` it holds (on a worker thread)."""
        snap = self.state.snapshot()
        info = self.session.info
        snap["period"] = info.period
        snap["presence_settable"] = info.presence_settable
        snap["releasable"] = info.releasable
        snap["diagram"] = self.drawing is not None and self.drawing.svg is not None
        return int(snap["version"]), json.dumps(snap, separators=(",", ":"), allow_nan=False, default=str)

    async def tree_svg(self, request: Request) -> Response:
        """The tree's SVG, nodes tagged with their paths."""
        if self.drawing is None or self.drawing.svg is None:
            reason = self.drawing.reason if self.drawing is not None else "the tree was not drawn"
            raise ApiError("no-diagram", reason or "the tree was not drawn")
        return Response(self.drawing.svg, media_type="image/svg+xml", headers=_NO_CACHE)

    async def events(self, request: Request) -> Response:
        """The event stream: a ``state`` snapshot, then the trace as it is written."""
        sub = self.fanout.subscribe(asyncio.get_running_loop())
        try:
            first = await self.snapshots.get()
        except BaseException:
            self.fanout.unsubscribe(sub)
            raise

        async def stream() -> AsyncIterator[str]:
            try:
                yield f"retry: 1000\nevent: state\ndata: {first}\n\n"
                while True:
                    try:
                        item = await asyncio.wait_for(sub.get(), KEEPALIVE_S)
                    except asyncio.TimeoutError:
                        yield ": keep-alive\n\n"
                        continue
                    if item == OVERFLOW:
                        yield "event: overflow\ndata: {}\n\n"
                        return
                    if item == CLOSED:
                        yield "event: bye\ndata: {}\n\n"
                        return
                    yield f"event: trace\ndata: {item}\n\n"
            finally:
                self.fanout.unsubscribe(sub)

        return StreamingResponse(
            stream(), media_type="text/event-stream", headers={**_NO_CACHE, "X-Accel-Buffering": "no"}
        )

    # -- intentions ------------------------------------------------------------------------
    async def claim(self, request: Request) -> Response:
        """Queue a worker's claim of a task (the worker must be in the cell)."""
        state, session = self.state, self.session
        return await self._task_intention(
            request, "claim", state.claim_refusal, session.claim, state.note_pending, supported=True
        )

    async def release(self, request: Request) -> Response:
        """Queue a worker giving back a task they hold (or whose claim is still pending)."""
        state, session = self.state, self.session
        return await self._task_intention(
            request, "release", state.release_refusal, session.release, state.note_release, session.info.releasable
        )

    async def _task_intention(
        self,
        request: Request,
        verb: str,
        refusal_of: Callable[[str, str], str | None],
        apply: Callable[[str, str], None],
        note: Callable[[str, str], None],
        supported: bool,
    ) -> Response:
        """A claim or a release: rate limit, body, worker, refusal, hand to the session, note it (202)."""
        _limit(self.limits.claims, request, "claims")
        body = await self._json_object(request, {"worker": str, "task": str})
        worker, task = body["worker"], body["task"]
        self._known_worker(worker)
        if not supported:
            raise ApiError("release-unsupported", _REFUSALS["release-unsupported"].format(task=task, worker=worker))
        # No await between the check and the note: two claims of one task cannot both pass.
        refusal = refusal_of(task, worker)
        if refusal is not None:
            raise ApiError(refusal, _REFUSALS[refusal].format(task=task, worker=worker))
        try:
            apply(worker, task)
        except IntentionError as exc:
            raise ApiError("unknown-task", str(exc)) from None
        note(task, worker)
        LOG.info("%s of %s by %s from %s", verb, task, worker, client_host(request.scope) or "?")
        return JSONResponse({"accepted": True, "worker": worker, "task": task, "tick": self.state.tick}, 202)

    async def presence(self, request: Request) -> Response:
        """Queue a change of a worker's presence."""
        _limit(self.limits.presence, request, "presence changes")
        body = await self._json_object(request, {"worker": str, "present": bool})
        worker, present = body["worker"], body["present"]
        self._known_worker(worker)
        if not self.session.info.presence_settable:
            raise ApiError("presence-read-only", "presence comes from the robot's sensors (/costbt/human/present)")
        refusal = self.state.presence_refusal()
        if refusal is not None:
            raise ApiError(refusal, _REFUSALS[refusal].format(task="", worker=worker))
        try:
            self.session.set_present(worker, present)
        except IntentionError as exc:
            raise ApiError("unknown-worker", str(exc)) from None
        self.state.note_presence(worker, present)
        LOG.info("presence of %s set to %s from %s", worker, present, client_host(request.scope) or "?")
        return JSONResponse({"accepted": True, "worker": worker, "present": present, "tick": self.state.tick}, 202)

    def _known_worker(self, worker: str) -> None:
        workers = self.session.info.workers
        if worker not in workers:
            raise ApiError("unknown-worker", f"unknown worker {worker!r} (workers: {', '.join(workers) or 'none'})")

    async def _json_object(self, request: Request, fields: dict[str, type]) -> dict[str, Any]:
        """The body as a JSON object with exactly ``fields`` of the given types (raises ApiError)."""
        media = request.headers.get("content-type", "").split(";", 1)[0].strip().lower()
        if media != "application/json":
            raise ApiError("unsupported-media-type", "send the body as application/json")
        raw = await _read_body(request, self.config.max_body)
        try:
            data = json.loads(raw.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise ApiError("bad-json", f"the body is not JSON: {exc}") from None
        except RecursionError:  # '[[[[…' deeper than the parser's stack: bad input, not a server error
            raise ApiError("bad-json", "the body is nested too deeply") from None
        if not isinstance(data, dict):
            raise ApiError("bad-body", f"expected a JSON object with {', '.join(fields)}")
        unknown = sorted(set(data) - set(fields))
        if unknown:
            raise ApiError("bad-body", f"unknown field(s) {', '.join(map(repr, unknown))}")
        for name, kind in fields.items():
            value = data.get(name)
            if value is None:
                raise ApiError("bad-body", f"missing field {name!r}")
            if not isinstance(value, kind) or (isinstance(value, str) and not value.strip()):
                raise ApiError(
                    "bad-body", f"field {name!r} must be {'a non-empty string' if kind is str else 'true or false'}"
                )
        return data


_NO_CACHE = {"Cache-Control": "no-store"}

_REFUSALS: dict[str, str] = {
    "unknown-task": "unknown task {task!r}",
    "task-done": "task {task!r} is already done",
    "already-claimed": "task {task!r} is already claimed",
    "robot-holds": "the robot is carrying {task!r}",
    "run-over": "the run has ended: nothing more will happen in it",
    "not-present": '{worker} is not in the cell: switch on "I\'m in the cell" before taking a task',
    "not-holder": "{worker} does not hold {task!r}",
    "release-unsupported": "this backend cannot give a claim back from the page",
}


def _limit(limiter: RateLimiter, request: Request, what: str) -> None:
    """Take one request of the client's bucket, or raise ``rate-limited`` with Retry-After."""
    wait = limiter.acquire(client_host(request.scope) or "?")
    if wait > 0:
        raise ApiError(
            "rate-limited", f"too many {what}; retry in {wait:.1f} s", {"Retry-After": str(max(1, math.ceil(wait)))}
        )


async def _read_body(request: Request, limit: int) -> bytes:
    """The body, refusing more than ``limit`` bytes (by Content-Length, and while reading)."""
    declared = request.headers.get("content-length")
    if declared is not None:
        try:
            size = int(declared)
        except ValueError:
            raise ApiError("bad-body", "Content-Length is not a number") from None
        if size > limit:
            raise ApiError("body-too-large", f"the body may have at most {limit} bytes")
    chunks: list[bytes] = []
    total = 0
    async for chunk in request.stream():
        total += len(chunk)
        if total > limit:
            raise ApiError("body-too-large", f"the body may have at most {limit} bytes")
        chunks.append(chunk)
    return b"".join(chunks)
