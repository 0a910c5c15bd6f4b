"""The ASGI middleware in front of every route: the token check and the same-origin rule.

* A client on loopback that also *addressed* a loopback host (the ``Host`` header names
  ``localhost``, ``127.x`` or ``::1``) needs no token. The second half stops a DNS-rebinding
  page in the worker's own browser from riding on the loopback exemption.
* Everyone else needs the token: on ``GET`` in the :data:`~costbt_dsl.gui.security.TOKEN_HEADER`
  header, the ``token`` query parameter or the cookie this middleware sets when a page is
  opened with a valid token; on every other method in the header only (a cross-site form or
  image cannot send a header).
* A state-changing request whose ``Origin`` does not match its ``Host`` is refused.
"""

from __future__ import annotations

import hmac
import json
import logging
from urllib.parse import parse_qs, urlsplit

from starlette.datastructures import Headers
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from costbt_dsl.gui.api_errors import ApiError
from costbt_dsl.gui.security import TOKEN_HEADER, TOKEN_QUERY, Access, TokenPolicy, is_loopback

__all__ = ["COOKIE", "LOG", "AccessMiddleware", "client_host", "send_error"]

LOG = logging.getLogger("costbt.gui")

#: The cookie that carries the token after a page was opened with it.
COOKIE = "costbt_token"

_SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS"})


def client_host(scope: Scope) -> str | None:
    """The peer's address from the ASGI scope (None when unknown)."""
    client = scope.get("client")
    return str(client[0]) if client else None


def _host_name(host_header: str | None) -> str | None:
    if not host_header:
        return None
    return urlsplit("//" + host_header).hostname


async def send_error(scope: Scope, send: Send, err: ApiError) -> None:
    """Send ``err`` as a JSON response and log it (one warning line)."""
    LOG.warning(
        "refused %s %s from %s: %d %s: %s",
        scope.get("method", "?"),
        scope.get("path", "?"),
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
    """

    def __init__(self, app: ASGIApp, policy: TokenPolicy) -> None:
        self.app = app
        self.policy = policy

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        headers = Headers(scope=scope)
        method = str(scope.get("method", "GET")).upper()
        safe = method in _SAFE_METHODS
        presented = headers.get(TOKEN_HEADER)
        query_token = None
        if safe:
            query = parse_qs(scope.get("query_string", b"").decode("latin-1"))
            query_token = (query.get(TOKEN_QUERY) or [None])[0]
            presented = presented or query_token or _cookie(headers, COOKIE)
        host_header = headers.get("host")
        peer = client_host(scope)
        policy = self.policy
        if not is_loopback(_host_name(host_header)):
            policy = TokenPolicy(policy.token, loopback_exempt=False)
        access = policy.check(peer, presented)
        if access is Access.missing:
            await send_error(scope, send, ApiError("token-missing", "this server needs its access token"))
            return
        if access is Access.wrong:
            await send_error(scope, send, ApiError("token-wrong", "the access token does not match"))
            return
        if not safe:
            origin = headers.get("origin")
            if origin is not None and urlsplit(origin).netloc != (host_header or ""):
                await send_error(scope, send, ApiError("cross-origin", f"requests from {origin} are not accepted"))
                return
        token = self.policy.token
        if query_token and token is not None and hmac.compare_digest(query_token.encode(), token.encode()):
            await self.app(scope, receive, _with_cookie(send, query_token))
            return
        await self.app(scope, receive, send)


def _cookie(headers: Headers, name: str) -> str | None:
    for part in headers.get("cookie", "").split(";"):
        key, _, value = part.strip().partition("=")
        if key == name and value:
            return value
    return None


def _with_cookie(send: Send, token: str) -> Send:
    """Wrap ``send`` so the response sets the token cookie (HttpOnly, SameSite=Strict)."""

    async def wrapped(message: Message) -> None:
        if message["type"] == "http.response.start":
            cookie = f"{COOKIE}={token}; Path=/; HttpOnly; SameSite=Strict"
            message = dict(message)
            message["headers"] = [*message.get("headers", []), (b"set-cookie", cookie.encode("latin-1"))]
        await send(message)

    return wrapped
