"""costbt's nodes in the ROS graph: ``ros_discovery_info`` as rmw_cyclonedds publishes it, read by a peer written here.

The peer is a plain Cyclone participant whose ``ParticipantEntitiesInfo`` reader is typed from
rmw_dds_common's message definitions in this file (Cyclone decodes the samples; nothing of the
backend's wire code is used), for Humble's 24-byte and Jazzy's 16-byte gids. It checks what
``ros2 node list`` and ``ros2 topic info -v`` rely on: the node's namespace and name, and reader
and writer gids that are the GUIDs of the DDS endpoints Cyclone's built-in topics show for the
node's participant.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsPublication, BuiltinTopicDcpsSubscription
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct, make_idl_struct
from cyclonedds.idl import types as _t
from cyclonedds.qos import Policy, Qos
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from ros2_waits import WAIT, MakeNode, wait_until

from costbt_backends.ros2 import qos as ros_qos
from costbt_backends.ros2.interfaces import RosTypes, load_types
from costbt_backends.ros2.node import Ros2Node

_COUNTER = itertools.count()
#: cyclonedds' IDL type constructors, untyped for mypy.
t: Any = _t


def _peer_types(gid_size: int) -> type[IdlStruct]:
    """rmw_dds_common's ParticipantEntitiesInfo as rosidl maps it to IDL (``char`` → uint8), for one gid size."""
    n = next(_COUNTER)
    prefix = "rmw_dds_common::msg::dds_::"
    gid = make_idl_struct(f"Gid{n}", prefix + "Gid_", {"data": t.array[t.uint8, gid_size]})
    node = make_idl_struct(
        f"NodeEntitiesInfo{n}",
        prefix + "NodeEntitiesInfo_",
        {
            "node_namespace": t.bounded_str[256],
            "node_name": t.bounded_str[256],
            "reader_gid_seq": t.sequence[gid],
            "writer_gid_seq": t.sequence[gid],
        },
    )
    return make_idl_struct(
        f"ParticipantEntitiesInfo{n}",
        prefix + "ParticipantEntitiesInfo_",
        {"gid": gid, "node_entities_info_seq": t.sequence[node]},
    )


class Peer:
    """A plain Cyclone participant reading ``ros_discovery_info`` and the built-in endpoint topics."""

    def __init__(self, domain: int, gid_size: int) -> None:
        self.participant = DomainParticipant(domain)
        self.info_type = _peer_types(gid_size)
        topic = Topic(self.participant, "ros_discovery_info", self.info_type)
        qos = Qos(
            Policy.Reliability.Reliable(max_blocking_time=10**9),
            Policy.Durability.TransientLocal,
            Policy.History.KeepAll,
            Policy.DataRepresentation(use_cdrv0_representation=True),
        )
        self.reader: DataReader[Any] = DataReader(self.participant, topic, qos=qos)
        self.publications = BuiltinDataReader(self.participant, BuiltinTopicDcpsPublication)
        self.subscriptions = BuiltinDataReader(self.participant, BuiltinTopicDcpsSubscription)
        self.latest: dict[bytes, Any] = {}
        self.writers: dict[bytes, Any] = {}
        self.readers: dict[bytes, Any] = {}

    def poll(self) -> None:
        for sample in self.reader.take(N=100):
            self.latest[bytes(sample.gid.data)[:16]] = sample
        for endpoint in self.publications.take(N=200):
            self.writers[endpoint.key.bytes] = endpoint
        for endpoint in self.subscriptions.take(N=200):
            self.readers[endpoint.key.bytes] = endpoint

    def nodes_of(self, participant: bytes) -> list[Any]:
        self.poll()
        found = self.latest.get(participant)
        return list(found.node_entities_info_seq) if found is not None else []

    def endpoints_of(self, participant: bytes, table: dict[bytes, Any]) -> set[bytes]:
        """The GUIDs of the participant's ROS endpoints (not its ros_discovery_info ones, nor the built-in
        readers Cyclone announces on ``DCPS…`` topics, which rmw's graph cache skips too)."""
        return {
            key
            for key, e in table.items()
            if e.participant_key.bytes == participant
            and e.topic_name != "ros_discovery_info"
            and not e.topic_name.startswith("DCPS")
        }

    def close(self) -> None:
        self.participant.__del__()


@pytest.fixture()
def peer(domain: int) -> Callable[[int], Peer]:
    made: list[Peer] = []

    def make(gid_size: int) -> Peer:
        p = Peer(domain, gid_size)
        made.append(p)
        return p

    yield make  # type: ignore[misc]
    for p in made:
        p.close()


def _gids(seq: Any) -> set[bytes]:
    return {bytes(g.data)[:16] for g in seq}


@pytest.mark.parametrize("distro,gid_size", [("humble", 24), ("jazzy", 16)])
def test_node_and_endpoints_announced_with_dds_guids(
    distro: str, gid_size: int, domain: int, peer: Callable[[int], Peer], interfaces_dir: Path
) -> None:
    types: RosTypes = load_types(interfaces_dir, distro=distro)
    watcher = peer(gid_size)
    node = Ros2Node("boxer", namespace="/robot1", types=types, domain_id=domain)
    try:
        node.publisher("status", "std_msgs/msg/String")
        node.subscription("/chatter", "std_msgs/msg/String", lambda _m: None, ros_qos.SENSOR_DATA)
        action = types.execute_task
        node.client("~/reset", action.get_result_request, action.get_result_response)
        me = node.participant.get_guid().bytes
        expected_writers: set[bytes] = set()
        expected_readers: set[bytes] = set()

        def announced() -> bool:
            nonlocal expected_writers, expected_readers
            nodes = watcher.nodes_of(me)
            expected_writers = watcher.endpoints_of(me, watcher.writers)
            expected_readers = watcher.endpoints_of(me, watcher.readers)
            return (
                len(nodes) == 1
                and len(expected_writers) == 2  # rt/robot1/status, rq/robot1/boxer/resetRequest
                and len(expected_readers) == 2  # rt/chatter, rr/robot1/boxer/resetReply
                and _gids(nodes[0].writer_gid_seq) == expected_writers
                and _gids(nodes[0].reader_gid_seq) == expected_readers
            )

        assert wait_until(announced), (watcher.nodes_of(me), expected_writers, expected_readers)
        (info,) = watcher.nodes_of(me)
        assert (info.node_namespace, info.node_name) == ("/robot1", "boxer")
        latest = watcher.latest[me]
        assert bytes(latest.gid.data)[:16] == me
        assert bytes(latest.gid.data)[16:] == bytes(gid_size - 16)  # zero padding (Humble's 24 bytes)
        topics = {watcher.writers[k].topic_name for k in expected_writers}
        assert topics == {"rt/robot1/status", "rq/robot1/boxer/resetRequest"}
    finally:
        node.close()


def test_a_new_endpoint_is_announced_and_a_closed_node_leaves(
    domain: int, peer: Callable[[int], Peer], types: RosTypes
) -> None:
    watcher = peer(24)
    node = Ros2Node("late", types=types, domain_id=domain)
    me = node.participant.get_guid().bytes
    try:
        assert wait_until(lambda: len(watcher.nodes_of(me)) == 1)
        assert not watcher.nodes_of(me)[0].writer_gid_seq
        node.publisher("/later", "std_msgs/msg/Bool")
        assert wait_until(lambda: len(watcher.nodes_of(me)[0].writer_gid_seq) == 1)
    finally:
        node.close()
    assert wait_until(lambda: watcher.nodes_of(me) == [])  # the last word before leaving: no node


def test_graph_lists_the_other_nodes(make_node: MakeNode) -> None:
    here = make_node("here", namespace="/cell")
    there = make_node("there", namespace="/robot1")
    assert wait_until(lambda: "/robot1/there" in {n.full_name for n in here.graph()})
    assert here.graph()[0].full_name == "/cell/here"  # itself first
    assert wait_until(lambda: "/cell/here" in {n.full_name for n in there.graph()})
    there.close()
    assert wait_until(lambda: "/robot1/there" not in {n.full_name for n in here.graph()}, WAIT)
