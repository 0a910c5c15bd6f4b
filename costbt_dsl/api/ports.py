"""Ports declared in Python: ``InputPort``, ``OutputPort`` and ``BidirectionalPort``, as BT.CPP names them.

Each returns the catalogue's own :class:`~costbt_dsl.ir.catalogue.PortSpec`, so a port declared in
Python is checked, converted, drawn in the palette and written to the schemas exactly like one
declared in a ``<TreeNodesModel>``::

    provided_ports = (
        InputPort("station", str, description="dock to go to"),
        InputPort("speed", float, default=0.5),
        OutputPort("pose"),
    )

``type`` is a Python type (``int``, ``float``, ``bool``, ``str``, :class:`NodeStatus`), a C++ type name
as BT.CPP writes it (``"double"``, ``"std::string"``), or anything else (``list``, a class of
yours, omitted), which makes the port untyped: its values are passed through unconverted.
"""

from __future__ import annotations

from typing import Any

from costbt_dsl.api.status import NodeStatus
from costbt_dsl.ir.catalogue import PORT_TYPES, PortSpec, port_type_from_cpp
from costbt_dsl.ir.document import PortDirection

__all__ = ["NO_DEFAULT", "BidirectionalPort", "InputPort", "OutputPort", "port_type", "default_text"]


class _NoDefault:
    """The marker of a port without a default (a required port)."""

    _instance: _NoDefault | None = None

    def __new__(cls) -> _NoDefault:
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __repr__(self) -> str:
        return "NO_DEFAULT"


#: The default of ``default``: the port is required.
NO_DEFAULT: Any = _NoDefault()

_PYTHON_TYPES: dict[object, tuple[str, str]] = {
    int: ("int", "int"),
    float: ("double", "double"),
    bool: ("bool", "bool"),
    str: ("string", "std::string"),
    NodeStatus: ("NodeStatus", "BT::NodeStatus"),
}


def port_type(value_type: object) -> tuple[str, str | None]:
    """The canonical port type and the type name shown in palettes for a declared ``type``.

    >>> port_type(float), port_type("std::string"), port_type(list)
    (('double', 'double'), ('string', 'std::string'), ('any', 'list'))
    """
    if value_type is None or value_type is Any or value_type is object:
        return "any", None
    known = _PYTHON_TYPES.get(value_type)
    if known is not None:
        return known
    if isinstance(value_type, str):
        canonical = value_type if value_type in PORT_TYPES else port_type_from_cpp(value_type)
        return canonical, value_type
    name = getattr(value_type, "__qualname__", None) or getattr(value_type, "__name__", None) or str(value_type)
    return "any", str(name)


def default_text(value: object) -> str | None:
    """A Python default as the port's default text (None for :data:`NO_DEFAULT`).

    Strings are kept as they are (``"{key}"`` is a blackboard reference); booleans are written
    ``true``/``false``, numbers with ``repr``, statuses by name.
    """
    if value is NO_DEFAULT or value is None:  # None: no default (read it with get_input(name, None))
        return None
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, NodeStatus):
        return value.name
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _port(direction: PortDirection, name: str, value_type: object, default: object, description: str) -> PortSpec:
    canonical, shown = port_type(value_type)
    return PortSpec(name, direction, canonical, default_text(default), description, shown)


def InputPort(  # noqa: N802 - BT.CPP's name
    name: str, type: object = None, default: object = NO_DEFAULT, description: str = ""
) -> PortSpec:
    """An input port (BT.CPP's ``InputPort<T>(name, default, description)``); required unless ``default`` is given."""
    return _port("input", name, type, default, description)


def OutputPort(  # noqa: N802 - BT.CPP's name
    name: str, type: object = None, default: object = NO_DEFAULT, description: str = ""
) -> PortSpec:
    """An output port; ``default`` is the entry it writes when the tree does not map it (``"{pose}"``)."""
    return _port("output", name, type, default, description)


def BidirectionalPort(  # noqa: N802 - BT.CPP's name
    name: str, type: object = None, default: object = NO_DEFAULT, description: str = ""
) -> PortSpec:
    """An input/output port (``inout``)."""
    return _port("inout", name, type, default, description)
