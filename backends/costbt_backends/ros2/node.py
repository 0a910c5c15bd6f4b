"""A ROS 2 node on Cyclone DDS without ROS: topics and services named and framed as rmw_cyclonedds does.

Names (``rmw_node.cpp``): a topic ``/a/b`` is the DDS topic ``rt/a/b``; a service ``/s`` is the
request topic ``rq/sRequest`` and the reply topic ``rr/sReply``. Type names are
``pkg::msg::dds_::Name_`` (:func:`~costbt_backends.ros2.interfaces.dds_type_name`), payloads XCDR1
(:mod:`costbt_backends.ros2.cdr`), QoS as :mod:`costbt_backends.ros2.qos` translates ROS profiles.

The domain is ``$ROS_DOMAIN_ID`` (default 0) unless given; Cyclone itself reads ``$CYCLONEDDS_URI``
(interfaces, peers, …) when the domain is first used in the process.

Callbacks run on Cyclone's listener threads: they must be quick and must not close the node. A
sample that does not decode is dropped with a warning (the ``warn`` callable, default
:mod:`logging`), never raised.
"""

from __future__ import annotations

import itertools
import logging
import os
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future
from concurrent.futures import TimeoutError as FutureTimeoutError
from typing import TYPE_CHECKING, Any, TypeVar

from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsPublication
from cyclonedds.builtin_types import DcpsEndpoint
from cyclonedds.core import Entity, Listener
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.qos import Policy, Qos
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

from costbt_backends.ros2 import qos as ros_qos
from costbt_backends.ros2.cdr import MalformedSample, RequestHeader, RosCodec
from costbt_backends.ros2.interfaces import RosTypes, load_types
from costbt_backends.ros2.names import (
    RosNameError,
    expand_name,
    normalize_namespace,
    remap_name,
    validate_full_name,
    validate_node_name,
)
from costbt_backends.ros2.wire import RawSample, WireTypes

if TYPE_CHECKING:
    from costbt_backends.ros2.graph import GraphNode, RosGraph

__all__ = [
    "DOMAIN_ENV",
    "Publisher",
    "Ros2Node",
    "Reply",
    "RosNameError",
    "ServiceClient",
    "ServiceServer",
    "ServiceUnavailable",
    "Subscription",
    "Warn",
    "domain_id_from_env",
    "service_topics",
    "topic_name",
]

#: The environment variable ROS 2 takes the domain id from.
DOMAIN_ENV = "ROS_DOMAIN_ID"
#: Largest domain id ROS 2 allows with Cyclone's default port mapping (rmw: 0..232).
MAX_DOMAIN_ID = 232

#: How long a reply waits for the asking client's reply reader to be matched before it is dropped (s).
REPLY_MATCH_TIMEOUT = 10.0

_LOG = logging.getLogger(__name__)

#: Receives one line per dropped sample or other non-fatal transport problem.
Warn = Callable[[str], None]


class ServiceUnavailable(TimeoutError):
    """No service answered in time (none discovered, or no reply)."""


def domain_id_from_env() -> int:
    """``$ROS_DOMAIN_ID`` as ROS 2 reads it (unset or empty: 0).

    Raises:
        ValueError: not an integer in 0..232.
    """
    raw = os.environ.get(DOMAIN_ENV, "").strip()
    if not raw:
        return 0
    try:
        value = int(raw)
    except ValueError:
        raise ValueError(f"{DOMAIN_ENV}={raw!r} is not an integer") from None
    if not 0 <= value <= MAX_DOMAIN_ID:
        raise ValueError(f"{DOMAIN_ENV}={value} is outside 0..{MAX_DOMAIN_ID}")
    return value


def topic_name(name: str) -> str:
    """The DDS topic of the fully qualified ROS topic ``name`` (``/a/b`` → ``rt/a/b``).

    Raises:
        RosNameError: ``name`` is not a valid fully qualified name (resolve it first).
    """
    return "rt" + validate_full_name(name)


def service_topics(name: str) -> tuple[str, str]:
    """The request and reply DDS topics of the fully qualified ROS service ``name`` (``rq/…Request``, ``rr/…Reply``)."""
    validate_full_name(name)
    return f"rq{name}Request", f"rr{name}Reply"


def _user_data_key(endpoint: Any, key: str) -> str | None:
    """The value of ``key`` in an endpoint's USER_DATA (rmw_cyclonedds' ``k=v;`` list), if there."""
    policy = endpoint.qos[Policy.Userdata] if endpoint.qos is not None else None
    if policy is None:
        return None
    for item in policy.data.decode("ascii", errors="replace").split(";"):
        name, _, value = item.partition("=")
        if name == key:
            return value
    return None


def _bind_reply(handler: Callable[[Any, Reply], None], reply: Reply) -> Callable[[Any], None]:
    """``handler`` with its reply bound: a one-argument callable for :func:`_guarded`."""

    def handle(request: Any) -> None:
        handler(request, reply)

    return handle


def _guarded(callback: Callable[[Any], object], message: object, warn: Warn, where: str) -> None:
    """Call ``callback(message)`` on a listener thread; an exception becomes a warning, not a dead thread."""
    try:
        callback(message)
    except Exception as exc:  # a user callback must not kill Cyclone's listener thread
        warn(f"{where}: callback failed: {type(exc).__name__}: {exc}")


D = TypeVar("D")


def _decoded(
    reader: DataReader[RawSample] | None,
    decode: Callable[[bytes], D],
    dropped: Callable[[MalformedSample], None],
) -> Iterator[tuple[RawSample, D]]:
    """The samples ``reader`` holds now that carry data, each with its decoded payload.

    A dispose or unregister (no data) is skipped; a payload that does not decode goes to
    ``dropped`` and is skipped. ``reader`` is None while it is being deleted: nothing then.
    """
    if reader is None:
        return
    for sample in reader.take(N=64):
        if not isinstance(sample, RawSample):
            continue
        try:
            value = decode(sample.payload)
        except MalformedSample as exc:
            dropped(exc)
            continue
        yield sample, value


def _delete(entity: Entity) -> None:
    """Delete a DDS entity now (Cyclone's Python API deletes in ``__del__``; there is no close())."""
    entity.__del__()


class Publisher:
    """Publishes ROS messages of one type on one topic."""

    def __init__(self, node: Ros2Node, name: str, ros_type: str, profile: ros_qos.Profile) -> None:
        """Create the writer (use :meth:`Ros2Node.publisher`)."""
        self.name = name
        self.ros_type = ros_type
        self._codec = node.codec
        self._sample_type = node.wire.topic_type(ros_type)
        topic = node.topic(topic_name(name), ros_type, profile)
        self._writer = DataWriter(node.participant, topic, qos=profile.to_dds(node.type_user_data(ros_type)))
        node.endpoint(self._writer, is_reader=False)

    def publish(self, message: object) -> None:
        """Send ``message`` (a rosbags dataclass of this publisher's type)."""
        self.publish_raw(self._codec.encode(message, self.ros_type))

    def publish_raw(self, payload: bytes) -> None:
        """Send ``payload`` as it is (CDR bytes; used to test readers against bad samples)."""
        self._writer.write(self._sample_type.of(payload))

    def matched(self) -> int:
        """How many readers this publisher is matched with now."""
        return len(self._writer.get_matched_subscriptions())


class Subscription:
    """Receives ROS messages of one type from one topic, calling back on Cyclone's thread."""

    def __init__(
        self,
        node: Ros2Node,
        name: str,
        ros_type: str,
        callback: Callable[[Any], None],
        profile: ros_qos.Profile,
        ignore_own: bool = False,
        decode: Callable[[bytes], Any] | None = None,
    ) -> None:
        """Create the reader (use :meth:`Ros2Node.subscription`)."""
        self.name = name
        self.ros_type = ros_type
        self._codec = node.codec
        self._decoder = decode
        self._warn = node.warn
        self._callback = callback
        #: Samples dropped as malformed, and samples delivered to the callback.
        self.dropped = 0
        self.received = 0
        topic = node.topic(topic_name(name), ros_type, profile)
        qos = profile.to_dds(node.type_user_data(ros_type))
        if ignore_own:  # this participant's own writers are not delivered here (nor waited on: see subscription)
            qos = qos + Qos(Policy.IgnoreLocal.Participant)
        self._reader: DataReader[RawSample] = DataReader(
            node.participant, topic, qos=qos, listener=Listener(on_data_available=self._on_data)
        )
        node.endpoint(self._reader, is_reader=True)
        # Historical samples (transient-local writers in this process) can arrive while the reader is
        # being created, when the listener cannot reach it yet: take them now.
        self._on_data(self._reader)

    def _on_data(self, reader: DataReader[RawSample] | None) -> None:
        for _sample, message in _decoded(reader, self._decode, self._drop):
            self.received += 1
            _guarded(self._callback, message, self._warn, self.name)

    def _decode(self, payload: bytes) -> Any:
        if self._decoder is not None:
            return self._decoder(payload)
        return self._codec.decode(payload, self.ros_type)

    def _drop(self, exc: MalformedSample) -> None:
        self.dropped += 1
        self._warn(f"{self.name}: dropped a sample: {exc}")

    def matched(self) -> int:
        """How many writers this subscription is matched with now."""
        return len(self._reader.get_matched_publications())


def _service_writer(
    node: Ros2Node, topic: str, ros_type: str, user_data: str, profile: ros_qos.Profile = ros_qos.SERVICES
) -> DataWriter[Any]:
    """A writer of a service's request or reply topic: ``profile``, the endpoint's USER_DATA, owned by ``node``."""
    writer: DataWriter[Any] = DataWriter(
        node.participant,
        node.topic(topic, ros_type, ros_qos.SERVICES, request_header=True),
        qos=profile.to_dds(user_data + node.type_user_data(ros_type)),
    )
    node.endpoint(writer, is_reader=False)
    return writer


def _service_reader(
    node: Ros2Node,
    topic: str,
    ros_type: str,
    user_data: str,
    on_data: Callable[[DataReader[RawSample] | None], None],
) -> DataReader[RawSample]:
    """A reader of a service's request or reply topic calling ``on_data``, like :func:`_service_writer`'s writer."""
    reader: DataReader[RawSample] = DataReader(
        node.participant,
        node.topic(topic, ros_type, ros_qos.SERVICES, request_header=True),
        qos=ros_qos.SERVICES.to_dds(user_data + node.type_user_data(ros_type)),
        listener=Listener(on_data_available=on_data),
    )
    node.endpoint(reader, is_reader=True)
    return reader


class ServiceClient:
    """Calls a ROS 2 service: requests carry rmw_cyclonedds' header, replies are matched by it."""

    def __init__(self, node: Ros2Node, name: str, request_type: str, response_type: str) -> None:
        """Create the request writer and reply reader (use :meth:`Ros2Node.client`)."""
        self.name = name
        self.request_type = request_type
        self.response_type = response_type
        self._codec = node.codec
        self._warn = node.warn
        self._lock = threading.Lock()
        self._pending: dict[int, Future[Any]] = {}
        self._seq = itertools.count(1)
        request_topic, reply_topic = service_topics(name)
        user_data = f"clientid={node.next_endpoint_id()};"
        self._sample_type = node.wire.topic_type(request_type, request_header=True)
        self._writer = _service_writer(node, request_topic, request_type, user_data)
        #: rmw_cyclonedds identifies a client by its request writer's instance handle.
        self.guid = self._writer.get_instance_handle() & 0xFFFF_FFFF_FFFF_FFFF  # the binding gives it signed
        self._reader = _service_reader(node, reply_topic, response_type, user_data, self._on_reply)

    def is_ready(self) -> bool:
        """Whether a service is matched on both the request and the reply topic, and its reply writer is alive.

        A server that offers a liveliness lease (costbt's action server: ``qos.SERVER_LEASE``) stops
        being alive within that lease when its process dies; matching ends only with the
        participant's lease.
        """
        reader = self._reader
        return (
            bool(self._writer.get_matched_subscriptions())
            and bool(reader.get_matched_publications())
            and reader.get_liveliness_changed_status().alive_count > 0
        )

    def wait_for_service(self, timeout: float, stop: threading.Event | None = None) -> bool:
        """Wait up to ``timeout`` seconds for :meth:`is_ready` (polling every 10 ms); its final value."""
        event = stop if stop is not None else threading.Event()
        deadline = _Deadline(timeout)
        while not self.is_ready():
            if deadline.expired() or event.wait(min(0.01, deadline.left())):
                return self.is_ready()
        return True

    def call_async(self, request: object) -> Future[Any]:
        """Send ``request``; the future gets the response (it never fails on its own: time it out)."""
        future: Future[Any] = Future()
        with self._lock:
            seq = next(self._seq)
            self._pending[seq] = future
        payload = self._codec.encode_request(RequestHeader(self.guid, seq), request, self.request_type)
        self._writer.write(self._sample_type.of(payload))
        future.add_done_callback(lambda _f: self._forget(seq))
        return future

    def call(self, request: object, timeout: float) -> Any:
        """Send ``request`` and wait up to ``timeout`` seconds for the response.

        Raises:
            ServiceUnavailable: no response in time.
        """
        future = self.call_async(request)
        try:
            return future.result(timeout=timeout)
        except FutureTimeoutError:
            future.cancel()
            raise ServiceUnavailable(f"{self.name}: no response within {timeout:g} s") from None

    def _forget(self, seq: int) -> None:
        with self._lock:
            self._pending.pop(seq, None)

    def _on_reply(self, reader: DataReader[RawSample] | None) -> None:
        for _sample, (header, response) in _decoded(reader, self._decode, self._drop):
            if header.guid != self.guid:
                continue  # another client's reply
            with self._lock:
                future = self._pending.pop(header.seq, None)
            if future is not None and future.set_running_or_notify_cancel():
                future.set_result(response)

    def _decode(self, payload: bytes) -> tuple[RequestHeader, Any]:
        return self._codec.decode_request(payload, self.response_type)

    def _drop(self, exc: MalformedSample) -> None:
        self._warn(f"{self.name}: dropped a reply: {exc}")


#: Sends the response to one request; may be called later, from any thread, once.
Reply = Callable[[object], None]


class ServiceServer:
    """Serves a ROS 2 service: ``handler(request, reply)`` on Cyclone's thread; ``reply`` echoes the header.

    The handler may call ``reply(response)`` at once or keep it and call it later from another
    thread (an action's ``get_result`` answers when the goal ends).
    """

    def __init__(
        self,
        node: Ros2Node,
        name: str,
        request_type: str,
        response_type: str,
        handler: Callable[[Any, Reply], None],
        profile: ros_qos.Profile = ros_qos.SERVICES,
    ) -> None:
        """Create the request reader and the reply writer (with ``profile``; use :meth:`Ros2Node.service`)."""
        self.name = name
        self.request_type = request_type
        self.response_type = response_type
        self._codec = node.codec
        self._warn = node.warn
        self._handler = handler
        # Per request writer, its client id; the clients whose reply reader this writer has matched
        # (once matched, a client stays so until it leaves, and then replies to it go nowhere anyway).
        self._client_ids: dict[int, str | None] = {}
        self._matched_clients: set[str] = set()
        request_topic, reply_topic = service_topics(name)
        user_data = f"serviceid={node.next_endpoint_id()};"
        self._sample_type = node.wire.topic_type(response_type, request_header=True)
        self._writer = _service_writer(node, reply_topic, response_type, user_data, profile)
        self._late = _LateReplies(self._client_reader_matched, self._write, node, name)
        self._reader = _service_reader(node, request_topic, request_type, user_data, self._on_request)

    def _write(self, payload: bytes) -> None:
        self._writer.write(self._sample_type.of(payload))

    def _on_request(self, reader: DataReader[RawSample] | None) -> None:
        for sample, (header, request) in _decoded(reader, self._decode, self._drop):
            handle = _bind_reply(self._handler, self._replier(header, self._client_id(sample)))
            _guarded(handle, request, self._warn, self.name)

    def _decode(self, payload: bytes) -> tuple[RequestHeader, Any]:
        return self._codec.decode_request(payload, self.request_type)

    def _drop(self, exc: MalformedSample) -> None:
        self._warn(f"{self.name}: dropped a request: {exc}")

    def _client_id(self, sample: RawSample) -> str | None:
        """The ``clientid`` the request's writer announced in USER_DATA (rmw_cyclonedds clients do)."""
        info = getattr(sample, "sample_info", None)
        if info is None:
            return None
        handle = info.publication_handle
        if handle in self._client_ids:
            return self._client_ids[handle]
        endpoint = self._reader.get_matched_publication_data(handle)
        client_id = _user_data_key(endpoint, "clientid") if endpoint is not None else None
        self._client_ids[handle] = client_id
        return client_id

    def _client_reader_matched(self, client_id: str) -> bool:
        if client_id in self._matched_clients:
            return True
        for handle in self._writer.get_matched_subscriptions():
            endpoint = self._writer.get_matched_subscription_data(handle)
            if endpoint is not None and _user_data_key(endpoint, "clientid") == client_id:
                self._matched_clients.add(client_id)
                return True
        return False

    def _replier(self, header: RequestHeader, client_id: str | None) -> Reply:
        def reply(response: object) -> None:
            # Discovery is not symmetric: the client may see this service before this reply writer
            # sees the client's reply reader, and a reply written then is lost. Like rmw_send_response,
            # wait (boundedly) for the reader of the client that asked.
            payload = self._codec.encode_request(header, response, self.response_type)
            if client_id is None or self._client_reader_matched(client_id):
                self._write(payload)
            else:  # held off this (listener) thread until the client's reader is matched
                self._late.add(client_id, payload)

        return reply


class _LateReplies:
    """Replies held until the server's reply writer has matched the reader of the client that asked.

    Discovery is not symmetric: a client may see the service (and send) before the service's reply
    writer sees the client's reply reader, and a reply written then is lost. Like rmw's
    ``send_response``, the reply waits for that reader, here on a thread of its own (started when a
    reply has to wait, ended when none does), so Cyclone's listener thread that runs the handler is
    never held; a reply whose reader does not come within :data:`REPLY_MATCH_TIMEOUT` is dropped
    with a warning.
    """

    def __init__(
        self, matched: Callable[[str], bool], write: Callable[[bytes], None], node: Ros2Node, name: str
    ) -> None:
        self._matched = matched
        self._write = write
        self._node = node
        self._name = name
        self._cond = threading.Condition()
        self._pending: list[tuple[str, bytes, _Deadline]] = []
        self._running = False

    def add(self, client_id: str, payload: bytes) -> None:
        """Write ``payload`` once ``client_id``'s reader is matched (or drop it after the timeout)."""
        with self._cond:
            self._pending.append((client_id, payload, _Deadline(REPLY_MATCH_TIMEOUT)))
            if not self._running:
                self._running = True
                threading.Thread(target=self._run, name=f"late-replies{self._name}", daemon=True).start()
            self._cond.notify()

    def _run(self) -> None:
        while True:
            with self._cond:
                if not self._pending or self._node.closed:
                    self._running = False
                    return
                pending, self._pending = self._pending, []
            waiting = []
            for client_id, payload, deadline in pending:
                if self._matched(client_id):
                    try:
                        self._write(payload)
                    except Exception as exc:  # the node closed meanwhile: its writer is gone
                        if not self._node.closed:
                            self._node.warn(f"{self._name}: could not write a reply: {exc}")
                elif deadline.expired():
                    self._node.warn(f"{self._name}: dropped a reply: client {client_id}'s reader never matched")
                else:
                    waiting.append((client_id, payload, deadline))
            with self._cond:
                self._pending[:0] = waiting
                if waiting:
                    self._cond.wait(0.005)


class Ros2Node:
    """One DDS participant with ROS 2's naming, typing and QoS; owns everything made from it.

    The node is in the ROS graph: it announces itself and every reader and writer it makes on
    ``ros_discovery_info`` (:mod:`~costbt_backends.ros2.graph`), so ``ros2 node list`` and ``ros2
    topic info -v`` show it, and :meth:`graph` lists the nodes others announce.

    Every name given to :meth:`publisher`, :meth:`subscription`, :meth:`client` and :meth:`service`
    is resolved with :meth:`resolve_name` (relative to ``namespace``, ``~`` under the node,
    ``remappings`` applied once); pass the name as written, not an already resolved one, or a
    chain of remappings would apply twice.

    Args:
        name: the node's name (letters, digits, ``_``; not starting with a digit).
        namespace: the node's namespace (``/`` or ``/a/b``; ``robot1`` is taken as ``/robot1``).
        remappings: ``(from, to)`` name rules in order, as ``-r from:=to`` gives them (the first
            that matches a name wins).
        types: the type store; default :func:`~costbt_backends.ros2.interfaces.load_types`.
        domain_id: the DDS domain; default :func:`domain_id_from_env`.
        warn: receives non-fatal problems (dropped samples); default a logging warning.
        enclave: the security enclave written in the participant's USER_DATA (rmw's ``enclave=``).

    Raises:
        RosNameError: the name, the namespace or a remapping is invalid.
    """

    def __init__(
        self,
        name: str,
        *,
        namespace: str = "/",
        remappings: Sequence[tuple[str, str]] = (),
        types: RosTypes | None = None,
        domain_id: int | None = None,
        warn: Warn | None = None,
        enclave: str = "/",
    ) -> None:
        """Check the names, join the domain, announce the node."""
        self.name = validate_node_name(name)
        self.namespace = normalize_namespace(namespace)
        self.remappings = tuple((str(a), str(b)) for a, b in remappings)
        for source, target in self.remappings:  # every rule checked now, not at the first name it meets
            expand_name(source, self.name, self.namespace)
            expand_name(target, self.name, self.namespace)
        self.types = types if types is not None else load_types()
        self.codec = RosCodec(self.types)
        self.wire = WireTypes(self.types)
        self.warn: Warn = warn if warn is not None else _LOG.warning
        self.domain_id = domain_id if domain_id is not None else domain_id_from_env()
        self.participant = DomainParticipant(self.domain_id, qos=Qos(Policy.Userdata(f"enclave={enclave};".encode())))
        self._owned: list[Entity] = []
        self._topics: dict[str, Topic[Any]] = {}
        self._ids = itertools.count(1)
        self._guid = self.participant.get_guid().bytes
        self._lock = threading.Lock()
        self._closed = False
        self._watched: dict[str, tuple[str, str, Callable[[str], None]]] = {}
        self._reported: set[Any] = set()
        self._publications: BuiltinDataReader | None = None
        self._graph: RosGraph | None = None
        try:
            from costbt_backends.ros2.graph import RosGraph

            self._graph = RosGraph(self)
        except BaseException:
            self.close()
            raise

    @property
    def full_name(self) -> str:
        """The node's fully qualified name (``/robot1/boxer``), as ``ros2 node list`` prints it."""
        return f"{self.namespace.rstrip('/')}/{self.name}"

    def type_user_data(self, ros_type: str) -> str:
        """``typehash=RIHS01_…;`` for an endpoint of ``ros_type`` under Jazzy (what rmw_cyclonedds appends to
        USER_DATA, e.g. for ``ros2 topic info -v``); empty under Humble, which announces no hashes."""
        if self.types.distro != "jazzy":
            return ""
        return f"typehash={self.types.type_hash(ros_type)};"

    def resolve_name(self, name: str) -> str:
        """``name`` fully qualified for this node, remappings applied (ROS 2's rules; module :mod:`.names`).

        ``/a`` stays ``/a``; ``a`` → ``<namespace>/a``; ``~/a`` → ``<namespace>/<name>/a``;
        ``{node}``/``{ns}`` substituted; then the first remapping whose resolved ``from`` equals it.

        Raises:
            RosNameError: ``name`` is not a valid ROS 2 name (the message says why).
        """
        return remap_name(expand_name(name, self.name, self.namespace), self.remappings, self.name, self.namespace)

    def graph(self) -> list[GraphNode]:
        """The nodes in the ROS graph now: this one first, then those other participants announced."""
        return self._graph.nodes() if self._graph is not None else []

    def endpoint(self, entity: Entity, is_reader: bool) -> None:
        """Own ``entity`` (a ROS reader or writer of this node) and announce it on ``ros_discovery_info``."""
        self.own(entity)
        if self._graph is not None:
            self._graph.add(entity, is_reader)

    def own(self, entity: Entity) -> None:
        """Delete ``entity`` when the node closes."""
        with self._lock:
            self._owned.append(entity)

    def topic(self, dds_name: str, ros_type: str, profile: ros_qos.Profile, request_header: bool = False) -> Topic[Any]:
        """The DDS topic ``dds_name`` of ``ros_type`` (one per name and node); see ``WireTypes.topic_type``.

        Raises:
            ValueError: the name is already used with another type.
        """
        with self._lock:
            found = self._topics.get(dds_name)
            sample_type = self.wire.topic_type(ros_type, request_header)
            if found is None:
                found = self.wire.create_topic(self.participant, dds_name, sample_type, qos=profile.to_dds())
                self._topics[dds_name] = found
            elif found.data_type is not sample_type:
                raise ValueError(f"{dds_name} is already used with another type than {ros_type}")
            return found

    def watch_inconsistent(self, name: str, ros_type: str, callback: Callable[[str], None]) -> None:
        """Call ``callback(name)`` once for each publisher of topic ``name`` with another type than ``ros_type``.

        DDS keeps such a publisher apart (topic name and type name both have to match), so its
        samples never arrive; this makes it visible. It reads the built-in publication topic.
        """
        name = self.resolve_name(name)
        dds_name, dds_type = topic_name(name), self.wire.topic_type(ros_type).__idl_typename__
        with self._lock:
            self._watched[dds_name] = (dds_type, name, callback)
            if self._publications is not None:
                return
            self._publications = BuiltinDataReader(
                self.participant,
                BuiltinTopicDcpsPublication,
                listener=Listener(on_data_available=self._on_publication),
            )
            self._owned.append(self._publications)
        self._on_publication(self._publications)

    def _on_publication(self, reader: Any) -> None:
        if reader is None:
            return
        for endpoint in reader.take(N=64):
            if not isinstance(endpoint, DcpsEndpoint):
                continue
            with self._lock:
                watched = self._watched.get(endpoint.topic_name)
                fresh = endpoint.key not in self._reported
                if watched is not None and watched[0] != endpoint.type_name and fresh:
                    self._reported.add(endpoint.key)
                else:
                    watched = None
            if watched is not None:
                _guarded(watched[2], watched[1], self.warn, watched[1])

    def next_endpoint_id(self) -> str:
        """A client/service id as rmw_cyclonedds writes it in USER_DATA (GUID prefix + counter)."""
        counter = next(self._ids)
        data = self._guid[:12] + counter.to_bytes(4, "big")
        return f"{data[0]:02x}" + "".join(f".{b:x}" for b in data[1:])

    def publisher(self, name: str, ros_type: str, profile: ros_qos.Profile = ros_qos.DEFAULT) -> Publisher:
        """A publisher of ``ros_type`` on topic ``name``."""
        return Publisher(self, self.resolve_name(name), ros_type, profile)

    def subscription(
        self,
        name: str,
        ros_type: str,
        callback: Callable[[Any], None],
        profile: ros_qos.Profile = ros_qos.DEFAULT,
        ignore_own: bool = False,
        decode: Callable[[bytes], Any] | None = None,
    ) -> Subscription:
        """A subscription to ``ros_type`` on topic ``name``; ``callback(message)`` per valid sample.

        ``decode``: turns a sample's CDR bytes into what the callback gets, instead of the generic
        decoder (raising :class:`~costbt_backends.ros2.cdr.MalformedSample` for a bad sample).

        ``ignore_own``: samples this node publishes on the same topic are not delivered to it. A node
        that both publishes and subscribes a topic should set it: a local delivery runs the reader's
        listener in the writing thread, and a write racing a listener already running for a remote
        sample deadlocked the robot process in ``DataWriter.write``.
        """
        return Subscription(self, self.resolve_name(name), ros_type, callback, profile, ignore_own, decode)

    def client(self, name: str, request_type: str, response_type: str) -> ServiceClient:
        """A client of service ``name``."""
        return ServiceClient(self, self.resolve_name(name), request_type, response_type)

    def service(
        self,
        name: str,
        request_type: str,
        response_type: str,
        handler: Callable[[Any, Reply], None],
        profile: ros_qos.Profile = ros_qos.SERVICES,
    ) -> ServiceServer:
        """A server of service ``name``: ``handler(request, reply)``, see :class:`ServiceServer`."""
        return ServiceServer(self, self.resolve_name(name), request_type, response_type, handler, profile)

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has run."""
        return self._closed

    def close(self) -> None:
        """Announce the node gone, delete every reader and writer, then the participant (idempotent)."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
        graph, self._graph = self._graph, None
        if graph is not None:
            try:
                graph.leave()
            except Exception as exc:  # leaving must not fail on the announcement
                self.warn(f"ros_discovery_info: could not announce the node's end: {exc}")
        with self._lock:
            owned, self._owned = self._owned, []
            topics, self._topics = list(self._topics.values()), {}
        for entity in reversed(owned):
            _delete(entity)
        for topic in topics:
            _delete(topic)
        _delete(self.participant)

    def __enter__(self) -> Ros2Node:
        """Use the node in a ``with`` block; it closes at the end."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Close the node."""
        self.close()


class _Deadline:
    """Seconds left until a point on the monotonic clock (transport timeouts only, not tree time)."""

    def __init__(self, seconds: float) -> None:
        self._end = time.monotonic() + max(0.0, seconds)

    def left(self) -> float:
        """Seconds left, never negative."""
        return max(0.0, self._end - time.monotonic())

    def expired(self) -> bool:
        """Whether no time is left."""
        return self.left() <= 0.0
