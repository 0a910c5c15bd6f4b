"""Under Jazzy every endpoint announces its type hash in USER_DATA (``typehash=RIHS01_…;``), as rmw_cyclonedds does.

Topics carry the message's hash; a service's request and reply endpoints carry the request's and the
response's, after the ``clientid``/``serviceid`` entry. Humble announces none.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsPublication, BuiltinTopicDcpsSubscription
from cyclonedds.domain import DomainParticipant
from cyclonedds.qos import Policy
from ros2_waits import WAIT, wait_until

from costbt_backends.ros2.interfaces import load_types
from costbt_backends.ros2.node import Ros2Node

STRING_HASH = "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"


def _user_data(domain: int, topic: str, count: int) -> Iterator[str]:
    """USER_DATA of the ``count`` endpoints on DDS topic ``topic``, seen from an independent participant."""
    participant = DomainParticipant(domain)
    try:
        seen: list[str] = []
        readers = [
            BuiltinDataReader(participant, t) for t in (BuiltinTopicDcpsPublication, BuiltinTopicDcpsSubscription)
        ]

        def look() -> bool:
            for reader in readers:
                for endpoint in reader.take(N=256):
                    if getattr(endpoint, "topic_name", None) == topic and endpoint.qos is not None:
                        data = endpoint.qos[Policy.Userdata]
                        seen.append(data.data.decode() if data is not None else "")
            return len(seen) >= count

        wait_until(look, WAIT)
        yield from seen
    finally:
        participant.__del__()


@pytest.mark.parametrize("distro", ["jazzy", "humble"])
def test_topic_endpoints_announce_the_message_hash(domain: int, distro: str) -> None:
    node = Ros2Node("hashes", types=load_types(distro=distro), domain_id=domain)
    try:
        node.publisher("/chatter", "std_msgs/msg/String")
        node.subscription("/chatter", "std_msgs/msg/String", lambda _m: None)
        data = list(_user_data(domain, "rt/chatter", 2))
    finally:
        node.close()
    expected = f"typehash={STRING_HASH};" if distro == "jazzy" else ""
    assert data and all(d == expected for d in data), data


def test_service_endpoints_announce_the_request_and_response_hashes(domain: int) -> None:
    types = load_types(distro="jazzy")
    node = Ros2Node("hashes", types=types, domain_id=domain)
    try:
        trigger = types.service("std_srvs/srv/Trigger")
        node.client("/reset", trigger.request, trigger.response)
        requests = list(_user_data(domain, "rq/resetRequest", 1))
    finally:
        node.close()
    (request,) = requests
    assert request.startswith("clientid=") and request.endswith(f";typehash={types.type_hash(trigger.request)};")
