# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""What the loop's nodes publish as bytes is what rclpy's publish of the message puts on the wire.

rosbag2 records the bytes a subscription takes, and other readers (rosbags) check their
length: a body padded further than the middleware pads it is refused. Each packed message
(rip_msgs.cdr.pack_*) is compared with the bytes a raw subscription takes when rclpy
publishes the same message object through rmw_fastrtps in this process: the same length,
and the same bytes but the padding (which serializers leave as their buffer held it).
"""

import time

import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray
from trajectory_msgs.msg import JointTrajectoryPoint

from rip_core import transport
from rip_msgs import cdr, convert, names
from test_cdr_codec import CASES, EDGES, _diagnostics_message

QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)


def packed_and_made(stamp, state, applied, t):
    """(type, what the node publishes, the message object of the same values) per layout."""
    values = (*state, applied, t, -t)
    return [(JointState, cdr.pack_joint_state(stamp, state, applied),
             convert.make_joint_state(stamp, state, applied)),
            (JointTrajectoryPoint, cdr.pack_reference(t, *state[:3]),
             convert.make_reference(t, *state[:3])),
            (Float64, cdr.pack_float64(applied), convert.make_float(applied)),
            (Clock, cdr.pack_clock(stamp), convert.make_clock(stamp)),
            (Float64MultiArray, cdr.pack_display_diagnostics(stamp, values),
             _diagnostics_message(stamp / 1e9, values))]


@pytest.fixture(scope='module')
def wire():
    """{type: [the bytes taken for each case's message object, in case order]}."""
    context = rclpy.Context()
    transport.init(context=context)
    node = rclpy.create_node('cdr_wire', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        taken, publishers = {}, {}
        for k, type_ in enumerate((JointState, JointTrajectoryPoint, Float64, Clock,
                                   Float64MultiArray)):
            taken[type_] = []
            node.create_subscription(type_, f'cdr_wire_{k}', taken[type_].append, QOS, raw=True)
            publishers[type_] = node.create_publisher(type_, f'cdr_wire_{k}', QOS)
        deadline = time.monotonic() + 30.0
        while (any(p.get_subscription_count() == 0 for p in publishers.values())
               and time.monotonic() < deadline):
            executor.spin_once(timeout_sec=0.05)
        cases = CASES + EDGES
        for case in cases:
            for type_, _, made in packed_and_made(*case):
                publishers[type_].publish(made)
        while (any(len(v) < len(cases) for v in taken.values())
               and time.monotonic() < deadline):
            executor.spin_once(timeout_sec=0.05)
        assert all(len(v) == len(cases) for v in taken.values()), {
            t.__name__: len(v) for t, v in taken.items()}
        yield taken
    finally:
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()


@pytest.mark.parametrize('k', range(len(CASES + EDGES)))
def test_each_packed_message_has_the_length_and_bytes_of_rclpys_publish(wire, k):
    for type_, packed, _ in packed_and_made(*(CASES + EDGES)[k]):
        on_wire = bytes(wire[type_][k])
        assert len(packed) == len(on_wire), type_.__name__
        assert on_wire[:cdr.HEADER] == packed[:cdr.HEADER] == cdr.CDR_LE_HEADER
        fields = cdr_field_bytes(packed, type_)
        assert np.array_equal(np.frombuffer(packed, np.uint8)[fields],
                              np.frombuffer(on_wire, np.uint8)[fields]), type_.__name__


def cdr_field_bytes(raw: bytes, type_) -> np.ndarray:
    """True at every byte of `raw` that a field value, count or string occupies."""
    mask = np.zeros(len(raw), dtype=bool)
    reader = cdr.Reader(raw)

    def note(start):
        mask[start:reader.pos] = True

    def u32():
        reader.pos += cdr.padding(reader.pos, 4)
        at = reader.pos
        value = reader.u32()
        note(at)
        return value

    def f64():
        reader.pos += cdr.padding(reader.pos, 8)
        at = reader.pos
        reader.f64()
        note(at)

    def string():
        n = u32()
        at = reader.pos
        reader.pos += n
        note(at)

    def f64s():
        for _ in range(u32()):
            f64()

    mask[:cdr.HEADER] = True
    if type_ is JointState:
        u32(), u32(), string()          # stamp, frame_id
        for _ in range(u32()):
            string()
        f64s(), f64s(), f64s()
    elif type_ is JointTrajectoryPoint:
        f64s(), f64s(), f64s(), f64s()
        u32(), u32()                    # time_from_start
    elif type_ is Float64:
        f64()
    elif type_ is Clock:
        u32(), u32()
    elif type_ is Float64MultiArray:
        for _ in range(u32()):          # layout.dim
            string(), u32(), u32()
        u32()                           # data_offset
        f64s()
    assert reader.pos == len(raw), (type_.__name__, reader.pos, len(raw))
    return mask


def test_the_graph_s_joint_names_are_the_layout_s():
    assert convert.make_joint_state(0, (0, 0, 0, 0), 0).name == list(names.JOINT_NAMES)
