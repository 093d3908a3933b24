# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Recording the running graph and replaying it: real processes over loopback.

The graph is tests/fake_graph.py (joint_states, torque_cmd and reference at 1 kHz, the
diagnostics and disturbance decimated to 100 Hz, latched mode and fault, a parameter change);
the recorder and `rip bag play` run as separate processes, as a user starts them.
"""

import json
import signal
import statistics
import time
from collections import defaultdict

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from bag_checks import (mcap_ros2_decoded, rip, rosbags_decoded, start_fake_graph,
                        start_recorder, three_reader_counts, wait_event)
from node_processes import NodeProcess, Probe, wait_until
from rip_bag.reader import BagReader
from rip_msgs import names

COUNT = 1500           # samples per loop topic, at 1 kHz
DECIMATE = 10          # diagnostics and disturbance at 100 Hz
DEPTH = 200            # publisher queues: 0.2 s, so a loaded machine loses nothing
PROBE_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)


@pytest.fixture(scope='module')
def live(tmp_path_factory):
    """A bag recorded from the fake graph: (bag directory, the graph's `done` event, recorder)."""
    tmp = tmp_path_factory.mktemp('live')
    recorder = start_recorder(tmp / 'live', tmp)
    graph = start_fake_graph(tmp, '--all', '--decimate', str(DECIMATE), '--count', str(COUNT),
                             '--depth', str(DEPTH))
    try:
        done = wait_event(graph, 'done', 60)
        assert graph.wait(15) == 0, graph.stderr
        recorder.send(signal.SIGINT)
        assert recorder.wait(20) == 0, recorder.stderr
        yield tmp / 'live', done, recorder
    finally:
        graph.stop()
        recorder.stop()


def test_every_topic_reads_back_with_three_readers_counts_as_published(live):
    bag, done, recorder = live
    published = done['counts']
    assert len(published) == 13            # 11 at 1 kHz, latched mode and fault
    counts = three_reader_counts(bag, bag / 'live_0.mcap')
    assert counts[0] == counts[1] == counts[2]
    recorded = {t: n for t, n in counts[0].items() if t.startswith('/rip/')}
    with BagReader(bag) as reader:
        stats = json.loads(dict(reader.metadata())['rip_recording']['topics'])
    assert {t: n + stats[t]['lost'] for t, n in recorded.items()} == published  # accounted for
    assert recorded == published, 'the recorder reported losses (machine overloaded?)'

    assert counts[0][names.PARAMETER_EVENTS] >= 1 and counts[0][names.ROSOUT] >= 1
    table = recorder.stdout
    assert f'{names.qualified(names.JOINT_STATES)}' in table and 'lost' in table


def test_recorded_payloads_decode_to_what_was_published(live):
    bag, done, _ = live
    torques = [m.data for m in rosbags_decoded(bag)[names.qualified(names.TORQUE_CMD)]]
    assert torques == pytest.approx([0.001 * k for k in range(COUNT)])
    decoded = mcap_ros2_decoded(bag / 'live_0.mcap')
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
              for m in decoded[names.qualified(names.JOINT_STATES)]]
    assert [s - done['start_ns'] for s in stamps] == [k * 1_000_000 for k in range(COUNT)]
    assert [m.data for m in decoded[names.qualified(names.MODE)]] == ['IDLE', 'SWING_UP',
                                                                       'BALANCE']
    events = decoded[names.PARAMETER_EVENTS]
    assert any(p.name == 'phase' and p.value.string_value == 'second_half'
               for e in events for p in e.changed_parameters)


def test_bag_holds_run_facts_parameters_and_recording_statistics(live):
    bag, _, _ = live
    with BagReader(bag) as reader:
        records = defaultdict(list)
        for name, data in reader.metadata():
            records[name].append(data)
        log_minus_publish = [m.log_time - m.publish_time for m in
                             reader.raw([names.qualified(names.TORQUE_CMD)])]
    run = records['rip_run'][0]
    assert run['hostname'] and 'rip_bag.recorder_node' in run['command']
    assert len(run['git_revision']) >= 7
    params = {r['node']: r for r in records['rip_params']}
    values = yaml.safe_load(params['/rip/fake_graph']['parameters'])
    assert values['/rip/fake_graph']['ros__parameters']['rate'] == 1000.0
    stats = records['rip_recording'][0]
    assert stats['lost_total'] == '0'
    topics = json.loads(stats['topics'])
    assert topics[names.qualified(names.JOINT_STATES)]['received'] == COUNT
    assert all(0 <= d < 1e9 for d in log_minus_publish)   # receive after publish, ns
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['version'] == 9 and info['message_count'] == reader.message_count


def test_info_shows_the_recorded_rates(live):
    bag, _, _ = live
    result = rip('bag', 'info', str(bag))
    assert result.returncode == 0, result.stderr
    rates = {line.split()[0]: float(line.split()[4]) for line in result.stdout.splitlines()
             if line.startswith('  /rip/')}
    with open(bag / 'live_0.mcap', 'rb') as handle:   # 1 kHz, 100 Hz unless the machine is busy
        times = defaultdict(list)
        for _, channel, message in make_reader(handle).iter_messages():
            times[channel.topic].append(message.log_time)
    for topic in (names.JOINT_STATES, names.diagnostic_topic('y')):
        stamps = times[names.qualified(topic)]
        expected = (len(stamps) - 1) / ((stamps[-1] - stamps[0]) / 1e9)
        assert rates[names.qualified(topic)] == pytest.approx(expected, rel=0.01)


def _payloads(bag):
    found = defaultdict(list)
    with BagReader(bag) as reader:
        for msg in reader.raw():
            found[msg.topic].append(msg.data)
    return found


def test_play_into_a_fresh_recorder_gives_the_same_messages(live, tmp_path):
    bag, _, _ = live
    recorder = start_recorder(tmp_path / 'again', tmp_path)
    try:
        played = rip('bag', 'play', str(bag), '--wait-for-subscribers', '20', timeout=90)
        assert played.returncode == 0, played.stderr
        recorder.send(signal.SIGINT)
        assert recorder.wait(20) == 0, recorder.stderr
    finally:
        recorder.stop()
    first, second = _payloads(bag), _payloads(tmp_path / 'again')
    rip_topics = sorted(t for t in first if t.startswith('/rip/'))
    assert sorted(t for t in second if t.startswith('/rip/')) == rip_topics
    for topic in rip_topics:
        assert second[topic] == first[topic], topic      # same count, same bytes, same order
    assert set(first[names.ROSOUT]) <= set(second[names.ROSOUT])   # plus the live nodes' logs
    counts = three_reader_counts(tmp_path / 'again', tmp_path / 'again' / 'again_0.mcap')
    assert counts[0] == counts[1] == counts[2]


def test_play_selected_topics_from_an_offset_faster_with_clock(live):
    bag, _, _ = live
    topic = names.qualified(names.JOINT_STATES)
    with BagReader(bag) as reader:
        start_ns = reader.start_ns + 500_000_000
        expected = [m.log_time for m in reader.raw([topic]) if m.log_time >= start_ns]
    probe = Probe('bag_play_probe')
    try:
        states = probe.subscribe(JointState, topic, PROBE_QOS)
        clock = probe.subscribe(Clock, names.CLOCK, PROBE_QOS)
        played = rip('bag', 'play', str(bag), '--topics', names.JOINT_STATES, '--start', '0.5',
                      '--rate', '2', '--clock', '50', '--wait-for-subscribers', '20', timeout=60)
        assert played.returncode == 0, played.stderr
        wait_until(lambda: len(probe.snapshot(states)) >= len(expected), 10)
        got, ticks = probe.snapshot(states), probe.snapshot(clock)
    finally:
        probe.close()
    assert len(got) == len(expected), f'{len(got)} of {len(expected)} samples arrived'
    # --rate 2 judged on the player's own clock: its ticks (50 a second of wall time) step
    # through the bag's times 2 x 20 ms at a time (the median: a stalled tick is no rate)
    bag_times = [t.clock.sec * 10**9 + t.clock.nanosec for _, t in ticks]
    assert len(bag_times) >= 5 and bag_times == sorted(bag_times)
    assert statistics.median(np.diff(bag_times)) == pytest.approx(2 * 1e9 / 50, rel=0.25)
    assert expected[0] <= bag_times[0] and bag_times[-1] <= expected[-1] + 100_000_000


def test_subscribe_last_waits_until_the_required_topics_have_matched(tmp_path):
    """The lock-step start gate: the recorder takes joint_states only after torque_cmd."""
    from std_msgs.msg import Float64
    probe = Probe('gate')
    recorder = NodeProcess.python_module(
        'rip_bag.recorder_node', '-o', str(tmp_path / 'gated'), '--subscribe-last',
        names.JOINT_STATES, '--require', names.TORQUE_CMD, log_dir=tmp_path, name='recorder')
    try:
        states = probe.publisher(JointState, names.qualified(names.JOINT_STATES), PROBE_QOS)
        other = probe.publisher(Float64, names.qualified(names.DISTURBANCE), PROBE_QOS)
        assert wait_until(lambda: other.get_subscription_count() == 1, 20), recorder.stderr
        time.sleep(1.0)                             # ten graph scans of the recorder
        assert states.get_subscription_count() == 0
        command = probe.publisher(Float64, names.qualified(names.TORQUE_CMD), PROBE_QOS)
        assert wait_until(lambda: states.get_subscription_count() == 1, 10), recorder.stderr
        assert command.get_subscription_count() == 1
        recorder.send(signal.SIGINT)
        assert recorder.wait(20) == 0, recorder.stderr
        assert '1 required topics matched; subscribing /rip/joint_states' in recorder.stderr
    finally:
        recorder.stop()
        probe.close()
