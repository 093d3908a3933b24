# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The CDR layouts of the graph's messages, read and written without rclpy.

sensor_msgs/JointState, std_msgs/Float64, std_msgs/String, trajectory_msgs/JointTrajectoryPoint
and std_msgs/Float64MultiArray as OMG CDR (XCDR1) serializes them - what rmw_fastrtps and
rclpy write, and what rclpy.serialization reads: a 4-byte encapsulation header (byte 0
is 0, byte 1 is 1 for little-endian and 0 for big-endian; rclpy writes 00 01 00 00), then
every primitive aligned to its own size counted from the end of that header (`padding`); a
string is a uint32 length (its NUL included), its bytes and the NUL; a sequence is a uint32
count and its elements. No rclpy here: pure core.

Two readers of the one layout:

Reader and float64(), string(), joint_state(), reference_point() - one message at a time,
either byte order, the fields the live view sends on (rip_live). rclpy's take of a message
deserializes all of it into Python objects, for every topic at every display tick; the
view takes the serialized bytes instead (take_message raw) and reads the numbers it needs
with struct, a fraction of that cost. Bytes that do not fit raise CdrError (rip_msgs.errors).

FixedLayout and StringLayout - many little-endian messages at once, column-wise with numpy:
the fast path of bag analysis (rip_bag). A message whose strings and sequence lengths are
fixed - the graph's JointState names its two joints, its reference point carries one value
per derivative, a Float64 is one double - serializes to bytes in which every field value
has a fixed place. A FixedLayout is that table of places. FixedLayout.decode takes many
messages (offsets into one byte buffer) and decodes exactly those that have the layout: the
length is the layout's (or that length with the body padded to a multiple of 8, as rclpy's
serialize_message pads it; rclpy reads the same values from both), and every byte that is
neither a field value nor padding - the header, every string length and string byte, every
sequence count - is the layout's. Padding is not compared: serializers leave in it whatever
their buffer held. A message that fails is left to the general decoder
(rclpy.serialization), so another joint order, another array length or a damaged count is
never read at the fixed places; nothing is raised.

FixedLayout.pack and FixedLayout.unpack - one message of the layout, for the nodes of the
control loop, which publish and take the serialized bytes (rclpy's publish of bytes and raw
subscriptions) instead of message objects: rclpy's conversion of a message object to and
from its C struct costs far more per message than a struct pack of the fixed places.
pack writes the layout's bytes (the constants and zero padding prebuilt, one struct.Struct
over the whole message, no padding after the last
field: the length rmw_fastrtps puts on the wire when rclpy publishes the message object,
which rosbag2 records and rosbags reads; rclpy's serialize_message pads the body to 8
bytes, which rosbags refuses for more than 3 bytes of padding); unpack checks what decode
checks, as one masked integer compare, and returns the field values, or None when the
bytes do not have the layout - the node then hands them to the general decoder
(rip_msgs.convert).

DISPLAY_DIAGNOSTICS, pack_display_diagnostics() and display_diagnostics() - the display copy
of the controller's diagnostics (names.DISPLAY_DIAGNOSTICS), which only the controller and the
bag player write and only the live view reads: through its fixed layout both ways, one
struct call each; bytes of any other layout are refused (CdrError), not decoded otherwise.
"""

from __future__ import annotations

import struct

import numpy as np

from rip_msgs.errors import CdrError
from rip_msgs.names import DIAGNOSTICS, JOINT_NAMES

HEADER = 4                            # bytes of the encapsulation header
CDR_LE_HEADER = b'\x00\x01\x00\x00'   # encapsulation: plain CDR, little endian, no options
_U32 = {'<': struct.Struct('<I'), '>': struct.Struct('>I')}
_I32 = {'<': struct.Struct('<i'), '>': struct.Struct('>i')}
_F64 = {'<': struct.Struct('<d'), '>': struct.Struct('>d')}
_UINT32 = np.dtype('<u4')


def padding(offset: int, size: int) -> int:
    """Return the bytes that align a primitive of `size` bytes at message byte `offset`."""
    return -(offset - HEADER) % size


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
        self.pos += padding(self.pos, packer.size)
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
        self.pos += padding(self.pos, 8)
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


def header_stamp(raw: bytes) -> int:
    """Return the stamp [ns] of a message that starts with a std_msgs/Header (JointState)."""
    return Reader(raw).time_ns()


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


class ByteBuffer:
    """
    Bytes read as little-endian primitives at many offsets at once.

    One strided view of the bytes per type (element i = the value starting at byte i), indexed
    by the offsets.
    """

    def __init__(self, data: bytes) -> None:
        self.data = data
        self._views: dict[np.dtype, np.ndarray] = {}

    def read(self, dtype, at: np.ndarray) -> np.ndarray:
        """Return the values of type `dtype` starting at the byte offsets `at`."""
        dtype = np.dtype(dtype)
        view = self._views.get(dtype)
        if view is None:
            count = max(len(self.data) - dtype.itemsize + 1, 0)
            view = (np.ndarray((count,), dtype, buffer=self.data, strides=(1,)) if count
                    else np.zeros(0, dtype))
            self._views[dtype] = view
        return view[at]


class FixedLayout:
    """
    Where each field of one fixed-layout message type sits.

    Built from `items` in serialization order (field_value(), fixed_count(), fixed_string()).
    """

    def __init__(self, type_name: str, items: list[list[tuple]]) -> None:
        self.type_name = type_name
        data = bytearray(CDR_LE_HEADER)
        checked = bytearray(b'\xff' * len(data))
        self.fields: dict[str, tuple[int, np.dtype]] = {}   # name: (offset, type)
        for name, dtype, constant in (piece for item in items for piece in item):
            pad = padding(len(data), dtype.itemsize)
            data += bytes(pad)
            checked += bytes(pad)
            if constant is None:
                self.fields[name] = (len(data), dtype)
            raw = constant if constant is not None else bytes(dtype.itemsize)
            data += raw
            checked += (b'\xff' if constant is not None else b'\0') * len(raw)
        self.size = len(data)
        self.padded_size = self.size + padding(self.size, 8)
        self._build_codec(bytes(data), bytes(checked))
        # the checked bytes as 8-byte words (mask, value) at offsets inside the message
        self._words = []
        for at in sorted({*range(0, self.size - 7, 8), self.size - 8}):
            mask = int.from_bytes(checked[at:at + 8], 'little')
            if mask:
                self._words.append((at, np.uint64(mask),
                                    np.uint64(int.from_bytes(data[at:at + 8], 'little') & mask)))

    def _build_codec(self, data: bytes, checked: bytes) -> None:
        """Prepare pack and unpack: the whole message as one struct, its fields by offset."""
        pack_format, unpack_format, arguments, argument_of = ['<'], ['<'], [], {}
        end = 0
        for name, (offset, dtype) in self.fields.items():   # in serialization order
            if offset > end:
                pack_format.append(f'{offset - end}s')
                unpack_format.append(f'{offset - end}x')
                arguments.append(data[end:offset])
            # numpy's type code is struct's for the little-endian i4, u4, f8 the layouts use;
            # not for every dtype (numpy's 'l' is 8 bytes, struct's '<l' 4): refuse the others
            if struct.calcsize('<' + dtype.char) != dtype.itemsize:
                raise ValueError(f'{name}: {dtype} has no struct code of its size')
            pack_format.append(dtype.char)
            unpack_format.append(dtype.char)
            argument_of[name] = len(arguments)
            arguments.append(None)
            end = offset + dtype.itemsize
        if self.size > end:
            pack_format.append(f'{self.size - end}s')
            arguments.append(data[end:])
        self._arguments = arguments          # the constants, and a place for each field
        self._slots = [argument_of[name] for name in self.fields]
        self._packer = struct.Struct(''.join(pack_format))
        self._unpacker = struct.Struct(''.join(unpack_format))
        self._mask = int.from_bytes(checked, 'little')
        self._value = int.from_bytes(data, 'little') & self._mask

    def pack(self, *values) -> bytes:
        """
        Return the serialized message with these field values (in `fields` order).

        The argument list is the layout's own (no allocation but the bytes): one thread per
        layout, as every node of the stack spins its callbacks on one.
        """
        arguments = self._arguments
        for slot, value in zip(self._slots, values):
            arguments[slot] = value
        return self._packer.pack(*arguments)

    def unpack(self, raw: bytes) -> tuple | None:
        """Return the field values (in `fields` order), or None: not this layout."""
        if ((len(raw) != self.size and len(raw) != self.padded_size)
                or int.from_bytes(raw, 'little') & self._mask != self._value):
            return None
        return self._unpacker.unpack_from(raw)

    def decode(self, buffer: ByteBuffer, offsets: np.ndarray,
               lengths: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """
        Decode the messages at buffer.data[offsets[i]:offsets[i] + lengths[i]].

        Returns (which messages have the layout, {field: value per message, 0 where not}).
        """
        fits = np.flatnonzero((lengths == self.size) | (lengths == self.padded_size))
        at = offsets[fits]
        same = np.ones(len(at), dtype=bool)
        for word, mask, value in self._words:
            same &= (buffer.read('<u8', at + word) & mask) == value
        good, at = fits[same], at[same]
        ok = np.zeros(len(offsets), dtype=bool)
        ok[good] = True
        values = self.zeros(len(offsets))
        for name, (offset, dtype) in self.fields.items():
            values[name][good] = buffer.read(dtype, at + offset)
        return ok, values

    def zeros(self, n: int) -> dict[str, np.ndarray]:
        """{field: n zeros of its type}."""
        return {name: np.zeros(n, dtype=dtype) for name, (_, dtype) in self.fields.items()}


class StringLayout:
    """
    A message of one string (std_msgs/String).

    The header, a uint32 length with the NUL, the UTF-8 bytes without a NUL, the NUL, then at
    most 7 bytes of padding (serializers pad the body to 4 or 8 bytes). Decoded one by one in
    Python: such topics are short (the controller's mode), but need no rclpy.
    """

    fields = {'data': (None, np.dtype(object))}
    zeros = FixedLayout.zeros

    def __init__(self, type_name: str) -> None:
        self.type_name = type_name

    def decode(self, buffer: ByteBuffer, offsets: np.ndarray,
               lengths: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """As FixedLayout.decode."""
        ok = np.zeros(len(offsets), dtype=bool)
        values = self.zeros(len(offsets))
        for i, (at, length) in enumerate(zip(offsets.tolist(), lengths.tolist())):
            raw = bytes(buffer.data[at:at + length])
            size = int.from_bytes(raw[4:8], 'little')
            text = raw[8:7 + size]
            if (raw[:4] != CDR_LE_HEADER or not 8 + size <= length <= 15 + size or size < 1
                    or raw[7 + size] != 0 or b'\0' in text):
                continue
            try:
                values['data'][i] = text.decode()
            except UnicodeDecodeError:
                continue
            ok[i] = True
        return ok, values


def field_value(name: str, dtype: str) -> list[tuple]:
    """Return a value read from the message, e.g. the stamp's seconds as '<i4'."""
    return [(name, np.dtype(dtype), None)]


def fixed_uint32(value: int) -> list[tuple]:
    """Return a uint32 that the message must hold."""
    return [(None, _UINT32, np.array(value, _UINT32).tobytes())]


def fixed_count(n: int) -> list[tuple]:
    """Return a sequence length, uint32, that the message must hold."""
    return fixed_uint32(n)


def fixed_string(text: str) -> list[tuple]:
    """Return a string the message must hold: its length with the NUL, its bytes, the NUL."""
    raw = text.encode() + b'\0'
    return [*fixed_count(len(raw)), (None, np.dtype(np.uint8), raw)]


def joint_state_layout(joint_names: tuple[str, ...]) -> FixedLayout:
    """
    Return the layout of a sensor_msgs/JointState with an empty frame_id and these names.

    The names in this order and one position, velocity and effort per name: fields sec,
    nanosec, position0.., velocity0.., effort0..
    """
    n = len(joint_names)
    items = [field_value('sec', '<i4'), field_value('nanosec', '<u4'), fixed_string(''),
             fixed_count(n),
             *[fixed_string(name) for name in joint_names]]
    for array in ('position', 'velocity', 'effort'):
        items += [fixed_count(n), *[field_value(f'{array}{i}', '<f8') for i in range(n)]]
    return FixedLayout('sensor_msgs/msg/JointState', items)


Layout = FixedLayout | StringLayout

# The graph's messages as rip_msgs.convert makes them, in the order of the readers above.
JOINT_STATE = joint_state_layout(JOINT_NAMES)
REFERENCE = FixedLayout('trajectory_msgs/msg/JointTrajectoryPoint', [
    fixed_count(1), field_value('position', '<f8'),
    fixed_count(1), field_value('velocity', '<f8'),
    fixed_count(1), field_value('acceleration', '<f8'),
    fixed_count(0),                                                   # no effort
    field_value('sec', '<i4'), field_value('nanosec', '<u4')])        # time_from_start
FLOAT64 = FixedLayout('std_msgs/msg/Float64', [field_value('data', '<f8')])
CLOCK = FixedLayout('rosgraph_msgs/msg/Clock', [field_value('sec', '<i4'),
                                                field_value('nanosec', '<u4')])
STRING = StringLayout('std_msgs/msg/String')
# The display copy of the controller's diagnostics (names.DISPLAY_DIAGNOSTICS): a
# std_msgs/Float64MultiArray of one dimension whose label names its elements in order - the
# sample time [s] of the control step, then names.DIAGNOSTICS - with no data_offset.
DISPLAY_DIAGNOSTICS_FIELDS = ('stamp', *DIAGNOSTICS)
DISPLAY_DIAGNOSTICS_LABEL = ','.join(DISPLAY_DIAGNOSTICS_FIELDS)
_N_DISPLAY = len(DISPLAY_DIAGNOSTICS_FIELDS)
DISPLAY_DIAGNOSTICS = FixedLayout('std_msgs/msg/Float64MultiArray', [
    fixed_count(1), fixed_string(DISPLAY_DIAGNOSTICS_LABEL),          # layout.dim[0]: label,
    fixed_uint32(_N_DISPLAY), fixed_uint32(_N_DISPLAY),               # size, stride
    fixed_uint32(0),                                                  # layout.data_offset
    fixed_count(_N_DISPLAY), *[field_value(f, '<f8') for f in DISPLAY_DIAGNOSTICS_FIELDS]])


# Encoders of the graph's messages as rip_msgs.convert makes them (the same bytes as rclpy's
# serialize_message of make_joint_state, make_reference, make_float, make_clock).
def pack_joint_state(stamp_ns: int, state, applied_torque: float) -> bytes:
    """Return the serialized make_joint_state(stamp_ns, state, applied_torque)."""
    sec, nanosec = divmod(stamp_ns, 1_000_000_000)
    return JOINT_STATE.pack(sec, nanosec, state[0], state[1], state[2], state[3],
                            applied_torque, 0.0)


def pack_reference(time_s: float, position: float, velocity: float,
                   acceleration: float) -> bytes:
    """Return the serialized make_reference(time_s, position, velocity, acceleration)."""
    sec, nanosec = divmod(int(round(time_s * 1e9)), 1_000_000_000)
    return REFERENCE.pack(position, velocity, acceleration, sec, nanosec)


def pack_float64(value: float) -> bytes:
    """Return the serialized std_msgs/Float64."""
    return FLOAT64.pack(value)


def pack_clock(ns: int) -> bytes:
    """Return the serialized make_clock(ns)."""
    return CLOCK.pack(*divmod(ns, 1_000_000_000))


def pack_display_diagnostics(stamp_ns: int, diagnostics) -> bytes:
    """Return the display copy of one control step's diagnostics (names.DIAGNOSTICS order)."""
    return DISPLAY_DIAGNOSTICS.pack(stamp_ns / 1e9, *diagnostics)


def display_diagnostics(raw: bytes) -> tuple[int, tuple[float, ...]]:
    """
    Read the display copy of the diagnostics: (stamp ns, values in names.DIAGNOSTICS order).

    The stamp comes back to the nanosecond for sample times below 10 days, within
    0.2 us for wall-clock stamps (a double of seconds). Bytes of another layout (another
    label or size, big-endian) raise CdrError.
    """
    fields = DISPLAY_DIAGNOSTICS.unpack(raw)
    if fields is None:
        raise CdrError(f'not a Float64MultiArray labelled {DISPLAY_DIAGNOSTICS_LABEL!r} '
                       f'({len(raw)} bytes)')
    return round(fields[0] * 1e9), fields[1:]
