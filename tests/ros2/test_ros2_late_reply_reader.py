"""A service's reply reaches a client whose reply reader the server discovers late.

Discovery is not symmetric: a client can send before the service's reply writer has matched the
client's reply reader. The server waited 1 s for it and then wrote the reply anyway, so on a loaded
machine the reply was lost (seen once in 40 fresh-client calls under parallel tests). Here the
client's reply reader is created 1.5 s after its request was sent.
"""

from __future__ import annotations

import threading
from typing import Any

from ros2_waits import WAIT, MakeNode, wait_until

from costbt_backends.ros2.cdr import RequestHeader
from costbt_backends.ros2.interfaces import RosTypes
from costbt_backends.ros2.node import Reply, _service_reader, _service_writer, service_topics


def test_the_reply_waits_for_the_clients_reader(make_node: MakeNode, types: RosTypes) -> None:
    trigger = types.service("std_srvs/srv/Trigger")

    def handle(_request: Any, reply: Reply) -> None:
        reply(types.message(trigger.response, success=True, message="reset"))

    make_node("server").service("/reset", trigger.request, trigger.response, handle)
    client = make_node("client")
    request_topic, reply_topic = service_topics("/reset")
    user_data = f"clientid={client.next_endpoint_id()};"
    writer = _service_writer(client, request_topic, trigger.request, user_data)
    assert wait_until(lambda: bool(writer.get_matched_subscriptions()), WAIT)
    sample = client.wire.topic_type(trigger.request, request_header=True)
    request = types.message(trigger.request)
    writer.write(sample.of(client.codec.encode_request(RequestHeader(7, 1), request, trigger.request)))
    threading.Event().wait(1.5)  # longer than the old wait: its reply went to no reader
    replies: list[Any] = []

    def on_reply(reader: Any) -> None:
        for got in reader.take(N=8) if reader is not None else []:
            replies.append(client.codec.decode_request(got.payload, trigger.response))

    _service_reader(client, reply_topic, trigger.response, user_data, on_reply)
    assert wait_until(lambda: bool(replies), WAIT)
    header, response = replies[0]
    assert (header.guid, header.seq, response.message) == (7, 1, "reset")
