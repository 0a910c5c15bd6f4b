"""``costbt ros2 interface list|show``: the ROS 2 interface types costbt can use, and their fields.

Like ``ros2 interface list`` / ``ros2 interface show``, with no ROS installation: the types come
from rosbags' stores and the interface packages costbt finds (costbt_interfaces, ``--interfaces``
folders, ``$COSTBT_INTERFACE_PATH``, a sourced workspace's ``share/``). ``show`` prints each field a
declared ROS leaf can map a port to, by dotted path. Needs the ``[ros2]`` extra.
"""

from __future__ import annotations

import sys
from enum import Enum
from typing import TYPE_CHECKING, Annotated

import typer

from costbt_dsl.cli.common import EXIT_INVALID, InterfacesOption, fail, usage_error

if TYPE_CHECKING:
    from costbt_backends.ros2.interfaces import RosTypes

__all__ = ["interface_app"]


class Distro(str, Enum):
    """The ROS 2 distributions whose standard messages costbt has."""

    humble = "humble"
    jazzy = "jazzy"


DistroOption = Annotated[Distro, typer.Option("--distro", help="Whose standard messages: humble or jazzy.")]

interface_app = typer.Typer(
    name="interface",
    help="List ROS 2 interface types and show their fields (no ROS installation needed).",
    no_args_is_help=True,
    add_completion=False,
    rich_markup_mode=None,
)


def _types(interfaces: list[str] | None, distro: Distro) -> RosTypes:
    """The type store with ``interfaces``' packages; a usage error without the [ros2] extra."""
    try:
        from costbt_backends.ros2.interfaces import load_types
    except ModuleNotFoundError as exc:
        usage_error(f"costbt ros2 needs the [ros2] extra (pip install 'costbt[ros2]'): {exc}")
    from costbt_dsl.diagnostics import DiagnosticError

    try:
        return load_types(distro=distro.value, paths=interfaces or ())
    except DiagnosticError as exc:
        fail(exc.diagnostics)


@interface_app.command("list")
def interface_list(
    package: Annotated[str | None, typer.Argument(help="List this package's interfaces.")] = None,
    interfaces: InterfacesOption = None,
    distro: DistroOption = Distro.humble,
) -> None:
    """List the interface packages found, or one package's actions, services and messages.

    Example:

        costbt ros2 interface list
        costbt ros2 interface list nav2_msgs --interfaces examples/nav2/interfaces
    """
    from costbt_backends.ros2.interface_show import list_interfaces
    from costbt_backends.ros2.interfaces import UnknownInterface
    from costbt_dsl.diagnostics import DiagnosticError

    types = _types(interfaces, distro)
    try:
        sys.stdout.write(list_interfaces(types, package))
    except UnknownInterface as exc:
        print(f"costbt: {exc}", file=sys.stderr)
        raise typer.Exit(EXIT_INVALID) from None
    except DiagnosticError as exc:
        fail(exc.diagnostics)


@interface_app.command("show")
def interface_show(
    name: Annotated[str, typer.Argument(help="pkg/action/A, pkg/srv/S, pkg/msg/M or pkg/Name.")],
    interfaces: InterfacesOption = None,
    distro: DistroOption = Distro.humble,
) -> None:
    """Show an interface's sections and every field by dotted path (what a port maps to), with its type hash.

    Example:

        costbt ros2 interface show geometry_msgs/msg/PoseStamped
        costbt ros2 interface show nav2_msgs/action/NavigateToPose --interfaces examples/nav2/interfaces
    """
    from costbt_backends.ros2.interface_show import describe
    from costbt_backends.ros2.interfaces import UnknownInterface
    from costbt_dsl.diagnostics import DiagnosticError

    types = _types(interfaces, distro)
    try:
        sys.stdout.write(describe(types, name))
    except UnknownInterface as exc:
        print(f"costbt: {exc}", file=sys.stderr)
        raise typer.Exit(EXIT_INVALID) from None
    except DiagnosticError as exc:
        fail(exc.diagnostics)
