"""A service server and a service client over plain DDS, framed as rmw_cyclonedds frames services.

A request sample starts with the client's id (``client_guid``) and the request's number
(``sequence``); the server copies both into its reply, and a client keeps the replies carrying its
own id. Both endpoints of a client announce ``clientid=…;`` in USER_DATA, and a server's
``serviceid=…;``, as rmw_cyclonedds' do; the server uses the client's id to wait (up to
:data:`REPLY_MATCH_TIMEOUT`) for the asking client's reply reader before replying, as
rmw_cyclonedds' ``rmw_send_response`` does, so an early reply is not lost.
"""

from __future__ import annotations

import itertools
import secrets
import threading
from collections.abc import Callable
from typing import Any

from cyclonedds.qos import Policy

from .dds import WAIT, Peer, qos, reply_topic, request_topic, wait_for

#: Seconds a server waits for the asking client's reply reader before replying anyway.
REPLY_MATCH_TIMEOUT = 1.0

#: Sends the reply to one request (the header is filled in); callable later, from any thread, once.
Reply = Callable[[Any], None]


def _endpoint_id() -> str:
    """An id in rmw_cyclonedds' USER_DATA form: 16 bytes, dotted hex."""
    data = secrets.token_bytes(16)
    return f"{data[0]:02x}" + "".join(f".{b:x}" for b in data[1:])


def _with_profile(user_data: bytes) -> Any:
    return qos(user_data=user_data)


def _user_data(endpoint: Any) -> dict[str, str]:
    """An endpoint's USER_DATA as rmw_cyclonedds writes it (``key=value;`` pairs)."""
    policy = endpoint.qos[Policy.Userdata] if endpoint.qos is not None else None
    if policy is None:
        return {}
    pairs = (item.partition("=") for item in policy.data.decode("ascii", "replace").split(";") if item)
    return {key: value for key, _, value in pairs}


def _client_id(reader: Any, request: Any) -> str | None:
    """The ``clientid`` the writer of ``request`` announced, if any."""
    info = getattr(request, "sample_info", None)
    endpoint = reader.get_matched_publication_data(info.publication_handle) if info is not None else None
    return _user_data(endpoint).get("clientid") if endpoint is not None else None


class ServiceServer:
    """Serves ``service``: ``handler(request, reply)`` on Cyclone's listener thread.

    ``handler`` receives the request sample (header members included) and calls ``reply(response)``
    with a response sample, at once or later; the header is copied from the request.
    """

    def __init__(
        self,
        peer: Peer,
        service: str,
        request_type: type,
        response_type: type,
        handler: Callable[[Any, Reply], None],
    ) -> None:
        """Create the request reader and the reply writer."""
        self.service = service
        self.requests: list[Any] = []
        self._handler = handler
        user_data = f"serviceid={_endpoint_id()};".encode()
        self._writer = peer.writer(reply_topic(service), response_type, _with_profile(user_data))
        self._reader = peer.reader(request_topic(service), request_type, _with_profile(user_data), self._on_request)

    def _on_request(self, reader: Any) -> None:
        for request in reader.take(N=64):
            if not hasattr(request, "client_guid"):
                continue  # a dispose or unregister
            self.requests.append(request)
            client = _client_id(reader, request)
            self._handler(request, self._replier(request.client_guid, request.sequence, client))

    def _replier(self, guid: int, sequence: int, client: str | None) -> Reply:
        def reply(response: Any) -> None:
            # The client may see this server before this reply writer sees the client's reply
            # reader; a reply written then is lost. Like rmw_cyclonedds, wait (boundedly) for it.
            if client is not None:
                wait_for(lambda: self._reply_reader_matched(client), REPLY_MATCH_TIMEOUT)
            response.client_guid, response.sequence = guid, sequence
            self._writer.write(response)

        return reply

    def _reply_reader_matched(self, client: str) -> bool:
        for handle in self._writer.get_matched_subscriptions():
            endpoint = self._writer.get_matched_subscription_data(handle)
            if endpoint is not None and _user_data(endpoint).get("clientid") == client:
                return True
        return False

    def matched(self) -> bool:
        """Whether a client is matched on both topics."""
        return bool(self._reader.get_matched_publications()) and bool(self._writer.get_matched_subscriptions())


class ServiceClient:
    """Calls ``service``: :meth:`call` sends a request sample and waits for the reply to it."""

    def __init__(self, peer: Peer, service: str, request_type: type, response_type: type) -> None:
        """Create the request writer and the reply reader; the client's id is random."""
        self.service = service
        self.guid = secrets.randbits(63)
        self._seq = itertools.count(1)
        self._replies: dict[int, Any] = {}
        self._cond = threading.Condition()
        user_data = f"clientid={_endpoint_id()};".encode()
        self._writer = peer.writer(request_topic(service), request_type, _with_profile(user_data))
        self._reader = peer.reader(reply_topic(service), response_type, _with_profile(user_data), self._on_reply)

    def _on_reply(self, reader: Any) -> None:
        for reply in reader.take(N=64):
            if getattr(reply, "client_guid", None) != self.guid:
                continue  # another client's reply (or not data)
            with self._cond:
                self._replies[reply.sequence] = reply
                self._cond.notify_all()

    def wait_for_service(self, timeout: float = WAIT) -> bool:
        """Whether a server matched both topics within ``timeout`` seconds."""
        return wait_for(
            lambda: self._writer.get_matched_subscriptions() and self._reader.get_matched_publications(), timeout
        )

    def call(self, request: Any, timeout: float = WAIT) -> Any:
        """Send ``request`` (its header is filled in) and return the reply sample.

        Raises:
            TimeoutError: no reply within ``timeout`` seconds.
        """
        sequence = next(self._seq)
        request.client_guid, request.sequence = self.guid, sequence
        self._writer.write(request)
        with self._cond:
            if not self._cond.wait_for(lambda: sequence in self._replies, timeout):
                raise TimeoutError(f"{self.service}: no reply within {timeout:g} s")
            return self._replies.pop(sequence)
