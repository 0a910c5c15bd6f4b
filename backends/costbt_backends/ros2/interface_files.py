"""ROS 2 interface packages on disk: where they are, which files they define, and rosidl's derived types.

A package is a folder with ``msg/``, ``srv/`` or ``action/`` sub-folders (a colcon source package, or
``<prefix>/share/<pkg>`` of an installed one). Its name is ``package.xml``'s ``<name>``, else the
folder's name. When the package has a ``CMakeLists.txt`` that calls ``rosidl_generate_interfaces``,
the files listed there are its interfaces (what colcon builds: a listed file that is missing is an
error); otherwise every ``*.msg``, ``*.srv`` and ``*.action`` file of the three sub-folders is.

Each definition file becomes the type texts rosidl derives from it:

- ``msg/M.msg`` → ``pkg/msg/M``;
- ``srv/S.srv`` → ``pkg/srv/S_Request`` and ``pkg/srv/S_Response`` (the two sections), and
  ``pkg/srv/S_Event`` (``service_msgs/msg/ServiceEventInfo info``, at most one request and one
  response), which Jazzy's type hashes describe;
- ``action/A.action`` → ``pkg/action/A_Goal``, ``_Result``, ``_Feedback``, the services
  ``A_SendGoal`` (request: ``goal_id`` UUID and ``goal``; response: ``accepted``, ``stamp``) and
  ``A_GetResult`` (request: ``goal_id``; response: ``status`` int8, ``result``), and
  ``A_FeedbackMessage`` (``goal_id``, ``feedback``), as ``rosidl_parser``'s action definition does.

Problems are diagnostics collected in a list (codes in :data:`costbt_backends.ros2.interfaces.CODES`).
"""

from __future__ import annotations

import os
import re
import sys
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from lxml import etree

from costbt_dsl.diagnostics import Diagnostic, SourceSpan, error

if TYPE_CHECKING:
    if sys.version_info >= (3, 11):
        from importlib.resources.abc import Traversable
    else:
        from importlib.abc import Traversable

__all__ = [
    "AMENT_ENV",
    "PATH_ENV",
    "Definition",
    "InterfaceFile",
    "PackageSource",
    "ament_folders",
    "env_folders",
    "find_packages",
    "package_definitions",
    "scan_package",
    "standard_packages",
]

#: Folders of interface packages costbt reads besides the ones given (os.pathsep-separated).
PATH_ENV = "COSTBT_INTERFACE_PATH"
#: A sourced ROS 2 workspace's install prefixes; each ``<prefix>/share/<pkg>`` may hold interfaces.
AMENT_ENV = "AMENT_PREFIX_PATH"
#: The interface kinds: sub-folder name = file suffix.
KINDS: tuple[str, ...] = ("msg", "srv", "action")

_SEPARATOR = re.compile(r"^---\s*$")
_LISTED = re.compile(r"[\"']?((?:msg|srv|action)/[A-Za-z][A-Za-z0-9_]*\.(?:msg|srv|action))[\"']?")
_GENERATE = re.compile(r"rosidl_generate_interfaces\s*\(([^)]*)\)", re.S)


@dataclass(frozen=True)
class InterfaceFile:
    """One definition file of a package: its kind, its path in the package, its ROS type name."""

    kind: str
    rel: str
    name: str


@dataclass(frozen=True)
class PackageSource:
    """An interface package found on disk (or in costbt's package data)."""

    name: str
    root: Traversable
    files: tuple[InterfaceFile, ...]

    def where(self, rel: str) -> str:
        """How diagnostics name the file ``rel`` of this package."""
        return str(self.root / rel) if isinstance(self.root, Path) else f"{self.name}/{rel}"


@dataclass(frozen=True)
class Definition:
    """The text of one ROS type as rosidl derives it, and where it is written."""

    text: str
    where: str
    first_line: int


@dataclass
class PackageDefinitions:
    """What one package defines: type texts, and which actions and services it has."""

    types: dict[str, Definition] = field(default_factory=dict)
    actions: list[str] = field(default_factory=list)
    services: list[str] = field(default_factory=list)
    messages: list[str] = field(default_factory=list)


def _child(root: Traversable, rel: str) -> Traversable:
    node = root
    for part in rel.split("/"):
        node = node / part
    return node


def package_name(root: Traversable, fallback: str) -> str:
    """``package.xml``'s ``<name>``, else ``fallback``."""
    manifest = root / "package.xml"
    if manifest.is_file():
        try:
            name = etree.fromstring(manifest.read_bytes()).findtext("name")
        except etree.XMLSyntaxError:
            name = None
        if name and name.strip():
            return name.strip()
    return fallback


def listed_files(root: Traversable) -> list[str] | None:
    """The interface files ``CMakeLists.txt`` hands to ``rosidl_generate_interfaces``, or None."""
    cmake = root / "CMakeLists.txt"
    if not cmake.is_file():
        return None
    match = _GENERATE.search(cmake.read_bytes().decode("utf-8", errors="replace"))
    if match is None:
        return None
    return [m.group(1) for m in _LISTED.finditer(match.group(1))]


def _is_package(root: Traversable) -> bool:
    return any((root / kind).is_dir() for kind in KINDS)


def scan_package(root: Traversable, fallback_name: str, problems: list[Diagnostic]) -> PackageSource:
    """The package at ``root``: its name and definition files (see the module docstring)."""
    name = package_name(root, fallback_name)
    listed = listed_files(root)
    files: list[InterfaceFile] = []
    if listed is not None:
        for rel in listed:
            kind = rel.split("/", 1)[0]
            if not _child(root, rel).is_file():
                where = str(root / rel) if isinstance(root, Path) else f"{name}/{rel}"
                problems.append(error("ROS001", f"{rel} is missing from {root}", SourceSpan(where, 1, 1)))
                continue
            files.append(InterfaceFile(kind, rel, f"{name}/{kind}/{Path(rel).stem}"))
    else:
        for kind in KINDS:
            folder = root / kind
            if not folder.is_dir():
                continue
            for entry in sorted(folder.iterdir(), key=lambda e: e.name):
                if entry.is_file() and entry.name.endswith(f".{kind}"):
                    stem = entry.name[: -len(kind) - 1]
                    files.append(InterfaceFile(kind, f"{kind}/{entry.name}", f"{name}/{kind}/{stem}"))
    return PackageSource(name, root, tuple(files))


#: costbt's copies of standard ROS 2 interface packages that rosbags' stores lack (services: std_srvs).
STANDARD_PACKAGE = "costbt_backends.ros2.standard"


def standard_packages(problems: list[Diagnostic]) -> dict[str, PackageSource]:
    """The standard packages shipped with costbt (:data:`STANDARD_PACKAGE`): std_srvs' Empty, Trigger, SetBool."""
    from importlib import resources

    root = resources.files(STANDARD_PACKAGE)
    found: dict[str, PackageSource] = {}
    for child in sorted(root.iterdir(), key=lambda c: c.name):
        if child.is_dir() and _is_package(child):
            package = scan_package(child, child.name, problems)
            found[package.name] = package
    return found


def env_folders() -> list[Path]:
    """The folders of ``$COSTBT_INTERFACE_PATH``."""
    raw = os.environ.get(PATH_ENV, "")
    return [Path(p) for p in raw.split(os.pathsep) if p.strip()]


def ament_folders() -> list[Path]:
    """``<prefix>/share`` of each ``$AMENT_PREFIX_PATH`` prefix that has one (a sourced ROS workspace)."""
    raw = os.environ.get(AMENT_ENV, "")
    out = []
    for prefix in raw.split(os.pathsep):
        if prefix.strip() and (Path(prefix) / "share").is_dir():
            out.append(Path(prefix) / "share")
    return out


def find_packages(
    folders: Iterable[Path], problems: list[Diagnostic], *, missing_ok: bool = False
) -> dict[str, PackageSource]:
    """Every interface package in ``folders`` (each a package or a folder of packages), first one of a name wins.

    A folder that does not exist is ROS001 unless ``missing_ok`` (ament prefixes come and go).
    """
    found: dict[str, PackageSource] = {}
    for folder in folders:
        if not folder.is_dir():
            if not missing_ok:
                problems.append(
                    error("ROS001", f"the interface folder {folder} does not exist", SourceSpan(str(folder), 1, 1))
                )
            continue
        candidates = [folder] if _is_package(folder) else sorted(p for p in folder.iterdir() if p.is_dir())
        for root in candidates:
            if not _is_package(root):
                continue
            package = scan_package(root, root.name, problems)
            found.setdefault(package.name, package)
    return found


def split_sections(
    text: str, expected: int, where: str, kind: str, problems: list[Diagnostic]
) -> list[tuple[str, int]]:
    """The ``---``-separated sections of a ``.srv`` (2) or ``.action`` (3), each with its first line number.

    A wrong number of sections is ROS003 (actions) or ROS005 (services); the result is then empty.
    """
    sections: list[tuple[list[str], int]] = [([], 1)]
    for number, line in enumerate(text.splitlines(), start=1):
        if _SEPARATOR.match(line):
            if len(sections) == expected:
                extra = "a fourth section: an action has goal, result, feedback" if kind == "action" else ""
                problems.append(_sections(kind, extra or f"a third section: {_SHAPE[kind]}", where, number))
                return []
            sections.append(([], number + 1))
        else:
            sections[-1][0].append(line)
    if len(sections) != expected:
        problems.append(_sections(kind, f"{len(sections)} section(s): {_SHAPE[kind]}", where, 1))
        return []
    return [("\n".join(lines) + "\n", first) for lines, first in sections]


_SHAPE = {"action": "an action has goal --- result --- feedback", "srv": "a service has request --- response"}


def _sections(kind: str, message: str, where: str, line: int) -> Diagnostic:
    return error("ROS003" if kind == "action" else "ROS005", message, SourceSpan(where, line, 1))


def service_definitions(name: str, request: Definition, response: Definition, out: dict[str, Definition]) -> None:
    """The request, response and event types of service ``name`` (``pkg/srv/S`` or an action's service)."""
    out[f"{name}_Request"] = request
    out[f"{name}_Response"] = response
    out[f"{name}_Event"] = Definition(
        f"service_msgs/msg/ServiceEventInfo info\n{name}_Request[<=1] request\n{name}_Response[<=1] response\n",
        "<rosidl>",
        1,
    )


def action_definitions(name: str, sections: list[tuple[str, int]], where: str, out: dict[str, Definition]) -> None:
    """The eight types rosidl derives from action ``name``'s goal, result and feedback sections."""
    for suffix, (text, first) in zip(("_Goal", "_Result", "_Feedback"), sections, strict=True):
        out[f"{name}{suffix}"] = Definition(text, where, first)
    uuid = "unique_identifier_msgs/msg/UUID goal_id\n"
    service_definitions(
        f"{name}_SendGoal",
        Definition(f"{uuid}{name}_Goal goal\n", "<rosidl>", 1),
        Definition("bool accepted\nbuiltin_interfaces/msg/Time stamp\n", "<rosidl>", 1),
        out,
    )
    service_definitions(
        f"{name}_GetResult",
        Definition(uuid, "<rosidl>", 1),
        Definition(f"int8 status\n{name}_Result result\n", "<rosidl>", 1),
        out,
    )
    out[f"{name}_FeedbackMessage"] = Definition(f"{uuid}{name}_Feedback feedback\n", "<rosidl>", 1)


def package_definitions(package: PackageSource, problems: list[Diagnostic]) -> PackageDefinitions:
    """The type texts of every file of ``package`` (see the module docstring)."""
    out = PackageDefinitions()
    for item in package.files:
        where = package.where(item.rel)
        text = _child(package.root, item.rel).read_text(encoding="utf-8")
        if item.kind == "msg":
            out.types[item.name] = Definition(text, where, 1)
            out.messages.append(item.name)
        elif item.kind == "srv":
            parts = split_sections(text, 2, where, "srv", problems)
            if parts:
                (req, req_line), (res, res_line) = parts
                service_definitions(
                    item.name, Definition(req, where, req_line), Definition(res, where, res_line), out.types
                )
                out.services.append(item.name)
        else:
            parts = split_sections(text, 3, where, "action", problems)
            if parts:
                action_definitions(item.name, parts, where, out.types)
                out.actions.append(item.name)
    return out
