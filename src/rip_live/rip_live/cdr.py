"""
The fields the live view sends on, read from serialized (CDR) messages without rclpy.

rclpy's take of a message deserializes all of it into Python objects: measured here, about
40 us for a JointState and 10 us for a Float64, for every topic at every display tick. The
view takes the serialized bytes instead (take_message raw) and reads the numbers it needs
with struct, about 1-3 us each.

The layout is OMG CDR (XCDR1) as rmw_fastrtps writes it: a 4-byte encapsulation header
(byte 1 is 1 for little-endian, 0 for big-endian), then every primitive aligned to its own
size counted from the end of that header; a string is a uint32 length (NUL included) and its
bytes, a sequence a uint32 count and its elements. Bytes that do not fit raise CdrError.
No rclpy here: pure core.
"""

from __future__ import annotations

import struct

from rip_live.errors import CdrError

_U32 = {'<': struct.Struct('<I'), '>': struct.Struct('>I')}
_I32 = {'<': struct.Struct('<i'), '>': struct.Struct('>i')}
_F64 = {'<': struct.Struct('<d'), '>': struct.Struct('>d')}
HEADER = 4


class Reader:
    """Sequential reads from one serialized message."""

    __slots__ = ('buf', 'pos', 'order')

    def __init__(self, raw: bytes) -> None:
        if len(raw) < HEADER or raw[0] != 0 or raw[1] not in (0, 1):
            raise CdrError(f'not a CDR message (header {bytes(raw[:HEADER]).hex() or "empty"})')
        self.buf = raw
        self.pos = HEADER
        self.order = '<' if raw[1] == 1 else '>'

    def _read(self, packer: struct.Struct):
        self.pos += -(self.pos - HEADER) % packer.size
        try:
            (value,) = packer.unpack_from(self.buf, self.pos)
        except struct.error:
            raise CdrError(f'message ends at byte {len(self.buf)}, before its fields') from None
        self.pos += packer.size
        return value

    def u32(self) -> int:
        return self._read(_U32[self.order])

    def i32(self) -> int:
        return self._read(_I32[self.order])

    def f64(self) -> float:
        return self._read(_F64[self.order])

    def string(self) -> str:
        n = self.u32()
        if n == 0 or self.pos + n > len(self.buf):
            raise CdrError(f'string of {n} bytes does not fit the message')
        text = bytes(self.buf[self.pos:self.pos + n - 1]).decode('utf-8', 'replace')
        self.pos += n
        return text

    def strings(self) -> list[str]:
        return [self.string() for _ in range(self.u32())]

    def f64s(self) -> tuple[float, ...]:
        n = self.u32()
        if n == 0:
            return ()
        self.pos += -(self.pos - HEADER) % 8
        if self.pos + 8 * n > len(self.buf):
            raise CdrError(f'sequence of {n} doubles does not fit the message')
        values = struct.unpack_from(f'{self.order}{n}d', self.buf, self.pos)
        self.pos += 8 * n
        return values

    def time_ns(self) -> int:
        """builtin_interfaces Time or Duration (int32 sec, uint32 nanosec) [ns]."""
        sec = self.i32()
        return sec * 1_000_000_000 + self.u32()


def float64(raw: bytes) -> float:
    """std_msgs/Float64: data."""
    return Reader(raw).f64()


def string(raw: bytes) -> str:
    """std_msgs/String: data."""
    return Reader(raw).string()


def joint_state(raw: bytes):
    """sensor_msgs/JointState: (stamp ns, name, position, velocity, effort)."""
    r = Reader(raw)
    stamp = r.time_ns()
    r.string()   # header.frame_id
    return stamp, r.strings(), r.f64s(), r.f64s(), r.f64s()


def reference_point(raw: bytes):
    """
    Read a trajectory_msgs/JointTrajectoryPoint.

    Returns (positions, velocities, accelerations, time_from_start ns); its effort is skipped.
    """
    r = Reader(raw)
    positions, velocities, accelerations = r.f64s(), r.f64s(), r.f64s()
    r.f64s()     # effort
    return positions, velocities, accelerations, r.time_ns()
