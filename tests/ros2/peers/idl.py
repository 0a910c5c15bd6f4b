"""The ROS 2 types the peers speak, written by hand as Cyclone IDL structs from the interface definitions.

Nothing here comes from costbt: each struct is what the ``.msg``/``.srv``/``.action`` file says
(rosidl's field order and types), named as rmw_cyclonedds names DDS types
(``pkg::msg::dds_::Name_``; a service's ``Name_Request_`` / ``Name_Response_``; an action's derived
``Name_SendGoal_Request_`` …). A service request or reply starts with rmw_cyclonedds' 16-byte
request header laid out as two *flat* members, ``client_guid`` (uint64) and ``sequence`` (int64), the
way a hand-written participant or another vendor's bridge writes it (rmw_cyclonedds itself announces
no structure at all). No ``from __future__ import annotations`` here: the binding reads the
annotations as objects.
"""

from dataclasses import dataclass, field

from cyclonedds.idl import IdlStruct
from cyclonedds.idl import types as idl_types
from cyclonedds.idl.annotations import appendable
from cyclonedds.idl.types import array, bounded_str, float32, int8, int32, int64, uint8, uint32, uint64

# --- builtin_interfaces, unique_identifier_msgs, std_msgs


@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    """builtin_interfaces/msg/Time: int32 sec, uint32 nanosec."""

    sec: int32 = 0
    nanosec: uint32 = 0


@dataclass
class UUID(IdlStruct, typename="unique_identifier_msgs::msg::dds_::UUID_"):
    """unique_identifier_msgs/msg/UUID: uint8[16] uuid."""

    uuid: array[uint8, 16] = field(default_factory=lambda: [0] * 16)


@dataclass
class String(IdlStruct, typename="std_msgs::msg::dds_::String_"):
    """std_msgs/msg/String: string data."""

    data: str = ""


@dataclass
class RenamedString(IdlStruct, typename="std_msgs::msg::dds_::String_"):
    """std_msgs/msg/String as a peer may spell it: same layout, another member name (``text``)."""

    text: str = ""


@appendable
@dataclass
class AppendableString(IdlStruct, typename="std_msgs::msg::dds_::String_"):
    """std_msgs/msg/String marked appendable (the XTypes default some IDL compilers apply); XCDR1 bytes are the same."""

    data: str = ""


@dataclass
class BoundedString(IdlStruct, typename="std_msgs::msg::dds_::String_"):
    """std_msgs/msg/String with a bound on the string (``string<64>``): the same bytes."""

    data: bounded_str[64] = ""


@dataclass
class NotAString(IdlStruct, typename="std_msgs::msg::dds_::String_"):
    """A std_msgs::msg::dds_::String_ whose bytes do not follow the definition: a length, then nothing."""

    length: uint32 = 0


@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    """std_msgs/msg/Header: Time stamp, string frame_id."""

    stamp: Time = field(default_factory=Time)
    frame_id: str = ""


# --- sensor_msgs/msg/BatteryState (every field, in order)


@dataclass
class BatteryState(IdlStruct, typename="sensor_msgs::msg::dds_::BatteryState_"):
    """sensor_msgs/msg/BatteryState."""

    header: Header = field(default_factory=Header)
    voltage: float32 = 0.0
    temperature: float32 = 0.0
    current: float32 = 0.0
    charge: float32 = 0.0
    capacity: float32 = 0.0
    design_capacity: float32 = 0.0
    percentage: float32 = 0.0
    power_supply_status: uint8 = 0
    power_supply_health: uint8 = 0
    power_supply_technology: uint8 = 0
    present: bool = False
    cell_voltage: idl_types.sequence[float32] = field(default_factory=list)
    cell_temperature: idl_types.sequence[float32] = field(default_factory=list)
    location: str = ""
    serial_number: str = ""


# --- std_srvs/srv/Trigger (request: nothing; response: bool success, string message)


@dataclass
class TriggerRequest(IdlStruct, typename="std_srvs::srv::dds_::Trigger_Request_"):
    """The request sample: the header, then rosidl's placeholder member of an empty request."""

    client_guid: uint64 = 0
    sequence: int64 = 0
    structure_needs_at_least_one_member: uint8 = 0


@dataclass
class TriggerResponse(IdlStruct, typename="std_srvs::srv::dds_::Trigger_Response_"):
    """The reply sample: the header echoed, then the response."""

    client_guid: uint64 = 0
    sequence: int64 = 0
    success: bool = False
    message: str = ""


# --- costbt_interfaces/action/ExecuteTask and what rosidl derives from it


@dataclass
class KeyValue(IdlStruct, typename="costbt_interfaces::msg::dds_::KeyValue_"):
    """costbt_interfaces/msg/KeyValue: string key, string value."""

    key: str = ""
    value: str = ""


@dataclass
class ExecuteTaskGoal(IdlStruct, typename="costbt_interfaces::action::dds_::ExecuteTask_Goal_"):
    """The goal: task_id, action_type, parameters."""

    task_id: str = ""
    action_type: str = ""
    parameters: idl_types.sequence[KeyValue] = field(default_factory=list)


@dataclass
class ExecuteTaskResult(IdlStruct, typename="costbt_interfaces::action::dds_::ExecuteTask_Result_"):
    """The result: success, message."""

    success: bool = False
    message: str = ""


@dataclass
class ExecuteTaskFeedback(IdlStruct, typename="costbt_interfaces::action::dds_::ExecuteTask_Feedback_"):
    """The feedback: progress, phase."""

    progress: float32 = 0.0
    phase: str = ""


@dataclass
class SendGoalRequest(IdlStruct, typename="costbt_interfaces::action::dds_::ExecuteTask_SendGoal_Request_"):
    """send_goal request: header, goal_id, goal."""

    client_guid: uint64 = 0
    sequence: int64 = 0
    goal_id: UUID = field(default_factory=UUID)
    goal: ExecuteTaskGoal = field(default_factory=ExecuteTaskGoal)


@dataclass
class SendGoalResponse(IdlStruct, typename="costbt_interfaces::action::dds_::ExecuteTask_SendGoal_Response_"):
    """send_goal reply: header, accepted, stamp."""

    client_guid: uint64 = 0
    sequence: int64 = 0
    accepted: bool = False
    stamp: Time = field(default_factory=Time)


@dataclass
class GetResultRequest(IdlStruct, typename="costbt_interfaces::action::dds_::ExecuteTask_GetResult_Request_"):
    """get_result request: header, goal_id."""

    client_guid: uint64 = 0
    sequence: int64 = 0
    goal_id: UUID = field(default_factory=UUID)


@dataclass
class GetResultResponse(IdlStruct, typename="costbt_interfaces::action::dds_::ExecuteTask_GetResult_Response_"):
    """get_result reply: header, status (a GoalStatus code), result."""

    client_guid: uint64 = 0
    sequence: int64 = 0
    status: int8 = 0
    result: ExecuteTaskResult = field(default_factory=ExecuteTaskResult)


@dataclass
class FeedbackMessage(IdlStruct, typename="costbt_interfaces::action::dds_::ExecuteTask_FeedbackMessage_"):
    """The feedback topic's sample: goal_id, feedback."""

    goal_id: UUID = field(default_factory=UUID)
    feedback: ExecuteTaskFeedback = field(default_factory=ExecuteTaskFeedback)


# --- action_msgs


@dataclass
class GoalInfo(IdlStruct, typename="action_msgs::msg::dds_::GoalInfo_"):
    """action_msgs/msg/GoalInfo: goal_id, stamp."""

    goal_id: UUID = field(default_factory=UUID)
    stamp: Time = field(default_factory=Time)


@dataclass
class GoalStatus(IdlStruct, typename="action_msgs::msg::dds_::GoalStatus_"):
    """action_msgs/msg/GoalStatus: goal_info, status."""

    goal_info: GoalInfo = field(default_factory=GoalInfo)
    status: int8 = 0


@dataclass
class GoalStatusArray(IdlStruct, typename="action_msgs::msg::dds_::GoalStatusArray_"):
    """action_msgs/msg/GoalStatusArray: status_list."""

    status_list: idl_types.sequence[GoalStatus] = field(default_factory=list)


@dataclass
class CancelGoalRequest(IdlStruct, typename="action_msgs::srv::dds_::CancelGoal_Request_"):
    """cancel_goal request: header, goal_info (zero id: all goals; zero stamp: no time limit)."""

    client_guid: uint64 = 0
    sequence: int64 = 0
    goal_info: GoalInfo = field(default_factory=GoalInfo)


@dataclass
class CancelGoalResponse(IdlStruct, typename="action_msgs::srv::dds_::CancelGoal_Response_"):
    """cancel_goal reply: header, return_code, goals_canceling."""

    client_guid: uint64 = 0
    sequence: int64 = 0
    return_code: int8 = 0
    goals_canceling: idl_types.sequence[GoalInfo] = field(default_factory=list)


#: action_msgs/msg/GoalStatus codes.
STATUS_UNKNOWN, STATUS_ACCEPTED, STATUS_EXECUTING, STATUS_CANCELING = 0, 1, 2, 3
STATUS_SUCCEEDED, STATUS_CANCELED, STATUS_ABORTED = 4, 5, 6
#: action_msgs/srv/CancelGoal return codes.
CANCEL_NONE, CANCEL_REJECTED, CANCEL_UNKNOWN_GOAL, CANCEL_TERMINATED = 0, 1, 2, 3


# --- example_interfaces/action/Fibonacci and what rosidl derives from it


@dataclass
class FibonacciGoal(IdlStruct, typename="example_interfaces::action::dds_::Fibonacci_Goal_"):
    """The goal: int32 order."""

    order: int32 = 0


@dataclass
class FibonacciResult(IdlStruct, typename="example_interfaces::action::dds_::Fibonacci_Result_"):
    """The result: int32[] sequence."""

    sequence: idl_types.sequence[int32] = field(default_factory=list)


@dataclass
class FibonacciFeedback(IdlStruct, typename="example_interfaces::action::dds_::Fibonacci_Feedback_"):
    """The feedback: int32[] sequence (the numbers so far)."""

    sequence: idl_types.sequence[int32] = field(default_factory=list)


@dataclass
class FibonacciSendGoalRequest(IdlStruct, typename="example_interfaces::action::dds_::Fibonacci_SendGoal_Request_"):
    """send_goal request: header, goal_id, goal."""

    client_guid: uint64 = 0
    sequence: int64 = 0
    goal_id: UUID = field(default_factory=UUID)
    goal: FibonacciGoal = field(default_factory=FibonacciGoal)


@dataclass
class FibonacciSendGoalResponse(IdlStruct, typename="example_interfaces::action::dds_::Fibonacci_SendGoal_Response_"):
    """send_goal reply: header, accepted, stamp."""

    client_guid: uint64 = 0
    sequence: int64 = 0
    accepted: bool = False
    stamp: Time = field(default_factory=Time)


@dataclass
class FibonacciGetResultRequest(IdlStruct, typename="example_interfaces::action::dds_::Fibonacci_GetResult_Request_"):
    """get_result request: header, goal_id."""

    client_guid: uint64 = 0
    sequence: int64 = 0
    goal_id: UUID = field(default_factory=UUID)


@dataclass
class FibonacciGetResultResponse(IdlStruct, typename="example_interfaces::action::dds_::Fibonacci_GetResult_Response_"):
    """get_result reply: header, status, result."""

    client_guid: uint64 = 0
    sequence: int64 = 0
    status: int8 = 0
    result: FibonacciResult = field(default_factory=FibonacciResult)


@dataclass
class FibonacciFeedbackMessage(IdlStruct, typename="example_interfaces::action::dds_::Fibonacci_FeedbackMessage_"):
    """The feedback topic's sample: goal_id, feedback."""

    goal_id: UUID = field(default_factory=UUID)
    feedback: FibonacciFeedback = field(default_factory=FibonacciFeedback)


@dataclass
class OtherText(IdlStruct, typename="other_msgs::msg::dds_::Text_"):
    """A structure equal to std_msgs/msg/String's under another type name (not a String to ROS 2)."""

    data: str = ""
