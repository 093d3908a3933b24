"""
Fixed-layout CDR messages decoded column-wise with numpy: the fast path of bag analysis.

A message whose strings and sequence lengths are fixed - the graph's JointState names its two
joints, its reference point carries one value per derivative, a Float64 is one double -
serializes to bytes in which every field value has a fixed place. A FixedLayout is that
table of places, built as XCDR1 little-endian serializes (what rmw_fastrtps and rclpy
write, and what rclpy.serialization reads): a 4-byte encapsulation header 00 01 00 00, then
each primitive aligned to its size counted from the end of the header, a string as uint32
length (with its NUL) + bytes + NUL, a sequence as uint32 count + elements.

FixedLayout.decode takes many messages at once (offsets into one byte buffer) and decodes
exactly those that have the layout: the length is the layout's (or that length with the body
padded to a multiple of 8, as rclpy's serialize_message pads it; rclpy reads the same values
from both), and every byte that is neither a field value nor padding - the header, every
string length and string byte, every sequence count - is the layout's. Padding is not
compared: serializers leave in it whatever their buffer held. A message that fails is left to
the general decoder (rclpy.serialization), so another joint order, another array length or a
damaged count is never read at the fixed places.
"""

from __future__ import annotations

import numpy as np

from rip_msgs.names import JOINT_NAMES

CDR_LE_HEADER = b'\x00\x01\x00\x00'   # encapsulation: plain CDR, little endian, no options
_UINT32 = np.dtype('<u4')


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

    Built from `items` in serialization order (field(), count(), string()).
    """

    def __init__(self, type_name: str, items: list[list[tuple]]) -> None:
        self.type_name = type_name
        data = bytearray(CDR_LE_HEADER)
        checked = bytearray(b'\xff' * len(data))
        self.fields: dict[str, tuple[int, np.dtype]] = {}   # name: (offset, type)
        for name, dtype, constant in (piece for item in items for piece in item):
            pad = -(len(data) - len(CDR_LE_HEADER)) % dtype.itemsize
            data += bytes(pad)
            checked += bytes(pad)
            if constant is None:
                self.fields[name] = (len(data), dtype)
            raw = constant if constant is not None else bytes(dtype.itemsize)
            data += raw
            checked += (b'\xff' if constant is not None else b'\0') * len(raw)
        self.size = len(data)
        self.padded_size = self.size + (-(self.size - len(CDR_LE_HEADER)) % 8)
        # the checked bytes as 8-byte words (mask, value) at offsets inside the message
        self._words = []
        for at in sorted({*range(0, self.size - 7, 8), self.size - 8}):
            mask = int.from_bytes(checked[at:at + 8], 'little')
            if mask:
                self._words.append((at, np.uint64(mask),
                                    np.uint64(int.from_bytes(data[at:at + 8], 'little') & mask)))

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


def field(name: str, dtype: str) -> list[tuple]:
    """Return a value read from the message, e.g. the stamp's seconds as '<i4'."""
    return [(name, np.dtype(dtype), None)]


def count(n: int) -> list[tuple]:
    """Return a sequence length, uint32, that the message must hold."""
    return [(None, _UINT32, np.array(n, _UINT32).tobytes())]


def string(text: str) -> list[tuple]:
    """Return a string the message must hold: its length with the NUL, its bytes, the NUL."""
    raw = text.encode() + b'\0'
    return [*count(len(raw)), (None, np.dtype(np.uint8), raw)]


def joint_state_layout(joint_names: tuple[str, ...]) -> FixedLayout:
    """
    Return the layout of a sensor_msgs/JointState with an empty frame_id and these names.

    The names in this order and one position, velocity and effort per name: fields sec,
    nanosec, position0.., velocity0.., effort0..
    """
    n = len(joint_names)
    items = [field('sec', '<i4'), field('nanosec', '<u4'), string(''), count(n),
             *[string(name) for name in joint_names]]
    for array in ('position', 'velocity', 'effort'):
        items += [count(n), *[field(f'{array}{i}', '<f8') for i in range(n)]]
    return FixedLayout('sensor_msgs/msg/JointState', items)


Layout = FixedLayout | StringLayout

# The graph's messages as rip_msgs.convert makes them.
JOINT_STATE = joint_state_layout(JOINT_NAMES)
REFERENCE = FixedLayout('trajectory_msgs/msg/JointTrajectoryPoint', [
    count(1), field('position', '<f8'), count(1), field('velocity', '<f8'),
    count(1), field('acceleration', '<f8'), count(0),              # no effort
    field('sec', '<i4'), field('nanosec', '<u4')])                 # time_from_start
FLOAT64 = FixedLayout('std_msgs/msg/Float64', [field('data', '<f8')])
STRING = StringLayout('std_msgs/msg/String')
