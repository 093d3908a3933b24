# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The bag format without a running graph: writer, message definitions, QoS, reader, scan and
recovery, on files written here and on the checked-in fixture (tests/fixtures/README.md)."""

import math
import shutil

import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2._dynamic import generate_dynamic
from rclpy.qos import QoSProfile
from rclpy.serialization import serialize_message
from std_msgs.msg import Float64

from bag_checks import FIXTURE, mcap_counts, mcap_ros2_decoded, rosbags_decoded, three_reader_counts
from rip_bag import layout, msgdef, qos
from rip_bag.bag_metadata import Topic
from rip_bag.errors import (BagExistsError, BagNotFoundError, CorruptBagError, EmptyBagError,
                            NotMcapError, SchemaNotFoundError, TruncatedBagError,
                            UnknownTypeError)
from rip_bag.reader import BagReader
from rip_bag.topic_stats import TopicRecord
from rip_bag.recover import recover
from rip_bag.scan import Scanner
from rip_bag.writer import BagWriter
from rip_msgs import convert, qos as rip_qos

FIXTURE_COUNTS = {'/rip/joint_states': 300, '/rip/torque_cmd': 300, '/rip/reference': 300,
                  '/rip/controller/mode': 3, '/parameter_events': 1, '/rosout': 7}
FIXTURE_MCAP = FIXTURE / 'small_run_0.mcap'


def test_definition_is_the_msg_text_with_dependencies_in_rosbag2_form():
    text = msgdef.message_definition('sensor_msgs/msg/JointState')
    parts = text.split('=' * 80 + '\n')
    assert parts[0].rstrip('\n').endswith('float64[] effort')
    assert [p.splitlines()[0] for p in parts[1:]] == ['MSG: std_msgs/Header',
                                                      'MSG: builtin_interfaces/Time']
    assert 'string frame_id' in parts[1] and 'uint32 nanosec' in parts[2]
    decoders = generate_dynamic('sensor_msgs/msg/JointState', text)   # mcap_ros2 parses it
    data = serialize_message(convert.make_joint_state(5_000_000_123, (1.0, 2.0, 3.0, 4.0), 0.5))
    msg = decoders['sensor_msgs/msg/JointState'](data)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (5, 123)
    assert list(msg.velocity) == [3.0, 4.0] and list(msg.effort) == [0.5, 0.0]


def test_definition_lists_each_dependency_once():
    text = msgdef.message_definition('rcl_interfaces/msg/ParameterEvent')
    deps = [line for line in text.splitlines() if line.startswith('MSG: ')]
    assert sorted(deps) == sorted(set(deps))
    assert {'MSG: builtin_interfaces/Time', 'MSG: rcl_interfaces/Parameter',
            'MSG: rcl_interfaces/ParameterValue'} <= set(deps)


@pytest.mark.parametrize('name', ['no_such_pkg/msg/Thing', 'std_msgs/msg/NoSuchType', 'bad'])
def test_unknown_types_raise_typed_errors(name):
    with pytest.raises(SchemaNotFoundError):
        msgdef.message_definition(name)
    with pytest.raises(UnknownTypeError):
        msgdef.message_class(name)


def test_qos_profiles_in_rosbag2_v9_form_and_adapted_for_recording_and_play():
    offered = QoSProfile(history=rip_qos.LATCHED_QOS.history, depth=1,
                         reliability=rip_qos.LATCHED_QOS.reliability,
                         durability=rip_qos.LATCHED_QOS.durability)
    entry = qos.profile_to_dict(offered)
    assert entry['reliability'] == 'reliable' and entry['durability'] == 'transient_local'
    assert entry['history'] == 'keep_last' and entry['depth'] == 1
    assert set(entry['deadline']) == {'sec', 'nsec'}
    assert qos.load(qos.dump([entry])) == [entry]
    assert qos.load('') == [] and qos.dump([]) == ''
    volatile = dict(entry, durability='volatile')
    best_effort = dict(volatile, reliability='best_effort')
    rec = qos.record_qos([entry, volatile])
    assert (rec.reliability.name, rec.durability.name, rec.depth) == ('RELIABLE', 'VOLATILE',
                                                                       qos.RECORD_DEPTH)
    assert qos.record_qos([volatile, best_effort]).reliability.name == 'BEST_EFFORT'
    assert qos.record_qos([entry]).durability.name == 'TRANSIENT_LOCAL'
    latched = qos.play_qos([entry])
    assert (latched.durability.name, latched.depth) == ('TRANSIENT_LOCAL', 1)
    assert qos.play_qos([]).reliability.name == 'RELIABLE'
    with pytest.raises(CorruptBagError):
        qos.load('- [unclosed')


def test_loop_writers_keep_twice_the_lock_step_pacing_window():
    # a paced recorder may be PACE_WINDOW samples behind; what its socket lost must still be
    # in the writers' history (rip_msgs.qos says why the history is not deeper)
    from rip_sim.plant_node import PACE_WINDOW
    assert rip_qos.CONTROL_PUB_QOS.depth >= 2 * PACE_WINDOW


def _write_bag(path, n=50):
    """A bag written through BagWriter: n Float64 and n JointState at 1 kHz."""
    profile = qos.profile_to_dict(rip_qos.CONTROL_PUB_QOS)
    with BagWriter(layout.new_bag(path)) as bag:
        torque = bag.add_topic(Topic('/rip/torque_cmd', 'std_msgs/msg/Float64', [profile]),
                               msgdef.message_definition('std_msgs/msg/Float64'))
        joint = bag.add_topic(Topic('/rip/joint_states', 'sensor_msgs/msg/JointState', [profile]),
                              msgdef.message_definition('sensor_msgs/msg/JointState'))
        for k in range(n):
            t = 1_000_000_000 + k * 1_000_000
            bag.write(torque, serialize_message(Float64(data=k / 10)), t + 10, t, k)
            bag.write(joint, serialize_message(convert.make_joint_state(t, (k, 0, 0, 0), 0)),
                      t + 20, t, k)
            if k % 20 == 19:
                bag.flush()
        bag.add_metadata('rip_run', {'hostname': 'here', 'count': n})
    return layout.resolve(path)


def test_writer_output_reads_back_with_three_independent_readers(tmp_path):
    paths = _write_bag(tmp_path / 'w')
    assert paths.mcap.name == 'w_0.mcap'
    expected = {'/rip/torque_cmd': 50, '/rip/joint_states': 50}
    assert three_reader_counts(paths.directory, paths.mcap) == (expected,) * 3
    torques = [m.data for m in rosbags_decoded(paths.directory)['/rip/torque_cmd']]
    assert torques == [k / 10 for k in range(50)]
    positions = [m.position[0] for m in mcap_ros2_decoded(paths.mcap)['/rip/joint_states']]
    assert positions == list(range(50))
    with open(paths.mcap, 'rb') as handle:
        reader = make_reader(handle)
        assert reader.get_header().profile == 'ros2'
        summary = reader.get_summary()
        assert {s.encoding for s in summary.schemas.values()} == {'ros2msg'}
        assert {s.name for s in summary.schemas.values()} == {'std_msgs/msg/Float64',
                                                              'sensor_msgs/msg/JointState'}
        assert {c.message_encoding for c in summary.channels.values()} == {'cdr'}
        assert all(qos.load(c.metadata['offered_qos_profiles'])[0]['reliability'] == 'reliable'
                   for c in summary.channels.values())
        assert summary.statistics.chunk_count == 3   # two flushes, then the rest at close
        first = next(reader.iter_messages(topics=['/rip/torque_cmd']))[2]
        assert (first.log_time, first.publish_time, first.sequence) == (1_000_000_010,
                                                                        1_000_000_000, 0)


def test_metadata_yaml_is_rosbag2_version_9(tmp_path):
    paths = _write_bag(tmp_path / 'w', n=10)
    info = yaml.safe_load(paths.metadata.read_text())['rosbag2_bagfile_information']
    assert info['version'] == 9 and info['storage_identifier'] == 'mcap'
    assert info['relative_file_paths'] == ['w_0.mcap']
    assert info['message_count'] == 20
    assert info['starting_time'] == {'nanoseconds_since_epoch': 1_000_000_010}
    assert info['duration'] == {'nanoseconds': 9_000_010}
    topics = {t['topic_metadata']['name']: t for t in info['topics_with_message_count']}
    meta = topics['/rip/joint_states']['topic_metadata']
    assert topics['/rip/joint_states']['message_count'] == 10
    assert meta['type'] == 'sensor_msgs/msg/JointState' and meta['serialization_format'] == 'cdr'
    assert meta['offered_qos_profiles'][0]['durability'] == 'volatile'
    assert info['files'] == [{'path': 'w_0.mcap', 'starting_time': info['starting_time'],
                              'duration': info['duration'], 'message_count': 20}]


def test_a_bag_is_never_overwritten(tmp_path):
    _write_bag(tmp_path / 'w', n=1)
    with pytest.raises(BagExistsError):
        layout.new_bag(tmp_path / 'w')


def test_fixture_reads_with_three_readers_and_the_bag_reader():
    assert three_reader_counts(FIXTURE, FIXTURE_MCAP) == (FIXTURE_COUNTS,) * 3
    with BagReader(FIXTURE) as bag:
        assert {n: t.message_count for n, t in bag.topics.items()} == FIXTURE_COUNTS
        samples = list(bag.tuples(['/rip/joint_states']))
        modes = [v for _, _, v in bag.tuples(['/rip/controller/mode'])]
        records = dict(bag.metadata())
        first, last = bag.time_range('/rip/joint_states')
    stamps = [v[0] for _, _, v in samples]
    assert [s - stamps[0] for s in stamps] == [k * 5_000_000 for k in range(300)]
    assert [v[1][0] for _, _, v in samples] == pytest.approx([k * 0.005 for k in range(300)])
    assert all(v[1][1] == math.pi for _, _, v in samples)
    assert (first, last) == (samples[0][1], samples[-1][1])
    assert modes == ['IDLE', 'SWING_UP', 'BALANCE']
    assert set(records) == {'rip_run', 'rip_params', 'rip_recording'}
    params = yaml.safe_load(records['rip_params']['parameters'])
    assert params['/rip/fake_graph']['ros__parameters']['rate'] == 200.0


def test_bag_reader_reports_progress():
    calls = []
    with BagReader(FIXTURE) as bag:
        n = sum(1 for _ in bag.raw(['/rip/torque_cmd', '/rip/reference'],
                                   progress=lambda done, total: calls.append((done, total))))
    assert n == 600 and calls[-1] == (600, 600)


def _copy_fixture(tmp_path, name='cut', size=None):
    """The fixture's .mcap as bag `name` without metadata.yaml, optionally cut to `size` bytes."""
    data = FIXTURE_MCAP.read_bytes()
    directory = tmp_path / name
    directory.mkdir()
    mcap = directory / f'{name}_0.mcap'
    mcap.write_bytes(data if size is None else data[:size])
    return directory, mcap


def _chunks():
    """(start offset, end offset, messages per topic) of each chunk of the fixture, in order."""
    with open(FIXTURE_MCAP, 'rb') as handle:
        summary = make_reader(handle).get_summary()
        topics = {c.id: c.topic for c in summary.channels.values()}
        ends = []
        for index in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset):
            counts = {}
            for channel, offset in index.message_index_offsets.items():
                handle.seek(offset + 9 + 2)
                counts[topics[channel]] = int.from_bytes(handle.read(4), 'little') // 16
            ends.append((index.chunk_start_offset, index.chunk_start_offset + index.chunk_length,
                         counts))
    return ends


def _expected_before(cut: int) -> dict:
    total: dict = {}
    for _, end, counts in _chunks():
        if end <= cut:
            for topic, n in counts.items():
                total[topic] = total.get(topic, 0) + n
    return {t: n for t, n in total.items() if n}


@pytest.mark.parametrize('where', ['after_chunk_2', 'inside_chunk_4', 'inside_summary'])
def test_recover_keeps_every_complete_chunk(tmp_path, where):
    ends = [end for _, end, _ in _chunks()]
    cut = {'after_chunk_2': ends[1], 'inside_chunk_4': ends[2] + 100,
           'inside_summary': ends[-1] + 300}[where]
    directory, mcap = _copy_fixture(tmp_path, size=cut)
    with pytest.raises(TruncatedBagError):
        BagReader(directory)
    report = recover(directory)
    expected = _expected_before(cut)
    assert {t: n for t, n in report.topics.items() if n} == expected
    assert three_reader_counts(directory, mcap) == (expected,) * 3
    with BagReader(directory) as bag:
        records = [name for name, _ in bag.metadata()]
    assert records[0] == 'rip_run' and records[-1] == 'rip_recovery'
    assert (directory / 'metadata.yaml').is_file()
    assert not list(directory.glob('*.partial'))
    assert recover(mcap).already_complete


def test_recover_stops_at_a_corrupt_chunk_and_the_reader_refuses_it(tmp_path):
    chunks = _chunks()
    directory, mcap = _copy_fixture(tmp_path)
    data = bytearray(mcap.read_bytes())
    data[chunks[2][0] + 200] ^= 0xFF         # inside the compressed data of chunk 3
    mcap.write_bytes(bytes(data))
    with BagReader(directory) as bag:        # the summary is intact ...
        with pytest.raises(CorruptBagError):
            list(bag.raw())                  # ... but chunk 3 is not
    report = recover(directory)
    assert 'Chunk' in report.problem
    expected = _expected_before(chunks[1][1])
    assert three_reader_counts(directory, mcap) == (expected,) * 3


def test_scanner_on_a_header_only_file(tmp_path):
    directory, mcap = _copy_fixture(tmp_path, size=40)
    scanner = Scanner(mcap)
    assert [type(r).__name__ for r in scanner.records()] == ['Header'] and not scanner.complete
    assert 'torn' in scanner.problem
    report = recover(directory)
    assert report.messages == 0
    assert mcap_counts(mcap) == {}


@pytest.mark.parametrize('content, error', [(b'', EmptyBagError),
                                            (b'PAR1 definitely not mcap', NotMcapError)])
def test_empty_and_foreign_files_raise_typed_errors(tmp_path, content, error):
    path = tmp_path / 'x.mcap'
    path.write_bytes(content)
    for action in (BagReader, recover, Scanner):
        with pytest.raises(error):
            action(path)


def test_missing_bags_raise_bag_not_found(tmp_path):
    with pytest.raises(BagNotFoundError):
        BagReader(tmp_path / 'nope')
    (tmp_path / 'empty_dir').mkdir()
    with pytest.raises(BagNotFoundError):
        BagReader(tmp_path / 'empty_dir')


def test_a_copy_of_the_fixture_directory_opens_by_directory_or_file(tmp_path):
    target = tmp_path / 'small_run'
    shutil.copytree(FIXTURE, target)
    with BagReader(target) as by_dir, BagReader(target / 'small_run_0.mcap') as by_file:
        assert by_dir.message_count == by_file.message_count == sum(FIXTURE_COUNTS.values())


def test_loss_and_lateness_rules_of_a_recorded_topic():
    written, publishers = [], {'count': 1}
    rec = TopicRecord('/rip/x', 3, lambda *args: written.append(args), latched=False,
                      late_ns=20_000_000, count_publishers=lambda name: publishers['count'])

    def receive(seq, latency_ns=1000):
        rec.on_message(b'cdr', {'source_timestamp': 10**9,
                                'received_timestamp': 10**9 + latency_ns,
                                'publication_sequence_number': seq,
                                'reception_sequence_number': None})
    receive(7)                          # first message seen: whatever came before is not ours
    receive(8)
    receive(11)                         # 9 and 10 lost
    receive(1)                          # a restarted writer
    receive(2, latency_ns=30_000_000)   # late
    publishers['count'] = 2
    receive(50)                         # two writers interleave: gaps say nothing
    assert (rec.received, rec.lost, rec.late, rec.max_latency_ns) == (6, 2, 1, 30_000_000)
    assert written[0] == (3, b'cdr', 10**9 + 1000, 10**9, 7)   # channel, data, log, publish, seq
    latched = TopicRecord('/rip/m', 4, lambda *args: None, latched=True, late_ns=1,
                          count_publishers=lambda name: 1)
    latched.on_message(b'', {'source_timestamp': 0, 'received_timestamp': 5 * 10**9,
                             'publication_sequence_number': 1, 'reception_sequence_number': None})
    assert latched.late == 0 and latched.max_latency_ns == 5 * 10**9
