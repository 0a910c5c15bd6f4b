"""ROS 2's QoS profiles as Cyclone DDS QoS, the way rmw_cyclonedds translates them.

rmw_cyclonedds (``create_readwrite_qos``) turns a ROS profile into: history (keep-last *depth*),
reliability (reliable with an infinite blocking time, or best-effort), durability (volatile, or
transient-local with a durability service keeping the same history), automatic liveliness, and no
auto-dispose of unregistered instances. It also restricts the data representation to XCDR1 (its
sertype allows only ``DDS_DATA_REPRESENTATION_FLAG_XCDR1``); a writer offering XCDR2 would not match
a ROS 2 reader.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from cyclonedds.qos import Policy, Qos

__all__ = [
    "ACTION_STATUS",
    "DEFAULT",
    "SENSOR_DATA",
    "SERVICES",
    "Durability",
    "Profile",
    "Reliability",
]

#: Cyclone's "infinite" duration (``DDS_INFINITY``) and "unlimited" length.
_INFINITY = 0x7FFF_FFFF_FFFF_FFFF
_UNLIMITED = -1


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
    """A ROS 2 QoS profile (the policies costbt uses; deadline, lifespan and lease are ROS's defaults)."""

    depth: int
    reliability: Reliability = Reliability.RELIABLE
    durability: Durability = Durability.VOLATILE

    def to_dds(self, user_data: str = "") -> Qos:
        """The Cyclone DDS QoS rmw_cyclonedds would use for this profile, with ``user_data`` attached."""
        policies: list[object] = [
            Policy.History.KeepLast(self.depth),
            Policy.Liveliness.Automatic(lease_duration=_INFINITY),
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
