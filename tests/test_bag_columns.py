# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The column reader of bag analysis (rip_bag.columns, rip_msgs.cdr) on real MCAP files.

The files are written by rip_bag's BagWriter (CDR from rclpy's serialize_message, which
leaves its buffer's old bytes in the padding, plus the graph's own forms of a reference and
a mode string) and by two independent writers: rosbags (its own MCAP writer, which puts
schema and channel records inside the chunks, and its own CDR serializer) and
mcap-ros2-support (its own CDR encoder through the mcap Writer). Each holds the graph's
messages and messages of other layouts: joint names in another order, a third joint, no
effort, a frame id, references without derivatives or with two positions, a Float64 with
trailing bytes. Expected values come from the general decoder - every message deserialized
by rclpy (BagReader.decoded) and converted by rip_msgs.convert, what `rip bag analyze` did
before the columns - and the Recording must equal them exactly, whichever path read each
message: a fixed layout for the graph's forms, rclpy for the others, the sequential reader
when the message indexes cannot be trusted.
"""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
from builtin_interfaces.msg import Duration, Time
from mcap.reader import make_reader
from mcap.writer import IndexType, Writer as McapWriter
from mcap_ros2.writer import Writer as McapRos2Writer
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import StoragePlugin, Writer as RosbagsWriter
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, String
from trajectory_msgs.msg import JointTrajectoryPoint

from bag_checks import FIXTURE, rip
from rip_bag import completeness, layout, msgdef, qos
from rip_bag.bag_metadata import Topic
from rip_bag.columns import IndexMismatch, TopicRows, read_indexed, read_sequential
from rip_bag.reader import BagReader
from rip_bag.writer import BagWriter
from rip_msgs import cdr, convert, names
from rip_msgs.qos import CONTROL_PUB_QOS
from rip_studies import loop_topics
from rip_studies.recorded_run import Recording

JS, REF, CMD, MODE = (loop_topics.JOINT_STATES, loop_topics.REFERENCE, loop_topics.TORQUE_CMD,
                      loop_topics.MODE)
Y = names.qualified(names.diagnostic_topic('y'))
TYPES = {JS: 'sensor_msgs/msg/JointState', REF: 'trajectory_msgs/msg/JointTrajectoryPoint',
         CMD: 'std_msgs/msg/Float64', Y: 'std_msgs/msg/Float64', MODE: 'std_msgs/msg/String'}
SAMPLES = 40
# rows of another layout than the graph's: left to rclpy
OTHER_JOINT_STATES = {3: 'names in the other order', 5: 'a third joint', 7: 'no effort',
                      9: 'a frame id', 13: 'three efforts for two names'}
OTHER_REFERENCES = {4: 'no derivatives', 6: 'two positions', 8: 'an effort'}


def _joint_state(k: int) -> dict:
    t = 1_000_000_000 + k * 1_000_000
    f = {'sec': t // 10**9, 'nanosec': t % 10**9, 'frame_id': '', 'name': list(names.JOINT_NAMES),
         'position': [0.01 * k, math.pi - 0.02 * k], 'velocity': [k / 3, -k / 7],
         'effort': [0.1 * k, 0.0]}
    if k == 3:
        f.update(name=f['name'][::-1], position=f['position'][::-1],
                 velocity=f['velocity'][::-1], effort=f['effort'][::-1])
    elif k == 5:
        f.update(name=[*f['name'], 'wheel'], position=[*f['position'], 9.0],
                 velocity=[*f['velocity'], 8.0], effort=[*f['effort'], 7.0])
    elif k == 7:
        f.update(effort=[])
    elif k == 9:
        f.update(frame_id='base')
    elif k == 13:
        f.update(effort=[1.0, 2.0, 3.0])
    return f


def _reference(k: int) -> dict:
    f = {'positions': [math.sin(k / 5)], 'velocities': [math.cos(k / 5)],
         'accelerations': [-math.sin(k / 5)], 'effort': [], 'sec': 0, 'nanosec': k * 1_000_000}
    if k == 4:
        f.update(velocities=[], accelerations=[])
    elif k == 6:
        f.update(positions=[1.5, 2.5])
    elif k == 8:
        f.update(effort=[0.5])
    return f


def script() -> list[tuple[str, dict, int]]:
    """(topic, fields, log time ns) of the test run, in log-time order, as the graph sends."""
    out = []
    for k in range(SAMPLES):
        t = 1_000_000_000 + k * 1_000_000 + 200_000
        out += [(REF, _reference(k), t - 1000), (JS, _joint_state(k), t),
                (CMD, {'data': 0.01 * k - 0.2}, t + 1000)]
        if k in (0, 10, 20):
            out.append((MODE, {'data': ('IDLE', 'SWING_UP', 'BALANCE')[k // 10]}, t + 2000))
        if k % 5 == 0:
            out.append((Y, {'data': -k / 11}, t + 3000))
    return out


def rclpy_message(topic: str, f: dict):
    if topic == JS:
        msg = JointState(name=f['name'], position=f['position'], velocity=f['velocity'],
                         effort=f['effort'])
        msg.header.stamp, msg.header.frame_id = Time(sec=f['sec'], nanosec=f['nanosec']), f['frame_id']
        return msg
    if topic == REF:
        return JointTrajectoryPoint(positions=f['positions'], velocities=f['velocities'],
                                    accelerations=f['accelerations'], effort=f['effort'],
                                    time_from_start=Duration(sec=f['sec'], nanosec=f['nanosec']))
    return (String if topic == MODE else Float64)(data=f['data'])


def graph_forms(topic: str, k: int, data: bytes) -> bytes:
    """The project writer's bytes: rclpy's, but as the graph's publishers send three of them."""
    if topic == REF and k == 10:
        return data[:64]                      # no padding of the body to 8 bytes (the graph)
    if topic == MODE and k == 1:
        return data + bytes(-len(data) % 4)   # 'SWING_UP' padded as the graph's (20 bytes)
    if topic == CMD and k == 2:
        return data + bytes(4)                # a Float64 of another length
    return data


def write_with_bag_writer(directory, messages=None) -> None:
    """`messages` (default: the script) in this order, a chunk every 4 KiB."""
    counts = dict.fromkeys(TYPES, 0)
    with BagWriter(layout.new_bag(directory), chunk_size=4096) as bag:
        channels = {t: bag.add_topic(Topic(t, ty), msgdef.message_definition(ty))
                    for t, ty in TYPES.items()}
        for topic, fields, log_ns in messages or script():
            data = graph_forms(topic, counts[topic], serialize_message(rclpy_message(topic, fields)))
            counts[topic] += 1
            bag.write(channels[topic], data, log_ns, log_ns - 100_000, counts[topic])


def write_with_rosbags(directory) -> None:
    store = get_typestore(Stores.ROS2_JAZZY)
    T = store.types

    def message(topic, f):
        if topic == JS:
            header = T['std_msgs/msg/Header'](
                stamp=T['builtin_interfaces/msg/Time'](sec=f['sec'], nanosec=f['nanosec']),
                frame_id=f['frame_id'])
            return T[TYPES[JS]](header=header, name=f['name'], **{
                a: np.array(f[a], dtype=np.float64) for a in ('position', 'velocity', 'effort')})
        if topic == REF:
            return T[TYPES[REF]](time_from_start=T['builtin_interfaces/msg/Duration'](
                sec=f['sec'], nanosec=f['nanosec']), **{
                a: np.array(f[a], dtype=np.float64)
                for a in ('positions', 'velocities', 'accelerations', 'effort')})
        return T[TYPES[topic]](data=f['data'])
    with RosbagsWriter(directory, version=9, storage_plugin=StoragePlugin.MCAP) as bag:
        connections = {t: bag.add_connection(t, ty, typestore=store) for t, ty in TYPES.items()}
        for topic, fields, log_ns in script():
            bag.write(connections[topic], log_ns,
                      store.serialize_cdr(message(topic, fields), TYPES[topic]))


def write_with_mcap_ros2(directory) -> None:
    def message(topic, f):
        if topic == JS:
            return {'header': {'stamp': {'sec': f['sec'], 'nanosec': f['nanosec']},
                               'frame_id': f['frame_id']},
                    **{a: f[a] for a in ('name', 'position', 'velocity', 'effort')}}
        if topic == REF:
            return {'time_from_start': {'sec': f['sec'], 'nanosec': f['nanosec']},
                    **{a: f[a] for a in ('positions', 'velocities', 'accelerations', 'effort')}}
        return f
    directory.mkdir()
    with open(directory / f'{directory.name}_0.mcap', 'wb') as handle:
        writer = McapRos2Writer(handle, chunk_size=4096)
        schemas = {t: writer.register_msgdef(ty, msgdef.message_definition(ty))
                   for t, ty in TYPES.items()}
        for k, (topic, fields, log_ns) in enumerate(script()):
            writer.write_message(topic, schemas[topic], message(topic, fields), log_ns,
                                 log_ns - 100_000, k + 1)
        writer.finish()


def write_without_message_indexes(directory) -> None:
    """The BagWriter bag's records again, through the mcap Writer without message indexes."""
    source = directory.parent / 'indexed'
    write_with_bag_writer(source)
    directory.mkdir()
    with BagReader(source) as bag, open(directory / f'{directory.name}_0.mcap', 'wb') as out:
        writer = McapWriter(out, chunk_size=4096, index_types=IndexType.ALL & ~IndexType.MESSAGE)
        writer.start(profile='ros2', library='test')
        channels = {}
        for t, topic in bag.topics.items():
            schema = writer.register_schema(topic.type, 'ros2msg',
                                            msgdef.message_definition(topic.type).encode())
            channels[t] = writer.register_channel(t, 'cdr', schema)
        for m in bag.raw():
            writer.add_message(channels[m.topic], m.log_time, m.data, m.publish_time,
                               m.sequence)
        writer.finish()


def general(path) -> dict[str, tuple]:
    """Per loop topic (log times, values) of every message by rclpy and rip_msgs.convert."""
    rows = {t: [] for t in TYPES}
    with BagReader(path) as bag:
        for raw, msg in bag.decoded(list(TYPES)):
            if raw.topic == JS:
                stamp, state, effort = convert.joint_state_to_tuple(msg)
                value = (stamp, *state, effort)
            elif raw.topic == REF:
                value = (convert.reference_time_ns(msg), *convert.reference_to_tuple(msg))
            else:
                value = (msg.data,)
            rows[raw.topic].append((raw.log_time, *value))
    return {t: (np.array([r[0] for r in v], dtype=np.int64), [r[1:] for r in v])
            for t, v in rows.items()}


def assert_equals_general(path) -> Recording:
    expected = general(path)
    with BagReader(path) as bag:
        rec = loop_topics.read_recording(bag)
    log, js = expected[JS]
    assert np.array_equal(rec.sample_log_ns, log) and rec.resent == 0
    assert np.array_equal(rec.stamp_ns, np.array([v[0] for v in js], dtype=np.int64))
    assert np.array_equal(rec.state, np.array([v[1:5] for v in js]))
    assert np.array_equal(rec.effort, np.array([v[5] for v in js]))
    log, refs = expected[REF]
    assert np.array_equal(rec.reference_log_ns, log)
    assert np.array_equal(rec.reference_ns, np.array([v[0] for v in refs], dtype=np.int64))
    assert np.array_equal(rec.reference, np.array([v[1:] for v in refs]))
    log, cmds = expected[CMD]
    assert np.array_equal(rec.command_log_ns, log)
    assert np.array_equal(rec.command, np.array([v[0] for v in cmds]))
    log, modes = expected[MODE]
    assert np.array_equal(rec.mode_log_ns, log) and rec.mode == [v[0] for v in modes]
    assert rec.mode == ['IDLE', 'SWING_UP', 'BALANCE']
    log, ys = expected[Y]
    assert np.array_equal(rec.diagnostics['y'][0], log)
    assert np.array_equal(rec.diagnostics['y'][1], np.array([v[0] for v in ys]))
    assert len(rec.stamp_ns) == len(rec.reference) == len(rec.command) == SAMPLES
    return rec


def left_to_rclpy(path) -> dict[str, set[int]]:
    """The rows of each decoded loop topic that no fixed layout decoded."""
    with BagReader(path) as bag:
        cols = bag.columns(TYPES, loop_topics.TOPIC_LAYOUTS)
    return {t: set(c.rest) for t, c in cols.items()}


def read_through_the_indexes(path) -> None:
    """The joint states of bag `path` by rip_bag.columns.read_indexed alone."""
    with BagReader(path) as bag:
        read_indexed(bag._file, bag._reader.get_summary(),
                     {JS: TopicRows(True, cdr.JOINT_STATE)}, lambda done: None)


@pytest.fixture
def indexed_only(monkeypatch):
    """Fails a test whose bag would be read by the sequential reader."""
    def refuse(*args):
        raise AssertionError('read sequentially, not through the message indexes')
    monkeypatch.setattr('rip_bag.reader.read_sequential', refuse)


def test_layouts_place_every_field_where_rclpy_serializes_it():
    rng = np.random.default_rng(7)
    for _ in range(20):
        stamp = int(rng.integers(0, 2**31 * 10**9))
        state, applied, t = rng.normal(size=4), float(rng.normal()), float(rng.uniform(0, 1e4))
        for layout_, msg, expected in (
                (cdr.JOINT_STATE, convert.make_joint_state(stamp, state, applied),
                 {'sec': stamp // 10**9, 'nanosec': stamp % 10**9, 'position0': state[0],
                  'position1': state[1], 'velocity0': state[2], 'velocity1': state[3],
                  'effort0': applied, 'effort1': 0.0}),
                (cdr.REFERENCE, convert.make_reference(t, *state[:3]),
                 {'position': state[0], 'velocity': state[1], 'acceleration': state[2]}),
                (cdr.FLOAT64, convert.make_float(applied), {'data': applied})):
            data = serialize_message(msg)
            ok, values = layout_.decode(cdr.ByteBuffer(data), np.array([0]),
                                        np.array([len(data)]))
            assert ok.all(), layout_.type_name
            for name, value in expected.items():
                assert values[name][0] == value, (layout_.type_name, name)
            if layout_ is cdr.REFERENCE:
                assert (int(values['sec'][0]) * 10**9 + int(values['nanosec'][0])
                        == convert.reference_time_ns(msg))


def test_a_bag_writer_bag_equals_the_general_decoder(tmp_path, indexed_only):
    write_with_bag_writer(tmp_path / 'bw')
    assert_equals_general(tmp_path / 'bw')
    rest = left_to_rclpy(tmp_path / 'bw')
    assert rest[JS] == set(OTHER_JOINT_STATES) and rest[REF] == set(OTHER_REFERENCES)
    assert rest[CMD] == {2} and rest[MODE] == set() and rest[Y] == set()


def test_a_rosbags_bag_equals_the_general_decoder(tmp_path, indexed_only):
    write_with_rosbags(tmp_path / 'rb')
    assert_equals_general(tmp_path / 'rb')
    rest = left_to_rclpy(tmp_path / 'rb')
    assert rest[JS] == set(OTHER_JOINT_STATES) and rest[REF] == set(OTHER_REFERENCES)
    assert rest[CMD] == rest[MODE] == rest[Y] == set()


def test_an_mcap_ros2_bag_equals_the_general_decoder(tmp_path, indexed_only):
    write_with_mcap_ros2(tmp_path / 'mr')
    assert_equals_general(tmp_path / 'mr')
    rest = left_to_rclpy(tmp_path / 'mr')
    assert rest[JS] == set(OTHER_JOINT_STATES) and rest[REF] == set(OTHER_REFERENCES)


def test_messages_out_of_log_time_order_in_the_file_come_in_log_time_order(tmp_path,
                                                                            indexed_only):
    messages = script()
    at = {t: [i for i, m in enumerate(messages) if m[0] == t] for t in TYPES}
    for topic in (JS, REF):          # samples 2 and 30 swapped: chunks apart in the file
        a, b = at[topic][2], at[topic][30]
        messages[a], messages[b] = messages[b], messages[a]
    a, b = at[CMD][19:21]            # two commands at one log time: file order decides
    messages[b] = (CMD, messages[b][1], messages[a][2])
    write_with_bag_writer(tmp_path / 'oo', messages)
    assert_equals_general(tmp_path / 'oo')


def test_a_bag_without_message_indexes_is_read_sequentially_to_the_same_values(tmp_path):
    write_without_message_indexes(tmp_path / 'ni')
    assert_equals_general(tmp_path / 'ni')
    with pytest.raises(IndexMismatch):
        read_through_the_indexes(tmp_path / 'ni')


def _tamper_index(mcap, topic, change) -> None:
    """Rewrites the first message index of `topic` in place: entries = change(entries)."""
    with open(mcap, 'rb') as handle:
        summary = make_reader(handle).get_summary()
    cid, = [c.id for c in summary.channels.values() if c.topic == topic]
    chunk = min((c for c in summary.chunk_indexes if cid in c.message_index_offsets),
                key=lambda c: c.chunk_start_offset)
    data = bytearray(mcap.read_bytes())
    at = chunk.message_index_offsets[cid] + 15
    size = int.from_bytes(data[at - 4:at], 'little')
    entries = np.frombuffer(bytes(data[at:at + size]), '<u8').reshape(-1, 2).copy()
    data[at:at + size] = change(entries).tobytes()
    mcap.write_bytes(bytes(data))


@pytest.mark.parametrize('damage', ['duplicate entry', 'offset off by one', 'wrong time'])
def test_message_indexes_that_disagree_with_the_chunk_are_not_trusted(tmp_path, damage):
    write_with_bag_writer(tmp_path / 'bw')
    bag = tmp_path / 'bw'
    mcap = bag / 'bw_0.mcap'

    def change(entries):
        if damage == 'duplicate entry':
            entries[1] = entries[2]
        elif damage == 'offset off by one':
            entries[1, 1] += 1
        else:
            entries[1, 0] += 1
        return entries
    _tamper_index(mcap, JS, change)
    with pytest.raises(IndexMismatch):
        read_through_the_indexes(bag)
    assert_equals_general(bag)


def test_indexed_and_sequential_columns_agree_on_the_recorded_fixture():
    with BagReader(FIXTURE) as bag:
        indexed = bag.columns(None, loop_topics.TOPIC_LAYOUTS)
        rows = {t: TopicRows(t in loop_topics.TOPIC_LAYOUTS, loop_topics.TOPIC_LAYOUTS.get(t))
                for t in bag.topics}
        read_sequential(bag.raw(), rows)
    assert set(indexed) == set(rows)
    for topic, got in indexed.items():
        want = rows[topic].columns()
        for name in ('log_time', 'publish_time', 'sequence'):
            assert np.array_equal(getattr(got, name), getattr(want, name)), (topic, name)
        assert got.values.keys() == want.values.keys()
        for name, column in got.values.items():
            assert np.array_equal(column, want.values[name]), (topic, name)
        assert got.rest == want.rest, topic
    # the recorder's graph messages all have the fixed layouts; its parameter event does not
    assert [len(indexed[t].rest) for t in (JS, REF, CMD, MODE, names.PARAMETER_EVENTS)] == \
        [0, 0, 0, 0, 1]


def _bag_with_one_joint_state(tmp_path, data: bytes):
    directory = tmp_path / 'one'
    with BagWriter(layout.new_bag(directory)) as bag:
        channel = bag.add_topic(Topic(JS, TYPES[JS]), msgdef.message_definition(TYPES[JS]))
        bag.write(channel, serialize_message(convert.make_joint_state(0, (0, 0, 0, 0), 0)),
                  10, 10)
        bag.write(channel, data, 20, 20)
    return directory


@pytest.mark.parametrize('damage, says', [
    ('other joint names', 'is not usable (joint_states must name arm_joint and pendulum_joint'),
    ('names count', 'does not decode')])
def test_a_joint_state_neither_path_can_read_is_one_line_exit_2(tmp_path, damage, says):
    data = bytearray(serialize_message(convert.make_joint_state(10**6, (1, 2, 3, 4), 5)))
    if damage == 'other joint names':
        data[28:37] = b'arm_jxint'       # same length: only the name's bytes differ
    else:
        data[20:24] = (1000).to_bytes(4, 'little')
    result = rip('bag', 'analyze', str(_bag_with_one_joint_state(tmp_path, bytes(data))))
    assert result.returncode == 2 and 'Traceback' not in result.stderr
    # (rmw_fastrtps's C layer prints its own line before a failed deserialize)
    error, = [line for line in result.stderr.splitlines() if line.startswith('rip bag')]
    assert says in error and JS in error and ' 20 ns' in error


def test_completeness_from_columns_counts_late_start_and_gaps(tmp_path):
    """The sequence numbers of the BagWriter bag (1..n per topic), with holes cut."""
    write_with_bag_writer(tmp_path / 'bw')
    holes = tmp_path / 'holes'
    with BagReader(tmp_path / 'bw') as src, BagWriter(layout.new_bag(holes)) as out:
        channels = {t: out.add_topic(Topic(t, ty.type, [qos.profile_to_dict(CONTROL_PUB_QOS)]),
                                     msgdef.message_definition(ty.type))
                    for t, ty in src.topics.items()}
        for m in src.raw():
            if not ((m.topic == CMD and m.sequence <= 5) or (m.topic == JS and m.sequence in (8, 9, 30))):
                out.write(channels[m.topic], m.data, m.log_time, m.publish_time, m.sequence)
    shutil.rmtree(tmp_path / 'bw')
    with BagReader(holes) as bag:
        problems = completeness.check(bag).problems
    assert f'{CMD}: the first 5 messages were published before the recorder had subscribed' \
        in problems
    assert f'{JS}: 3 messages missing (gaps in the publication sequence)' in problems
    assert not any(t in p for p in problems for t in (REF, MODE, Y))
