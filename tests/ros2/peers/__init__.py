"""Independent ROS 2 peers for costbt's interop tests: Cyclone DDS participants that share no code with costbt.

Each peer is written from the ROS interface definitions and rmw_cyclonedds' conventions alone
(:mod:`.idl` holds the hand-written structs, :mod:`.dds` the names and QoS); nothing is imported
from ``costbt_backends``. In-process: :class:`~.action.ActionServer`, :class:`~.action.ActionClient`,
:class:`~.service.ServiceServer`, :class:`~.service.ServiceClient`, :class:`~.topics.Publisher`,
:class:`~.topics.Subscriber` on a :class:`~.dds.Peer`. As a subprocess: ``python -m peers KIND …``
(from ``tests/ros2``; ``python -m tests.ros2.peers`` from the repository root), see
:mod:`.__main__`; it prints ``ready`` and serves until its standard input closes.
"""
