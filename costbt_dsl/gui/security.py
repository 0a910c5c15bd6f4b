"""Who may talk to ``costbt serve``: the access token, loopback detection and the rate limits.

The server binds 127.0.0.1 unless told otherwise. A client on a loopback address (the machine the
server runs on) needs no token; any other client must present the token generated at start:
pages and the event stream take it as the ``token`` query parameter (the printed URL carries it),
state-changing requests must carry it in the :data:`TOKEN_HEADER` header. Tokens are compared
with :func:`hmac.compare_digest` (constant time).
"""

from __future__ import annotations

import hmac
import ipaddress
import secrets
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import Enum

__all__ = [
    "TOKEN_HEADER",
    "TOKEN_QUERY",
    "Access",
    "RateLimiter",
    "TokenPolicy",
    "is_loopback",
    "new_token",
]

#: The header that carries the token on state-changing requests.
TOKEN_HEADER = "X-Costbt-Token"
#: The query parameter that carries the token on pages and the event stream.
TOKEN_QUERY = "token"
#: Bytes of randomness in a generated token (URL-safe base64 → 43 characters).
TOKEN_BYTES = 32


def new_token() -> str:
    """A fresh URL-safe random token from :mod:`secrets`."""
    return secrets.token_urlsafe(TOKEN_BYTES)


def is_loopback(host: str | None) -> bool:
    """True when ``host`` is a loopback address (127.0.0.0/8, ::1, ::ffff:127.x) or ``localhost``.

    Anything that is not an IP address (``None``, a unix socket, ``testclient``) is not loopback:
    unknown peers must present the token.
    """
    if not host:
        return False
    if host == "localhost":
        return True
    try:
        addr = ipaddress.ip_address(host.strip("[]").split("%", 1)[0])
    except ValueError:
        return False
    if isinstance(addr, ipaddress.IPv6Address) and addr.ipv4_mapped is not None:
        return addr.ipv4_mapped.is_loopback
    return addr.is_loopback


class Access(Enum):
    """The outcome of a token check."""

    granted = "granted"
    missing = "missing"  # → 401
    wrong = "wrong"  # → 403


@dataclass(frozen=True)
class TokenPolicy:
    """The token and who is exempt from it.

    Attributes:
        token: the secret clients not on loopback must present; None means nobody but loopback
            clients may connect at all (every other client is refused as ``missing``).
        loopback_exempt: loopback clients need no token (the default).
    """

    token: str | None
    loopback_exempt: bool = True

    def check(self, client_host: str | None, presented: str | None) -> Access:
        """Whether a client at ``client_host`` presenting ``presented`` may proceed."""
        if self.loopback_exempt and is_loopback(client_host):
            return Access.granted
        if not presented:
            return Access.missing
        if self.token is None:
            return Access.wrong
        if hmac.compare_digest(presented.encode("utf-8"), self.token.encode("utf-8")):
            return Access.granted
        return Access.wrong


@dataclass
class RateLimiter:
    """A token bucket per client key: ``burst`` requests at once, refilled at ``rate`` per second.

    Thread-safe. ``clock`` is injected (``time.monotonic`` in the server) so tests can move it.

    Attributes:
        rate: tokens added per second.
        burst: the bucket's size.
        clock: seconds, monotonic.
    """

    rate: float
    burst: int
    clock: Callable[[], float]
    _buckets: dict[str, tuple[float, float]] = field(default_factory=dict)
    _lock: threading.Lock = field(default_factory=threading.Lock)

    #: Buckets kept at most; the fullest (idle) ones are forgotten first when there are more.
    MAX_KEYS = 4096

    def __post_init__(self) -> None:
        if self.rate <= 0 or self.burst < 1:
            raise ValueError("a rate limiter needs rate > 0 and burst >= 1")

    def acquire(self, key: str) -> float:
        """Take one token for ``key``: 0.0 when allowed, else the seconds until one is available."""
        now = self.clock()
        with self._lock:
            level, last = self._buckets.get(key, (float(self.burst), now))
            level = min(float(self.burst), level + (now - last) * self.rate)
            if level >= 1.0:
                self._buckets[key] = (level - 1.0, now)
                self._trim()
                return 0.0
            self._buckets[key] = (level, now)
            return (1.0 - level) / self.rate

    def wait(self, key: str) -> float:
        """Seconds until ``key`` may make a request (0.0: now), without taking a token."""
        now = self.clock()
        with self._lock:
            level, last = self._buckets.get(key, (float(self.burst), now))
            level = min(float(self.burst), level + (now - last) * self.rate)
            return 0.0 if level >= 1.0 else (1.0 - level) / self.rate

    def _trim(self) -> None:
        if len(self._buckets) <= self.MAX_KEYS:
            return
        for key, _ in sorted(self._buckets.items(), key=lambda kv: -kv[1][0])[: len(self._buckets) - self.MAX_KEYS]:
            del self._buckets[key]
