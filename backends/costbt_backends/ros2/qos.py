"""ROS 2's QoS profiles as Cyclone DDS QoS, the way rmw_cyclonedds translates them.

rmw_cyclonedds (``create_readwrite_qos``) turns a ROS profile into: history (keep-last *depth*),
reliability (reliable with an infinite blocking time, or best-effort), durability (volatile, or
transient-local with a durability service keeping the same history), automatic liveliness with an
infinite lease, and no auto-dispose of unregistered instances. It also restricts the data
representation to XCDR1 (its sertype allows only ``DDS_DATA_REPRESENTATION_FLAG_XCDR1``); a writer
offering XCDR2 would not match a ROS 2 reader. One departure: costbt's action server offers a
finite liveliness lease (:data:`SERVER_LEASE`) on its writers, so that its clients see it die
sooner; a reader requesting the infinite lease matches a writer offering any lease.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from enum import Enum

from cyclonedds.qos import Policy, Qos

__all__ = [
    "ACTION_STATUS",
    "DEFAULT",
    "SENSOR_DATA",
    "SERVER_LEASE",
    "PROFILES",
    "SERVICES",
    "TRANSIENT_LOCAL",
    "Durability",
    "Profile",
    "Reliability",
    "profile",
]

#: Cyclone's "infinite" duration (``DDS_INFINITY``) and "unlimited" length.
_INFINITY = 0x7FFF_FFFF_FFFF_FFFF
_UNLIMITED = -1
#: Seconds: the liveliness lease costbt's action server offers on every writer (replies, status,
#: feedback). Cyclone asserts it for the process on its own; when the process dies, a client's
#: readers see the writers lose liveliness within this time, where matching only ends with the
#: participant's lease (Cyclone's default: 10 s). Readers keep requesting an infinite lease, so they
#: match any server (an rclcpp server offers an infinite lease: its loss is seen after the 10 s).
SERVER_LEASE = 2.0


class Reliability(str, Enum):
    """ROS 2 reliability."""

    RELIABLE = "reliable"
    BEST_EFFORT = "best_effort"


class Durability(str, Enum):
    """ROS 2 durability."""

    VOLATILE = "volatile"
    TRANSIENT_LOCAL = "transient_local"


@dataclass(frozen=True)
class Profile:
    """A ROS 2 QoS profile (the policies costbt uses; deadline and lifespan are ROS's defaults).

    ``lease`` is the liveliness lease in seconds (automatic liveliness; None: infinite, ROS's default).
    """

    depth: int
    reliability: Reliability = Reliability.RELIABLE
    durability: Durability = Durability.VOLATILE
    lease: float | None = None

    def with_lease(self, seconds: float) -> Profile:
        """This profile with a liveliness lease of ``seconds``."""
        return replace(self, lease=seconds)

    def to_dds(self, user_data: str = "") -> Qos:
        """The Cyclone DDS QoS rmw_cyclonedds would use for this profile, with ``user_data`` attached."""
        policies: list[object] = [
            Policy.History.KeepLast(self.depth),
            Policy.Liveliness.Automatic(
                lease_duration=_INFINITY if self.lease is None else round(self.lease * 1_000_000_000)
            ),
            Policy.WriterDataLifecycle(autodispose=False),
            Policy.DataRepresentation(use_cdrv0_representation=True),
        ]
        if self.reliability is Reliability.RELIABLE:
            policies.append(Policy.Reliability.Reliable(max_blocking_time=_INFINITY))
        else:
            policies.append(Policy.Reliability.BestEffort)
        if self.durability is Durability.TRANSIENT_LOCAL:
            policies.append(Policy.Durability.TransientLocal)
            policies.append(
                Policy.DurabilityService(
                    cleanup_delay=0,
                    history=Policy.History.KeepLast(self.depth),
                    max_samples=_UNLIMITED,
                    max_instances=_UNLIMITED,
                    max_samples_per_instance=_UNLIMITED,
                )
            )
        else:
            policies.append(Policy.Durability.Volatile)
        if user_data:
            policies.append(Policy.Userdata(user_data.encode("ascii")))
        return Qos(*policies)


#: rmw_qos_profile_default: reliable, volatile, keep last 10 (topics, the action feedback topic).
DEFAULT = Profile(depth=10)
#: rmw_qos_profile_sensor_data: best effort, volatile, keep last 5 (poses, presence).
SENSOR_DATA = Profile(depth=5, reliability=Reliability.BEST_EFFORT)
#: rmw_qos_profile_services_default: reliable, volatile, keep last 10 (services, action services).
SERVICES = Profile(depth=10)
#: rcl_action_qos_profile_status_default: reliable, transient local, keep last 1 (action status).
ACTION_STATUS = Profile(depth=1, durability=Durability.TRANSIENT_LOCAL)
#: A latched topic: reliable, transient local, keep last 1 (a late subscriber gets the last message).
TRANSIENT_LOCAL = Profile(depth=1, durability=Durability.TRANSIENT_LOCAL)

#: The profiles a ROS leaf's ``qos`` option names.
PROFILES: dict[str, Profile] = {"default": DEFAULT, "sensor_data": SENSOR_DATA, "transient_local": TRANSIENT_LOCAL}


def profile(name: str) -> Profile:
    """The profile ``name`` (a key of :data:`PROFILES`).

    Raises:
        ValueError: no such profile (the message lists them).
    """
    found = PROFILES.get(name)
    if found is None:
        raise ValueError(f"unknown QoS profile {name!r} (one of {', '.join(PROFILES)})")
    return found
