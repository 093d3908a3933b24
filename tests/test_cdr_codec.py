# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The control loop's serialized messages (rip_msgs.cdr pack/unpack, rip_msgs.convert *_from_cdr).

Against rclpy.serialization, both ways: what the nodes publish (cdr.pack_*) deserializes to
the message rip_msgs.convert makes from the same values (its length is the wire's,
test_cdr_wire.py); what rclpy serializes reads back (convert.*_from_cdr) to the tuples of the
message-object conversions, through the fixed layout for the graph's own messages and
through the general reader for every other message of the type - another joint order,
other lengths, a frame_id, big-endian - which unpack must refuse.
"""

import struct

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray, MultiArrayDimension
from trajectory_msgs.msg import JointTrajectoryPoint

from rip_controller import carry
from rip_msgs import cdr, convert, names
from rip_msgs.errors import ConversionError

RNG = np.random.default_rng(13)
CASES = [(int(RNG.integers(0, 2**31 * 10**9)), tuple(RNG.normal(size=4) * 10.0),
          float(RNG.normal()), float(RNG.uniform(0.0, 1e5))) for _ in range(50)]
EDGES = [(0, (0.0, -0.0, 1e-300, -1e300), 0.0, 0.0),
         ((2**31 - 1) * 10**9 + 999_999_999, (np.pi, -np.pi, np.inf, -np.inf), np.nan, 1e-9)]


def same(a, b) -> bool:
    """Equal as doubles, NaN equal to NaN."""
    return np.array_equal(np.asarray(a, float), np.asarray(b, float), equal_nan=True)


def same_message(a, b) -> bool:
    """Field by field (serialized bytes may differ in their padding), NaN equal to NaN."""
    if isinstance(a, list) and a and hasattr(a[0], 'get_fields_and_field_types'):
        return len(a) == len(b) and all(same_message(x, y) for x, y in zip(a, b))
    if not hasattr(a, 'get_fields_and_field_types'):
        if isinstance(a, (str, int)) or (isinstance(a, list) and a and isinstance(a[0], str)):
            return a == b
        return same(a, b)
    return all(same_message(getattr(a, f), getattr(b, f))
               for f in a.get_fields_and_field_types())


@pytest.mark.parametrize('stamp, state, applied, t', CASES + EDGES)
def test_what_the_nodes_publish_is_what_rclpy_would_have_sent(stamp, state, applied, t):
    for packed, made, type_ in (
            (cdr.pack_joint_state(stamp, state, applied),
             convert.make_joint_state(stamp, state, applied), JointState),
            (cdr.pack_reference(t, *state[:3]), convert.make_reference(t, *state[:3]),
             JointTrajectoryPoint),
            (cdr.pack_float64(applied), convert.make_float(applied), Float64),
            (cdr.pack_clock(stamp), convert.make_clock(stamp), Clock)):
        assert same_message(deserialize_message(packed, type_), made), type_


@pytest.mark.parametrize('stamp, state, applied, t', CASES + EDGES)
def test_what_rclpy_sends_reads_back_through_the_fixed_layout(stamp, state, applied, t):
    msg = convert.make_joint_state(stamp, state, applied)
    raw = serialize_message(msg)
    assert cdr.JOINT_STATE.unpack(raw) is not None
    got_stamp, got_state, got_applied = convert.joint_state_from_cdr(raw)
    want_stamp, want_state, want_applied = convert.joint_state_to_tuple(msg)
    assert got_stamp == want_stamp and same(got_state, want_state)
    assert same(got_applied, want_applied)

    point = convert.make_reference(t, *state[:3])
    raw = serialize_message(point)
    assert cdr.REFERENCE.unpack(raw) is not None
    time_ns, reference = convert.reference_from_cdr(raw)
    assert time_ns == convert.reference_time_ns(point)
    assert same(reference, convert.reference_to_tuple(point))

    raw = serialize_message(Float64(data=applied))
    assert cdr.FLOAT64.unpack(raw) is not None and same(convert.float_from_cdr(raw), applied)
    # and the nodes' own bytes the same way
    assert convert.joint_state_from_cdr(cdr.pack_joint_state(stamp, state, applied))[0] == stamp


def _joint_state(names_, position, velocity, effort, frame_id='') -> JointState:
    msg = JointState(name=list(names_), position=position, velocity=velocity, effort=effort)
    msg.header.stamp = convert.ns_to_time(1_500_000_123)
    msg.header.frame_id = frame_id
    return msg


ARM, PEND = names.ARM_JOINT, names.PENDULUM_JOINT
OTHER_JOINT_STATES = [
    _joint_state([PEND, ARM], [0.1, 0.2], [0.3, 0.4], [0.0, 0.5]),             # other order
    _joint_state([ARM, PEND], [0.1, 0.2], [0.3, 0.4], []),                     # no effort
    _joint_state([ARM, PEND, 'wheel'], [0.1, 0.2, 9.0], [0.3, 0.4, 9.0],       # three joints
                 [0.5, 0.0, 9.0]),
    _joint_state([ARM, PEND], [0.1, 0.2], [0.3, 0.4], [0.5, 0.0], 'base'),     # a frame_id
    _joint_state(['arm_joinT', PEND], [0.1, 0.2], [0.3, 0.4], [0.5, 0.0]),     # a name differs
]


@pytest.mark.parametrize('msg', OTHER_JOINT_STATES, ids=['order', 'no-effort', 'three',
                                                         'frame', 'name'])
def test_a_joint_state_of_another_layout_takes_the_general_path(msg):
    raw = serialize_message(msg)
    assert cdr.JOINT_STATE.unpack(raw) is None
    if 'arm_joinT' in msg.name:
        with pytest.raises(ConversionError, match='must name'):
            convert.joint_state_from_cdr(raw)
        return
    assert convert.joint_state_from_cdr(raw) == convert.joint_state_to_tuple(msg)


def test_other_reference_and_float_layouts_take_the_general_path():
    point = convert.make_reference(2.5, 0.1, 0.2, 0.3)
    for variant in (JointTrajectoryPoint(positions=[0.1]),                     # no derivatives
                    JointTrajectoryPoint(positions=[0.1, 7.0], velocities=[0.2, 7.0],
                                         accelerations=[0.3, 7.0]),            # two joints
                    JointTrajectoryPoint(positions=[0.1], velocities=[0.2],
                                         accelerations=[0.3], effort=[1.0])):  # an effort
        variant.time_from_start = point.time_from_start
        raw = serialize_message(variant)
        assert cdr.REFERENCE.unpack(raw) is None
        assert convert.reference_from_cdr(raw) == (convert.reference_time_ns(variant),
                                                   convert.reference_to_tuple(variant))
    big_endian = b'\x00\x00\x00\x00' + struct.pack('>d', -1.25)
    assert cdr.FLOAT64.unpack(big_endian) is None
    assert convert.float_from_cdr(big_endian) == -1.25


def test_damaged_bytes_are_refused_not_read_at_the_fixed_places():
    raw = cdr.pack_joint_state(10**9, (0.1, 0.2, 0.3, 0.4), 0.5)
    original = cdr.JOINT_STATE.unpack(raw)
    places = {name: range(offset, offset + dtype.itemsize)
              for name, (offset, dtype) in cdr.JOINT_STATE.fields.items()}
    refused = set()
    for at in range(len(raw)):
        damaged = bytearray(raw)
        damaged[at] ^= 0x40
        fields = cdr.JOINT_STATE.unpack(bytes(damaged))
        if fields is None:
            refused.add(at)
            continue
        changed = [name for name, a, b in zip(cdr.JOINT_STATE.fields, fields, original)
                   if a != b]
        assert changed == [name for name, where in places.items() if at in where]
    header_and_names = {0, 1, 2, 3, *range(raw.find(b'arm_joint\0'), raw.find(b'arm_joint') + 10),
                        *range(raw.find(b'pendulum_joint\0'), raw.find(b'pendulum_joint') + 15)}
    assert header_and_names <= refused
    assert not refused & {at for where in places.values() for at in where}
    assert cdr.JOINT_STATE.unpack(raw[:-1]) is None
    assert cdr.JOINT_STATE.unpack(raw + bytes(8)) is None
    with pytest.raises(ConversionError):
        convert.joint_state_from_cdr(raw[:40])
    with pytest.raises(ConversionError):
        convert.float_from_cdr(b'\x00\x01\x00\x00\x00')


def _diagnostics_message(stamp_s: float, values, label: str = cdr.DISPLAY_DIAGNOSTICS_LABEL):
    """The display copy as its doc describes it, built from rclpy's message classes."""
    msg = Float64MultiArray(data=[stamp_s, *values])
    msg.layout.dim = [MultiArrayDimension(label=label, size=len(msg.data),
                                          stride=len(msg.data))]
    return msg


@pytest.mark.parametrize('stamp, state, applied, t', CASES + EDGES)
def test_the_display_copy_of_the_diagnostics_is_a_labelled_float64_multi_array(
        stamp, state, applied, t):
    assert cdr.DISPLAY_DIAGNOSTICS_LABEL == ','.join(('stamp', *names.DIAGNOSTICS))
    values = (*state, applied, t, -t)               # seven, in names.DIAGNOSTICS order
    packed = cdr.pack_display_diagnostics(stamp, values)
    made = _diagnostics_message(stamp / 1e9, values)
    assert same_message(deserialize_message(packed, Float64MultiArray), made)
    for raw in (packed, serialize_message(made)):
        got_stamp, got = cdr.display_diagnostics(raw)
        assert same(got, values) and len(got) == len(names.DIAGNOSTICS)
        # to the nanosecond for a lock-step run's stamps, within 0.2 us for wall-clock ones
        assert abs(got_stamp - stamp) <= (0 if stamp < 10 * 86_400 * 10**9 else 200)
    assert cdr.display_diagnostics(cdr.pack_display_diagnostics(17_000_000, values))[0] \
        == 17_000_000


def test_another_array_is_not_read_as_the_display_copy_of_the_diagnostics():
    values = tuple(float(i) for i in range(len(names.DIAGNOSTICS)))
    swapped = ','.join(('stamp', *names.DIAGNOSTICS[::-1]))     # same length, other order
    others = [serialize_message(_diagnostics_message(1.0, values, swapped)),
              serialize_message(_diagnostics_message(1.0, values[:-1])),          # one less
              serialize_message(Float64MultiArray(data=[1.0, *values])),          # no layout
              serialize_message(Float64(data=1.0))]
    big_endian = bytearray(cdr.pack_display_diagnostics(10**9, values))
    big_endian[1] = 0
    for raw in (*others, bytes(big_endian)):
        with pytest.raises(ConversionError, match='not a Float64MultiArray labelled'):
            cdr.display_diagnostics(raw)


def test_a_carried_reference_point_is_the_trajectory_to_third_order():
    from rip_controller.reference import ReferenceGenerator, ReferenceParams
    from rip_controller.reference_node import REAL_TIME_RATE
    params = ReferenceParams(type='sine', amplitude=0.5, frequency=3.0)
    generator = ReferenceGenerator(params)
    dt = 1.0 / REAL_TIME_RATE        # the longest carry between two points in real time
    times = np.linspace(0.0, 10.0, 1001)
    bound = params.amplitude * params.frequency ** 3 * dt ** 3 / 6.0   # |q_d'''| dt^3 / 6
    errors = [abs(carry.carry_reference(generator.sample(t), round(dt * 1e9))[0]
                  - generator.sample(t + dt)[0]) for t in times]
    assert max(errors) <= bound * (1.0 + 1e-6) and max(errors) > bound / 2   # the bound is tight
    point = (0.1, 0.2, 0.3)
    assert carry.carry_reference(point, -5) == point
    assert (carry.carry_reference(point, 10 * names.REFERENCE_CARRY_MAX_NS)
            == carry.carry_reference(point, names.REFERENCE_CARRY_MAX_NS))
    columns = carry.carry_reference(np.array([point, point]).T, np.array([7_000_000, -1]))
    assert [c[0] for c in columns] == list(carry.carry_reference(point, 7_000_000))
    assert [c[1] for c in columns] == list(point)
