# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Conversions between messages and the core's plain tuples, at the node boundary.

States are (q1, q2, dq1, dq2) in rad and rad/s; times are integer nanoseconds.

The nodes of the control loop publish serialized bytes (rip_msgs.cdr.pack_*) and take them
from raw subscriptions: joint_state_from_cdr, reference_from_cdr and float_from_cdr read the
fixed layout of the graph's own messages in place and every other message of the type
(another joint order, other lengths, a frame_id, big-endian) with the general reader of
rip_msgs.cdr, to the same tuples as the message-object conversions below.
"""

from __future__ import annotations

from builtin_interfaces.msg import Duration, Time
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, String
from trajectory_msgs.msg import JointTrajectoryPoint

from rip_msgs import cdr
from rip_msgs.errors import ConversionError   # the package root; raised below
from rip_msgs.names import ARM_JOINT, JOINT_NAMES, PENDULUM_JOINT


def time_to_ns(stamp: Time) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def ns_to_time(ns: int) -> Time:
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def make_joint_state(stamp_ns: int, state, applied_torque: float) -> JointState:
    """Return a JointState for (q1, q2, dq1, dq2) with effort [applied arm torque, 0]."""
    msg = JointState()
    msg.header.stamp = ns_to_time(stamp_ns)
    msg.name = list(JOINT_NAMES)
    msg.position = [float(state[0]), float(state[1])]
    msg.velocity = [float(state[2]), float(state[3])]
    msg.effort = [float(applied_torque), 0.0]
    return msg


def joint_state_to_tuple(msg: JointState) -> tuple[int, tuple[float, float, float, float], float]:
    """(stamp_ns, (q1, q2, dq1, dq2), applied arm torque) by joint name, any order."""
    return joint_fields_to_tuple(time_to_ns(msg.header.stamp), msg.name, msg.position,
                                 msg.velocity, msg.effort)


def joint_fields_to_tuple(stamp_ns: int, name, position, velocity, effort
                          ) -> tuple[int, tuple[float, float, float, float], float]:
    """joint_state_to_tuple of a JointState's fields (also read without rclpy: rip_msgs.cdr)."""
    name = list(name)
    try:
        ia, ip = name.index(ARM_JOINT), name.index(PENDULUM_JOINT)
    except ValueError:
        raise ConversionError(f'joint_states must name {ARM_JOINT} and {PENDULUM_JOINT}, '
                              f'got {name}') from None
    if len(position) != len(name) or len(velocity) != len(name):
        raise ConversionError('joint_states needs one position and one velocity per name')
    applied = effort[ia] if len(effort) == len(name) else 0.0
    return stamp_ns, (position[ia], position[ip], velocity[ia], velocity[ip]), applied


def make_reference(time_s: float, position: float, velocity: float,
                   acceleration: float) -> JointTrajectoryPoint:
    """Arm reference point: q_d, q_d', q_d'' at `time_s` (time_from_start)."""
    msg = JointTrajectoryPoint()
    msg.positions = [float(position)]
    msg.velocities = [float(velocity)]
    msg.accelerations = [float(acceleration)]
    ns = int(round(time_s * 1e9))
    msg.time_from_start = Duration(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)
    return msg


def reference_to_tuple(msg: JointTrajectoryPoint) -> tuple[float, float, float]:
    """(q_d, q_d', q_d''); a missing derivative counts as zero."""
    return reference_fields_to_tuple(msg.positions, msg.velocities, msg.accelerations)


def reference_fields_to_tuple(positions, velocities, accelerations) -> tuple[float, float, float]:
    """reference_to_tuple of a JointTrajectoryPoint's fields."""
    if not len(positions):
        raise ConversionError('reference needs a position')
    v = velocities[0] if len(velocities) else 0.0
    a = accelerations[0] if len(accelerations) else 0.0
    return positions[0], v, a


def reference_time_ns(msg: JointTrajectoryPoint) -> int:
    """Return the time a reference point is for (its time_from_start) [ns]."""
    return msg.time_from_start.sec * 1_000_000_000 + msg.time_from_start.nanosec


def make_clock(ns: int) -> Clock:
    """/clock message for simulated time `ns` [ns]."""
    return Clock(clock=ns_to_time(ns))


def make_float(value: float) -> Float64:
    return Float64(data=float(value))


def make_string(text: str) -> String:
    return String(data=text)


def joint_state_from_cdr(raw: bytes) -> tuple[int, tuple[float, float, float, float], float]:
    """joint_state_to_tuple of a serialized JointState."""
    values = cdr.JOINT_STATE.unpack(raw)
    if values is None:
        return joint_fields_to_tuple(*cdr.joint_state(raw))
    sec, nanosec, q1, q2, dq1, dq2, applied, _ = values
    return sec * 1_000_000_000 + nanosec, (q1, q2, dq1, dq2), applied


def reference_from_cdr(raw: bytes) -> tuple[int, tuple[float, float, float]]:
    """(reference_time_ns, reference_to_tuple) of a serialized JointTrajectoryPoint."""
    values = cdr.REFERENCE.unpack(raw)
    if values is None:
        positions, velocities, accelerations, time_ns = cdr.reference_point(raw)
        return time_ns, reference_fields_to_tuple(positions, velocities, accelerations)
    position, velocity, acceleration, sec, nanosec = values
    return sec * 1_000_000_000 + nanosec, (position, velocity, acceleration)


def float_from_cdr(raw: bytes) -> float:
    """Return the data of a serialized Float64."""
    values = cdr.FLOAT64.unpack(raw)
    return cdr.float64(raw) if values is None else values[0]
