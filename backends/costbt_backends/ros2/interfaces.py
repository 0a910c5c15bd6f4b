"""ROS 2 message types without ROS: rosbags' type stores plus costbt's own interface files.

The ``costbt_interfaces`` colcon package (``backends/costbt_interfaces``) is the one definition of
costbt's interfaces: ROS 2 users build it with colcon, and this module reads the very same
``msg/*.msg`` and ``action/*.action`` files at run time (package data of ``costbt_backends.interfaces``,
or the folder named by ``$COSTBT_INTERFACES_DIR``, e.g. ``$(ros2 pkg prefix costbt_interfaces)/share/
costbt_interfaces`` from a ROS workspace).

Each action is expanded into the types rosidl derives from it (``rosidl_parser``'s action
definition): ``<A>_Goal``, ``<A>_Result``, ``<A>_Feedback``, the services ``<A>_SendGoal``
(request: ``goal_id`` UUID and ``goal``; response: ``accepted``, ``stamp``) and ``<A>_GetResult``
(request: ``goal_id``; response: ``status`` int8, ``result``), and the ``<A>_FeedbackMessage``
(``goal_id``, ``feedback``). A service ``S`` is the pair ``S_Request`` / ``S_Response``. The
``action_msgs/srv/CancelGoal`` service, which rosbags' stores lack (they hold messages only), is
defined here from its ROS 2 interface definition.

Problems with the interface files are diagnostics with the codes of :data:`CODES`.
"""

from __future__ import annotations

import os
import re
import sys
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.base import Nodetype, TypesysError
from rosbags.typesys.msg import normalize_msgtype
from rosbags.typesys.store import Typestore

from costbt_dsl.diagnostics import Diagnostic, DiagnosticError, SourceSpan, error

if TYPE_CHECKING:
    if sys.version_info >= (3, 11):
        from importlib.resources.abc import Traversable
    else:
        from importlib.abc import Traversable

__all__ = [
    "CODES",
    "DATA_PACKAGE",
    "DISTROS",
    "ENV_DIR",
    "PACKAGE",
    "RosTypes",
    "dds_type_name",
    "interface_root",
    "load_types",
]

CODES: dict[str, str] = {
    "ROS001": "the costbt_interfaces folder or one of its definition files is missing",
    "ROS002": "an interface definition cannot be parsed",
    "ROS003": "an action definition does not have exactly three sections (goal --- result --- feedback)",
    "ROS004": "an interface definition uses a type that neither the package nor the ROS 2 store defines",
}

#: The ROS package name of costbt's interfaces.
PACKAGE = "costbt_interfaces"
#: The Python package under which the colcon package's files are installed as package data.
DATA_PACKAGE = "costbt_backends.interfaces"
#: Environment variable naming a folder to read the interface files from instead.
ENV_DIR = "COSTBT_INTERFACES_DIR"
#: The interface files, relative to the package root (what CMakeLists.txt generates).
MESSAGE_FILES = ("msg/KeyValue.msg", "msg/HumanIntention.msg")
ACTION_FILES = ("action/ExecuteTask.action", "action/ExecuteTree.action")
#: ROS 2 distributions whose rosbags store supplies the standard messages.
DISTROS: dict[str, Stores] = {"humble": Stores.ROS2_HUMBLE, "jazzy": Stores.ROS2_JAZZY}

_SEPARATOR = re.compile(r"^---\s*$")

#: action_msgs/srv/CancelGoal as ROS 2 defines it (rosbags' stores hold no services).
_CANCEL_GOAL_REQUEST = "action_msgs/msg/GoalInfo goal_info\n"
_CANCEL_GOAL_RESPONSE = """\
int8 ERROR_NONE=0
int8 ERROR_REJECTED=1
int8 ERROR_UNKNOWN_GOAL_ID=2
int8 ERROR_GOAL_TERMINATED=3
int8 return_code
action_msgs/msg/GoalInfo[] goals_canceling
"""


def dds_type_name(ros_type: str) -> str:
    """The DDS type name rmw_cyclonedds gives a ROS type.

    ``std_msgs/msg/Bool`` → ``std_msgs::msg::dds_::Bool_``; a service request
    ``pkg/srv/S_Request`` → ``pkg::srv::dds_::S_Request_`` (rmw_cyclonedds appends ``_Request_`` to
    the service name, the same string); an action's ``pkg/action/A_SendGoal_Request`` →
    ``pkg::action::dds_::A_SendGoal_Request_``.
    """
    *namespace, name = ros_type.split("/")
    return "::".join([*namespace, "dds_", f"{name}_"])


def interface_root() -> Traversable:
    """Where the interface files are: ``$COSTBT_INTERFACES_DIR`` if set, else the package data.

    Raises:
        DiagnosticError: ROS001 when neither exists.
    """
    override = os.environ.get(ENV_DIR)
    if override:
        path = Path(override)
        if not path.is_dir():
            raise DiagnosticError([_missing(f"{ENV_DIR}={override} is not a folder", override)])
        return path
    try:
        return resources.files(DATA_PACKAGE)
    except ModuleNotFoundError:
        raise DiagnosticError(
            [_missing(f"the package data {DATA_PACKAGE} is not installed; set {ENV_DIR}", DATA_PACKAGE)]
        ) from None


def _missing(message: str, where: str) -> Diagnostic:
    return error("ROS001", message, SourceSpan(where, 1, 1))


@dataclass(frozen=True)
class ActionTypes:
    """The ROS type names rosidl derives from one action ``pkg/action/A``."""

    name: str
    goal: str
    result: str
    feedback: str
    send_goal_request: str
    send_goal_response: str
    get_result_request: str
    get_result_response: str
    feedback_message: str

    @classmethod
    def of(cls, name: str) -> ActionTypes:
        """The derived names of action ``name`` (``pkg/action/A``)."""
        return cls(
            name=name,
            goal=f"{name}_Goal",
            result=f"{name}_Result",
            feedback=f"{name}_Feedback",
            send_goal_request=f"{name}_SendGoal_Request",
            send_goal_response=f"{name}_SendGoal_Response",
            get_result_request=f"{name}_GetResult_Request",
            get_result_response=f"{name}_GetResult_Response",
            feedback_message=f"{name}_FeedbackMessage",
        )


#: The cancel service every action has (action_msgs/srv/CancelGoal).
CANCEL_GOAL_REQUEST = "action_msgs/srv/CancelGoal_Request"
CANCEL_GOAL_RESPONSE = "action_msgs/srv/CancelGoal_Response"
#: The status topic's type.
GOAL_STATUS_ARRAY = "action_msgs/msg/GoalStatusArray"


@dataclass(frozen=True)
class RosTypes:
    """A rosbags type store holding the ROS 2 standard messages and costbt's interfaces.

    Attributes:
        store: the rosbags typestore (``serialize_cdr`` / ``deserialize_cdr``, ``types``).
        distro: the ROS 2 distribution of the standard messages (``humble`` or ``jazzy``).
        execute_task: the type names derived from ``costbt_interfaces/action/ExecuteTask``.
    """

    store: Typestore
    distro: str
    execute_task: ActionTypes

    def message(self, ros_type: str, **fields: Any) -> Any:
        """A new message of ``ros_type`` (rosbags dataclass) with ``fields``."""
        return self.store.types[ros_type](**fields)

    def knows(self, ros_type: str) -> bool:
        """Whether ``ros_type`` is defined."""
        return ros_type in self.store.fielddefs


def load_types(root: Traversable | None = None, distro: str = "humble") -> RosTypes:
    """Read costbt's interface files into a type store beside ROS 2 ``distro``'s standard messages.

    Args:
        root: the costbt_interfaces folder; default :func:`interface_root`.
        distro: ``humble`` or ``jazzy`` (their std_msgs, geometry_msgs, action_msgs,
            unique_identifier_msgs and builtin_interfaces are the same for costbt's purposes).

    Raises:
        DiagnosticError: with codes of :data:`CODES`, one per problem.
    """
    base = root if root is not None else interface_root()
    store = get_typestore(DISTROS[distro])
    problems: list[Diagnostic] = []
    definitions: dict[str, tuple[str, str, int]] = {}  # ros type -> (text, file, first line)
    for rel in MESSAGE_FILES:
        text = _read(base, rel, problems)
        if text is not None:
            definitions[f"{PACKAGE}/msg/{Path(rel).stem}"] = (text, _where(base, rel), 1)
    action_names: list[str] = []
    for rel in ACTION_FILES:
        text = _read(base, rel, problems)
        if text is None:
            continue
        name = f"{PACKAGE}/action/{Path(rel).stem}"
        sections = _split_action(text, _where(base, rel), problems)
        if sections is None:
            continue
        action_names.append(name)
        derived = ActionTypes.of(name)
        for suffix, (section, first_line) in zip(("goal", "result", "feedback"), sections, strict=True):
            definitions[getattr(derived, suffix)] = (section, _where(base, rel), first_line)
    if problems:  # a missing file would only cascade into "not defined" errors
        raise DiagnosticError(problems)
    definitions[CANCEL_GOAL_REQUEST] = (_CANCEL_GOAL_REQUEST, "action_msgs/srv/CancelGoal.srv", 1)
    definitions[CANCEL_GOAL_RESPONSE] = (_CANCEL_GOAL_RESPONSE, "action_msgs/srv/CancelGoal.srv", 3)
    for name in action_names:
        derived = ActionTypes.of(name)
        definitions[derived.send_goal_request] = (
            f"unique_identifier_msgs/msg/UUID goal_id\n{derived.goal} goal\n",
            "<rosidl>",
            1,
        )
        definitions[derived.send_goal_response] = ("bool accepted\nbuiltin_interfaces/msg/Time stamp\n", "<rosidl>", 1)
        definitions[derived.get_result_request] = ("unique_identifier_msgs/msg/UUID goal_id\n", "<rosidl>", 1)
        definitions[derived.get_result_response] = (f"int8 status\n{derived.result} result\n", "<rosidl>", 1)
        definitions[derived.feedback_message] = (
            f"unique_identifier_msgs/msg/UUID goal_id\n{derived.feedback} feedback\n",
            "<rosidl>",
            1,
        )
    parsed: dict[str, Any] = {}
    for ros_type, (text, where, first_line) in definitions.items():
        try:
            for name, entry in get_types_from_msg(text, ros_type).items():
                # rosbags' .msg reader files everything outside msg/ and action/ under msg/
                # (action_msgs/srv/CancelGoal_Request → action_msgs/srv/msg/…): keep rosidl's name.
                parsed[ros_type if name == normalize_msgtype(ros_type) else name] = entry
        except TypesysError as exc:
            problems.append(error("ROS002", f"{ros_type}: {exc}", SourceSpan(where, first_line, 1)))
    known = set(store.fielddefs) | set(parsed)
    for ros_type, (text, where, first_line) in definitions.items():
        definition = parsed.get(ros_type)
        if definition is None:
            continue
        for missing in sorted(_referenced(definition) - known):
            line, col = _locate(text, missing)
            problems.append(
                error(
                    "ROS004",
                    f"{ros_type} uses {missing}, which is not defined",
                    SourceSpan(where, first_line + line - 1, col),
                )
            )
    if problems:
        raise DiagnosticError(problems)
    store.register(parsed)
    execute_task = ActionTypes.of(f"{PACKAGE}/action/ExecuteTask")
    return RosTypes(store=store, distro=distro, execute_task=execute_task)


def _where(base: Traversable, rel: str) -> str:
    return str(base / rel) if isinstance(base, Path) else f"{PACKAGE}/{rel}"


def _read(base: Traversable, rel: str, problems: list[Diagnostic]) -> str | None:
    node = base
    for part in rel.split("/"):
        node = node / part
    if not node.is_file():
        problems.append(_missing(f"{rel} is missing from {base}", _where(base, rel)))
        return None
    return node.read_text(encoding="utf-8")


def _split_action(text: str, where: str, problems: list[Diagnostic]) -> list[tuple[str, int]] | None:
    """The goal, result and feedback sections with their first line numbers (rosidl's split)."""
    sections: list[tuple[list[str], int]] = [([], 1)]
    for number, line in enumerate(text.splitlines(), start=1):
        if _SEPARATOR.match(line):
            if len(sections) == 3:
                problems.append(
                    error("ROS003", "a fourth section: an action has goal, result, feedback", _span(where, number))
                )
                return None
            sections.append(([], number + 1))
        else:
            sections[-1][0].append(line)
    if len(sections) != 3:
        problems.append(
            error("ROS003", f"{len(sections)} section(s): an action has goal --- result --- feedback", _span(where, 1))
        )
        return None
    return [("\n".join(lines) + "\n", first) for lines, first in sections]


def _span(where: str, line: int) -> SourceSpan:
    return SourceSpan(where, line, 1)


def _referenced(entry: Any) -> set[str]:
    """The message names a parsed definition's fields refer to."""
    _consts, fields = entry
    out: set[str] = set()
    for _name, desc in fields:
        out |= _names_in(desc)
    return out


def _names_in(desc: Any) -> set[str]:
    kind, detail = desc
    if kind == Nodetype.NAME:
        return {str(detail)}
    if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
        inner, _size = detail
        return _names_in(inner)
    return set()


def _locate(text: str, ros_type: str) -> tuple[int, int]:
    """Line and column (1-based) of the field whose type names ``ros_type`` (by its last component)."""
    short = ros_type.rsplit("/", 1)[-1]
    for number, line in enumerate(text.splitlines(), start=1):
        code = line.split("#", 1)[0]
        tokens = code.split()
        if tokens and tokens[0].split("[", 1)[0].rsplit("/", 1)[-1] == short:
            return number, len(code) - len(code.lstrip()) + 1
    return 1, 1
