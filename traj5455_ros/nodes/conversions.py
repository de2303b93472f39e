"""Messages ↔ the runtime's plain data, and parameter specs ↔ ROS parameter declarations.

Shared by the nodes, both ways: the planner reads requests and writes outcomes,
``send_via_points`` writes requests and reads outcomes. The only knowledge of message
fields outside the node classes (the gantry's own messages are ``gantry_conversions``).
Clock times: the runtime counts seconds from an epoch (the node's start), which keeps
float precision at the nanosecond level that seconds since 1970 would lose.
"""

from __future__ import annotations

from typing import Iterable, Sequence

from builtin_interfaces.msg import Duration, Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import InvalidParameterValueException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from ..common.parameter_schema import ParameterSpec
from ..runtime.outcome import Level, OutcomeEvent
from ..runtime.request import PointData, RequestData
from ..runtime.stream import Setpoints

NANOSECONDS = 1_000_000_000

# Requests (~/via_points) are events, not states: a burst must arrive whole. Reliable, and
# deep enough on both ends for this many requests published before the planner's executor
# gets to them (a writer's KEEP_LAST history drops its oldest unacknowledged sample too).
REQUEST_QUEUE_DEPTH = 100
REQUEST_QOS = QoSProfile(depth=REQUEST_QUEUE_DEPTH, history=HistoryPolicy.KEEP_LAST,
                         reliability=ReliabilityPolicy.RELIABLE)

_LEVELS = {Level.OK: DiagnosticStatus.OK, Level.WARN: DiagnosticStatus.WARN,
           Level.ERROR: DiagnosticStatus.ERROR}

_TYPES = {"string": Parameter.Type.STRING, "string[]": Parameter.Type.STRING_ARRAY,
          "double": Parameter.Type.DOUBLE, "double[]": Parameter.Type.DOUBLE_ARRAY,
          "integer": Parameter.Type.INTEGER}


class ClockEpoch:
    """Converts ROS clock nanoseconds to runtime seconds from ``epoch_ns`` and back."""

    def __init__(self, epoch_ns: int):
        self.epoch_ns = epoch_ns

    def seconds(self, nanoseconds: int) -> float:
        return (nanoseconds - self.epoch_ns) / NANOSECONDS

    def nanoseconds(self, seconds: float) -> int:
        return self.epoch_ns + round(seconds * NANOSECONDS)

    def time_msg(self, seconds: float) -> Time:
        sec, nanosec = divmod(self.nanoseconds(seconds), NANOSECONDS)
        return Time(sec=sec, nanosec=nanosec)


def duration_msg(seconds: float) -> Duration:
    sec, nanosec = divmod(round(seconds * NANOSECONDS), NANOSECONDS)
    return Duration(sec=sec, nanosec=nanosec)


def duration_seconds(duration: Duration) -> float:
    return duration.sec + duration.nanosec / NANOSECONDS


def request_data(message: JointTrajectory) -> RequestData:
    """A via-point request from a JointTrajectory (validated later, by the runtime)."""
    return RequestData(
        tuple(message.joint_names),
        tuple(PointData(tuple(point.positions), tuple(point.velocities),
                        tuple(point.accelerations), duration_seconds(point.time_from_start))
              for point in message.points))


def request_message(data: RequestData) -> JointTrajectory:
    """The JointTrajectory that ``request_data`` reads back as ``data``."""
    message = JointTrajectory()
    message.joint_names = list(data.joint_names)
    message.points = [
        JointTrajectoryPoint(positions=[float(v) for v in point.positions],
                             velocities=[float(v) for v in point.velocities],
                             accelerations=[float(v) for v in point.accelerations],
                             time_from_start=duration_msg(point.time_from_start))
        for point in data.points]
    return message


def joint_trajectory(setpoints: Setpoints, clock: ClockEpoch) -> JointTrajectory:
    """The stream or plan message: header.stamp = setpoints.stamp, one point per sample."""
    message = JointTrajectory()
    message.header.stamp = clock.time_msg(setpoints.stamp)
    message.joint_names = list(setpoints.joint_names)
    message.points = [
        JointTrajectoryPoint(positions=positions.tolist(), velocities=velocities.tolist(),
                             accelerations=accelerations.tolist(),
                             time_from_start=duration_msg(offset))
        for offset, positions, velocities, accelerations in zip(
            setpoints.time_from_start, setpoints.positions, setpoints.velocities,
            setpoints.accelerations)]
    return message


def joint_state_values(message: JointState, clock: ClockEpoch
                       ) -> tuple[list[str], list[float], float | None]:
    """Names, positions, and the stamp in runtime seconds (None when unset: zero)."""
    stamp = message.header.stamp
    nanoseconds = stamp.sec * NANOSECONDS + stamp.nanosec
    return (list(message.name), list(message.position),
            clock.seconds(nanoseconds) if nanoseconds else None)


def diagnostic_status(level: Level, name: str, message: str,
                      values: dict[str, str]) -> DiagnosticStatus:
    return DiagnosticStatus(level=_LEVELS[level], name=name, message=message,
                            values=[KeyValue(key=key, value=value)
                                    for key, value in values.items()])


def outcome_status(event: OutcomeEvent, name: str) -> DiagnosticStatus:
    """~/outcome: the outcome word in ``message``; the reason and details as key/values."""
    values = dict(event.values)
    if event.reason:
        values["reason"] = event.reason
    return diagnostic_status(event.level, name, event.outcome.value, values)


def outcome_fields(status: DiagnosticStatus) -> tuple[str, dict[str, str]]:
    """The outcome word and the key/values of a planner's ~/outcome message."""
    return status.message, {pair.key: pair.value for pair in status.values}


def diagnostic_array(statuses: Iterable[DiagnosticStatus], stamp: Time) -> DiagnosticArray:
    message = DiagnosticArray(status=list(statuses))
    message.header.stamp = stamp
    return message


def parameter_descriptor(spec: ParameterSpec, writable: bool = False) -> ParameterDescriptor:
    """The spec's descriptor; ``writable`` drops its read-only flag (to set it once)."""
    descriptor = ParameterDescriptor(description=spec.description,
                                     additional_constraints=spec.constraints,
                                     read_only=spec.read_only and not writable)
    if spec.kind == "double" and spec.minimum is not None:
        descriptor.floating_point_range = [FloatingPointRange(
            from_value=float(spec.minimum), to_value=float(spec.maximum), step=0.0)]
    if spec.kind == "integer" and spec.minimum is not None:
        descriptor.integer_range = [IntegerRange(
            from_value=int(spec.minimum), to_value=int(spec.maximum), step=1)]
    return descriptor


def declare_parameters(node: Node, specs: Sequence[ParameterSpec]) -> dict[str, object]:
    """Declare ``specs`` on ``node``; returns their values (overrides, else defaults).

    Every parameter ends up set, so that the get_parameters service answers for all of
    them: rclpy's refuses a whole request if one parameter in it is unset, and
    ``ros2 param dump`` then prints ``{}`` for the node. An empty default cannot be
    declared as a value (rclpy infers the type from it: an empty list would become a
    byte array), so such a parameter is declared by type and writable, set to [] unless
    an override gave it a value, and only then made read-only where the spec says so
    (call this before the node spins: nobody else can set the parameter meanwhile).
    InvalidParameterValueException if a set-parameters callback refuses the [].
    """
    empty = {spec.name for spec in specs if spec.default == []}
    declared = node.declare_parameters("", [
        (spec.name, _TYPES[spec.kind], parameter_descriptor(spec, writable=True))
        if spec.name in empty else (spec.name, spec.default, parameter_descriptor(spec))
        for spec in specs])
    unset = [Parameter(spec.name, _TYPES[spec.kind], [])
             for spec, parameter in zip(specs, declared)
             if parameter.type_ == Parameter.Type.NOT_SET]
    for parameter, result in zip(unset, node.set_parameters(unset)):
        if not result.successful:
            raise InvalidParameterValueException(parameter.name, [], result.reason)
    for spec in specs:
        if spec.name in empty and spec.read_only:
            descriptor = parameter_descriptor(spec)
            descriptor.type = _TYPES[spec.kind].value   # set_descriptor refuses NOT_SET
            node.set_descriptor(spec.name, descriptor)
    return {spec.name: node.get_parameter(spec.name).value for spec in specs}


def parameter_values(parameters: Iterable[Parameter]) -> dict[str, object]:
    return {parameter.name: parameter.value for parameter in parameters}
