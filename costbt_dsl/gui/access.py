"""The ASGI middleware in front of every route: security headers, the token check, the same-origin rule.

* Every response carries :data:`SECURITY_HEADERS`: a Content-Security-Policy that allows only the
  server's own scripts, styles and connections and no framing (``frame-ancestors 'none'``, and
  ``X-Frame-Options: DENY`` for older browsers), ``X-Content-Type-Options: nosniff`` and
  ``Referrer-Policy: no-referrer``.
* A client on loopback that also *addressed* a loopback host (the ``Host`` header names
  ``localhost``, ``127.x`` or ``::1``) needs no token. The second half stops a DNS-rebinding
  page in the worker's own browser from riding on the loopback exemption.
* Everyone else needs the token: on ``GET`` in the :data:`~costbt_dsl.gui.security.TOKEN_HEADER`
  header, the ``token`` query parameter or the cookie this middleware sets; on every other method
  in the header only (a cross-site form or image cannot send a header).
* A page opened with a valid ``?token=`` is answered with a redirect to the same address without
  it, setting the cookie (``HttpOnly; SameSite=Strict``): the token does not stay in the address
  bar, the history or a screenshot. A page a client opened with the token carries it in a
  ``<meta name="costbt-token">`` for its script's ``POST`` header (:data:`TOKEN_SCOPE_KEY`).
* A client whose token checks fail too often (a :class:`~costbt_dsl.gui.security.RateLimiter`
  per address) is refused ``rate-limited`` without its token being checked, until its bucket refills.
* A state-changing request whose ``Origin`` does not match its ``Host`` is refused.

Refusals are logged through a :class:`~costbt_dsl.gui.refusal_log.RefusalLog` (aggregated).
"""

from __future__ import annotations

import hmac
import json
import logging
import math
from urllib.parse import parse_qsl, urlencode, urlsplit

from starlette.datastructures import Headers
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from costbt_dsl.gui.api_errors import ApiError
from costbt_dsl.gui.refusal_log import RefusalLog
from costbt_dsl.gui.security import TOKEN_HEADER, TOKEN_QUERY, Access, RateLimiter, TokenPolicy, is_loopback

__all__ = [
    "COOKIE",
    "CSP",
    "LOG",
    "SECURITY_HEADERS",
    "TOKEN_SCOPE_KEY",
    "AccessMiddleware",
    "client_host",
    "send_error",
]

LOG = logging.getLogger("costbt.gui")

#: The cookie that carries the token after a page was opened with it.
COOKIE = "costbt_token"
#: The ASGI scope key set to the token when the request presented it (a page then embeds it).
TOKEN_SCOPE_KEY = "costbt.token"

#: Only the server's own scripts, styles, images and connections; no plugins, no framing, no forms.
CSP = (
    "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data:; connect-src 'self'; "
    "frame-ancestors 'none'; base-uri 'none'; form-action 'none'; object-src 'none'"
)
#: Headers added to every response.
SECURITY_HEADERS: tuple[tuple[bytes, bytes], ...] = (
    (b"content-security-policy", CSP.encode("ascii")),
    (b"x-frame-options", b"DENY"),
    (b"x-content-type-options", b"nosniff"),
    (b"referrer-policy", b"no-referrer"),
)

_SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS"})


def client_host(scope: Scope) -> str | None:
    """The peer's address from the ASGI scope (None when unknown)."""
    client = scope.get("client")
    return str(client[0]) if client else None


def _host_name(host_header: str | None) -> str | None:
    if not host_header:
        return None
    return urlsplit("//" + host_header).hostname


async def send_error(scope: Scope, send: Send, err: ApiError, log: RefusalLog) -> None:
    """Send ``err`` as a JSON response and log it (aggregated by ``log``)."""
    log.refused(
        str(scope.get("method", "?")),
        str(scope.get("path", "?")),
        client_host(scope) or "?",
        err.status,
        err.code,
        err.message,
    )
    body = json.dumps({"error": err.code, "message": err.message}).encode("utf-8")
    headers = [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode())]
    headers += [(k.lower().encode(), v.encode()) for k, v in (err.headers or {}).items()]
    await send({"type": "http.response.start", "status": err.status, "headers": headers})
    await send({"type": "http.response.body", "body": body})


class AccessMiddleware:
    """Refuses requests that lack the token or come from another origin (see the module docstring).

    Args:
        app: the application behind it.
        policy: the token and the loopback exemption.
        refusals: where refusals are logged.
        failures: the limit on failed token checks per client address (None: no limit).
        pages: the paths of the pages (a valid ``?token=`` on them is moved into the cookie).
    """

    def __init__(
        self,
        app: ASGIApp,
        policy: TokenPolicy,
        refusals: RefusalLog,
        failures: RateLimiter | None = None,
        pages: frozenset[str] = frozenset(),
    ) -> None:
        self.app = app
        self.policy = policy
        self.refusals = refusals
        self.failures = failures
        self.pages = pages

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        send = _with_headers(send, SECURITY_HEADERS)
        headers = Headers(scope=scope)
        method = str(scope.get("method", "GET")).upper()
        safe = method in _SAFE_METHODS
        presented = headers.get(TOKEN_HEADER)
        query_token = None
        if safe:
            query_token = _query_token(scope)
            presented = presented or query_token or _cookie(headers, COOKIE)
        host_header = headers.get("host")
        peer = client_host(scope)
        policy = self.policy
        if not is_loopback(_host_name(host_header)):
            policy = TokenPolicy(policy.token, loopback_exempt=False)
        refusal = self._refusal(policy, peer, presented)
        if refusal is not None:
            await send_error(scope, send, refusal, self.refusals)
            return
        if not safe:
            origin = headers.get("origin")
            if origin is not None and urlsplit(origin).netloc != (host_header or ""):
                err = ApiError("cross-origin", f"requests from {origin} are not accepted")
                await send_error(scope, send, err, self.refusals)
                return
        token = self.policy.token
        if token is not None and presented and hmac.compare_digest(presented.encode(), token.encode()):
            scope = {**scope, TOKEN_SCOPE_KEY: token}
            if query_token:
                if scope.get("path") in self.pages:
                    await _redirect_without_token(scope, send, token)
                    return
                send = _with_headers(send, ((b"set-cookie", _cookie_header(token)),))
        await self.app(scope, receive, send)

    def _refusal(self, policy: TokenPolicy, peer: str | None, presented: str | None) -> ApiError | None:
        """The refusal of a request from ``peer`` presenting ``presented``, or None when it may go on."""
        key = peer or "?"
        if self.failures is not None and not (policy.loopback_exempt and is_loopback(peer)):
            wait = self.failures.wait(key)
            if wait > 0:
                retry = str(max(1, math.ceil(wait)))
                return ApiError(
                    "rate-limited", f"too many refused requests; retry in {wait:.1f} s", {"Retry-After": retry}
                )
        access = policy.check(peer, presented)
        if access is Access.granted:
            return None
        if self.failures is not None:
            self.failures.acquire(key)
        if access is Access.missing:
            return ApiError("token-missing", "this server needs its access token")
        return ApiError("token-wrong", "the access token does not match")


def _query_token(scope: Scope) -> str | None:
    for key, value in parse_qsl(scope.get("query_string", b"").decode("latin-1"), keep_blank_values=True):
        if key == TOKEN_QUERY:
            return value or None
    return None


def _cookie(headers: Headers, name: str) -> str | None:
    for part in headers.get("cookie", "").split(";"):
        key, _, value = part.strip().partition("=")
        if key == name and value:
            return value
    return None


def _cookie_header(token: str) -> bytes:
    return f"{COOKIE}={token}; Path=/; HttpOnly; SameSite=Strict".encode("latin-1")


async def _redirect_without_token(scope: Scope, send: Send, token: str) -> None:
    """303 to the same path and query without ``token``, setting the cookie."""
    query = [(k, v) for k, v in parse_qsl(scope.get("query_string", b"").decode("latin-1"), True) if k != TOKEN_QUERY]
    location = str(scope.get("path", "/")) + (f"?{urlencode(query)}" if query else "")
    await send(
        {
            "type": "http.response.start",
            "status": 303,
            "headers": [
                (b"location", location.encode("latin-1")),
                (b"set-cookie", _cookie_header(token)),
                (b"cache-control", b"no-store"),
                (b"content-length", b"0"),
            ],
        }
    )
    await send({"type": "http.response.body", "body": b""})


def _with_headers(send: Send, extra: tuple[tuple[bytes, bytes], ...]) -> Send:
    """Wrap ``send`` so the response start carries ``extra`` headers too."""

    async def wrapped(message: Message) -> None:
        if message["type"] == "http.response.start":
            message = dict(message)
            message["headers"] = [*message.get("headers", []), *extra]
        await send(message)

    return wrapped
