"""Run one peer as its own process: ``python -m peers KIND [--name NAME] [--text TEXT]``.

Kinds: ``action`` (an ExecuteTask server on ``--name``, default ``/costbt/execute_task``),
``fibonacci`` (an example_interfaces/action/Fibonacci server, default ``/fibonacci``), ``trigger``
(a std_srvs/srv/Trigger server on ``--name``, default ``/trigger``, answering ``success=True``,
``message=--text``), ``chatter`` (publishes std_msgs/msg/String ``--text`` on ``--name`` every 20 ms),
``battery`` (publishes a sensor_msgs/msg/BatteryState on ``--name`` every 20 ms), ``echo`` (prints
each std_msgs/msg/String received on ``--name`` as a line ``data: <text>``). The domain is
``$ROS_DOMAIN_ID``; Cyclone reads ``$CYCLONEDDS_URI``. Prints ``ready``, then serves until standard
input closes.
"""

from __future__ import annotations

import argparse
import sys
import threading

from . import idl
from .action import FIBONACCI, ActionServer, fibonacci
from .dds import SENSOR_DATA, Peer, topic
from .service import Reply, ServiceServer
from .topics import Publisher

_DEFAULT_NAMES = {
    "action": "/costbt/execute_task",
    "fibonacci": "/fibonacci",
    "trigger": "/trigger",
    "chatter": "/chatter",
    "battery": "/battery_state",
    "echo": "/chatter",
}


def _battery() -> idl.BatteryState:
    header = idl.Header(stamp=idl.Time(sec=12, nanosec=34), frame_id="base_link")
    return idl.BatteryState(
        header=header,
        voltage=24.5,
        percentage=0.75,
        power_supply_status=2,
        present=True,
        cell_voltage=[4.0, 4.5],
        location="bay",
        serial_number="SN-1",
    )


def _publish_until(stop: threading.Event, publisher: Publisher, sample: object) -> None:
    while not stop.wait(0.02):
        publisher.publish(sample)


def main(argv: list[str] | None = None) -> int:
    """Start the peer named by the arguments and serve until stdin closes."""
    parser = argparse.ArgumentParser(prog="python -m peers")
    parser.add_argument("kind", choices=sorted(_DEFAULT_NAMES))
    parser.add_argument("--name")
    parser.add_argument("--text", default="peer")
    args = parser.parse_args(argv)
    name = args.name or _DEFAULT_NAMES[args.kind]
    peer = Peer()
    stop = threading.Event()
    try:
        if args.kind == "action":
            ActionServer(peer, name)
        elif args.kind == "fibonacci":
            ActionServer(peer, name, FIBONACCI, fibonacci)
        elif args.kind == "trigger":

            def trigger(_request: idl.TriggerRequest, reply: Reply) -> None:
                reply(idl.TriggerResponse(success=True, message=args.text))

            ServiceServer(peer, name, idl.TriggerRequest, idl.TriggerResponse, trigger)
        elif args.kind in ("chatter", "battery"):
            sample: object = idl.String(data=args.text) if args.kind == "chatter" else _battery()
            data_type = idl.String if args.kind == "chatter" else idl.BatteryState
            profile = SENSOR_DATA if args.kind == "battery" else None
            publisher = Publisher(peer, name, data_type, *([profile] if profile is not None else []))
            threading.Thread(target=_publish_until, args=(stop, publisher, sample), daemon=True).start()
        else:

            def show(reader: object) -> None:
                for got in reader.take(N=64):  # type: ignore[attr-defined]
                    if isinstance(got, idl.String):
                        print(f"data: {got.data}", flush=True)

            peer.reader(topic(name), idl.String, on_data=show)
        print("ready", flush=True)
        sys.stdin.read()
    finally:
        stop.set()
        peer.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
