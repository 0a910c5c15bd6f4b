"""The ROS graph: ``ros_discovery_info`` announced and read as rmw_cyclonedds and rmw_dds_common do.

ROS 2 tools (``ros2 node list``, ``ros2 topic info -v``, ``rclpy``'s ``get_node_names``) learn
which nodes exist, and which node owns which reader and writer, from the DDS topic
``ros_discovery_info`` (no ``rt/`` prefix: rmw creates it with ROS's namespace conventions off), of
type ``rmw_dds_common/msg/ParticipantEntitiesInfo``: the participant's gid and, per node, its
namespace, name and the gids of its readers and writers. rmw_cyclonedds writes it reliable,
transient local, keep last 1 (a late joiner gets each participant's latest message) and reads it
reliable, transient local, keep all, ignoring its own participant; it republishes it whenever a
node or an endpoint is created or destroyed.

A gid is the entity's DDS GUID (16 bytes: the participant's 12-byte prefix and the 4-byte entity
id) followed by zeros up to the distro's gid size: 24 bytes in Humble (``rmw_gid_t``'s storage and
``rmw_dds_common/msg/Gid``'s ``char[24]``), 16 from Iron on (Jazzy's ``char[16]``). The message is
built with the node's type store, so a ``humble`` node announces 24-byte gids and a ``jazzy`` node
16-byte ones (the two layouts share one DDS type name; ROS does not mix distros on a domain).

A node is also listed by ``ros2 node list`` only if its participant's USER_DATA carries
``enclave=…;`` (rmw_dds_common's graph cache adds a participant from DCPSParticipant by it); the
node's participant has ``enclave=/;``.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsParticipant
from cyclonedds.builtin_types import DcpsParticipant
from cyclonedds.core import Entity, InstanceState, Listener
from cyclonedds.pub import DataWriter
from cyclonedds.qos import Policy, Qos
from cyclonedds.sub import DataReader

from costbt_backends.ros2 import qos as ros_qos
from costbt_backends.ros2.cdr import MalformedSample

if TYPE_CHECKING:
    from costbt_backends.ros2.node import Ros2Node
    from costbt_backends.ros2.wire import RawSample

__all__ = ["DISCOVERY_TOPIC", "GID_SIZES", "PARTICIPANT_INFO", "GraphNode", "RosGraph", "gid_of"]

#: The DDS topic rmw publishes the participants' entities on.
DISCOVERY_TOPIC = "ros_discovery_info"
PARTICIPANT_INFO = "rmw_dds_common/msg/ParticipantEntitiesInfo"
NODE_INFO = "rmw_dds_common/msg/NodeEntitiesInfo"
GID = "rmw_dds_common/msg/Gid"
#: Bytes in ``rmw_dds_common/msg/Gid.data`` per distro.
GID_SIZES: dict[str, int] = {"humble": 24, "jazzy": 16}
#: What rmw_cyclonedds writes ``ros_discovery_info`` with.
WRITER_PROFILE = ros_qos.Profile(depth=1, durability=ros_qos.Durability.TRANSIENT_LOCAL)


@dataclass(frozen=True)
class GraphNode:
    """A node some participant announced: namespace, name, and its endpoints' GUIDs (16 bytes each)."""

    namespace: str
    name: str
    participant: bytes
    readers: tuple[bytes, ...] = ()
    writers: tuple[bytes, ...] = ()

    @property
    def full_name(self) -> str:
        """``/ns/name`` as ``ros2 node list`` prints it."""
        return f"{self.namespace.rstrip('/')}/{self.name}"


def gid_of(entity: Entity) -> bytes:
    """The entity's DDS GUID, 16 bytes, as rmw_cyclonedds copies it into a gid."""
    return bytes(entity.get_guid().bytes)


class RosGraph:
    """Announces ``node``'s entities on ``ros_discovery_info`` and keeps what other participants announce.

    Made by :class:`~costbt_backends.ros2.node.Ros2Node`; :meth:`add` and :meth:`remove` are called
    for every ROS endpoint the node makes or deletes (its own graph endpoints are not listed, as
    rmw does not list them).
    """

    def __init__(self, node: Ros2Node) -> None:
        """Create the discovery writer and reader and announce the node (with no endpoints yet)."""
        self.node = node
        self._lock = threading.Lock()
        self._readers: list[bytes] = []
        self._writers: list[bytes] = []
        self._gone = False
        self._peers: dict[bytes, tuple[GraphNode, ...]] = {}
        self._gid_size = GID_SIZES.get(node.types.distro, 16)
        self._sample_type = node.wire.topic_type(PARTICIPANT_INFO)
        self.participant_gid = gid_of(node.participant)
        topic = node.topic(DISCOVERY_TOPIC, PARTICIPANT_INFO, WRITER_PROFILE)
        self._writer: DataWriter[Any] = DataWriter(node.participant, topic, qos=WRITER_PROFILE.to_dds())
        node.own(self._writer)
        reader_qos = WRITER_PROFILE.to_dds() + Qos(Policy.History.KeepAll, Policy.IgnoreLocal.Participant)
        self._reader: DataReader[RawSample] = DataReader(
            node.participant, topic, qos=reader_qos, listener=Listener(on_data_available=self._on_info)
        )
        node.own(self._reader)
        self._participants = BuiltinDataReader(
            node.participant, BuiltinTopicDcpsParticipant, listener=Listener(on_data_available=self._on_participant)
        )
        node.own(self._participants)
        self.publish()
        self._on_info(self._reader)

    # -- this node ------------------------------------------------------------------------------
    def add(self, entity: Entity, is_reader: bool) -> None:
        """List ``entity`` (a reader or writer of the node) and announce the change."""
        with self._lock:
            (self._readers if is_reader else self._writers).append(gid_of(entity))
        self.publish()

    def remove(self, entity: Entity, is_reader: bool) -> None:
        """Stop listing ``entity`` and announce the change."""
        gid = gid_of(entity)
        with self._lock:
            found = self._readers if is_reader else self._writers
            if gid in found:
                found.remove(gid)
        self.publish()

    def leave(self) -> None:
        """Announce the participant without the node (its destruction), as rmw_destroy_node does."""
        with self._lock:
            self._gone = True
        self.publish()

    def publish(self) -> None:
        """Write the participant's current entities (one node, or none once it left)."""
        types = self.node.types
        with self._lock:
            nodes = []
            if not self._gone:
                nodes.append(
                    types.message(
                        NODE_INFO,
                        node_namespace=self.node.namespace,
                        node_name=self.node.name,
                        reader_gid_seq=[self._gid(g) for g in self._readers],
                        writer_gid_seq=[self._gid(g) for g in self._writers],
                    )
                )
            message = types.message(PARTICIPANT_INFO, gid=self._gid(self.participant_gid), node_entities_info_seq=nodes)
            payload = self.node.codec.encode(message, PARTICIPANT_INFO)
            self._writer.write(self._sample_type.of(payload))

    def _gid(self, guid: bytes) -> Any:
        import numpy as np

        data = np.zeros(self._gid_size, dtype=np.uint8)
        data[: len(guid)] = np.frombuffer(guid, dtype=np.uint8)[: self._gid_size]
        return self.node.types.message(GID, data=data)

    def own_nodes(self) -> tuple[GraphNode, ...]:
        """This participant's node as announced now."""
        with self._lock:
            if self._gone:
                return ()
            return (
                GraphNode(
                    self.node.namespace,
                    self.node.name,
                    self.participant_gid,
                    tuple(self._readers),
                    tuple(self._writers),
                ),
            )

    # -- the others ------------------------------------------------------------------------------
    def nodes(self) -> list[GraphNode]:
        """Every node known now: this one, then the others' (by participant, in arrival order)."""
        with self._lock:
            peers = [n for group in self._peers.values() for n in group]
        return [*self.own_nodes(), *peers]

    def _on_info(self, reader: DataReader[RawSample] | None) -> None:
        from costbt_backends.ros2.wire import RawSample

        if reader is None:
            return
        for sample in reader.take(N=64):
            if not isinstance(sample, RawSample):
                continue
            try:
                message: Any = self.node.codec.decode(sample.payload, PARTICIPANT_INFO)
            except MalformedSample as exc:
                self.node.warn(f"{DISCOVERY_TOPIC}: dropped a sample: {exc}")
                continue
            participant = _guid(message.gid.data)
            group = tuple(
                GraphNode(
                    str(n.node_namespace),
                    str(n.node_name),
                    participant,
                    tuple(_guid(g.data) for g in n.reader_gid_seq),
                    tuple(_guid(g.data) for g in n.writer_gid_seq),
                )
                for n in message.node_entities_info_seq
            )
            with self._lock:
                if participant != self.participant_gid:
                    self._peers[participant] = group

    def _on_participant(self, reader: Any) -> None:
        """A participant that left takes its nodes with it (rmw's graph cache does the same)."""
        if reader is None:
            return
        for sample in reader.take(N=64):
            if not isinstance(sample, DcpsParticipant):
                continue
            info = getattr(sample, "sample_info", None)
            if info is not None and info.instance_state != InstanceState.Alive:
                with self._lock:
                    self._peers.pop(bytes(sample.key.bytes), None)


def _guid(data: Any) -> bytes:
    """The 16-byte GUID in a gid's ``data`` (whatever the distro's size)."""
    return bytes(bytearray(int(b) & 0xFF for b in data))[:16]
