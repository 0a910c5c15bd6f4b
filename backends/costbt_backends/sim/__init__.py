"""The sim backend: a deterministic simulated work cell with a mobile manipulator and scripted workers.

See :mod:`costbt_backends.sim.backend` (the backend and the trace events it adds),
:mod:`.scenario` (the ``--scenario`` YAML), :mod:`.cell` (the cell, usable without a tree),
:mod:`.leaves` (the leaf types) and :mod:`.session` (step-by-step runs for the web page and ROS 2).
"""

from costbt_backends.sim.backend import SimBackend

__all__ = ["SimBackend"]
