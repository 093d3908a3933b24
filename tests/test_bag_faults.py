# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The recorder under faults: SIGKILL mid-run then `rip bag recover` (the bag opens in all
three readers and holds every sample up to about one second before the kill), and a recorder
frozen for a second (SIGSTOP), whose losses it must count exactly: what the publishers' short
queues dropped while it was frozen (how much depends on the middleware's buffering and on the
machine's load), plus what it recorded, is what was published."""

import json
import os
import signal
import time

from bag_checks import (rip, rosbags_decoded, start_fake_graph, start_recorder,
                        three_reader_counts, wait_event)
from rip_bag.reader import BagReader
from rip_msgs import names

PERIOD_NS = 1_000_000    # fake graph at 1 kHz
KILL_AFTER_S = 1.8


def test_killed_recording_is_recovered_up_to_a_second_before_the_kill(tmp_path):
    bag = tmp_path / 'killed'
    recorder = start_recorder(bag, tmp_path)
    graph = start_fake_graph(tmp_path, '--count', '3000', '--ack-timeout', '0.5', '--depth', '200')
    try:
        start_ns = wait_event(graph, 'start', 60)['start_ns']
        time.sleep(max(0.0, (start_ns - time.time_ns()) / 1e9 + KILL_AFTER_S))
        kill_ns = time.time_ns()
        os.kill(recorder.proc.pid, signal.SIGKILL)
        assert recorder.wait(10) == -signal.SIGKILL
        wait_event(graph, 'done', 30)
    finally:
        graph.stop()
        recorder.stop()
    assert not (bag / 'metadata.yaml').exists()
    info = rip('bag', 'info', str(bag))
    assert info.returncode == 2 and 'rip bag recover' in info.stderr

    result = rip('bag', 'recover', str(bag))
    assert result.returncode == 0, result.stderr
    assert 'kept:' in result.stdout and (bag / 'metadata.yaml').is_file()

    counts = three_reader_counts(bag, bag / 'killed_0.mcap')
    assert counts[0] == counts[1] == counts[2]
    states = rosbags_decoded(bag)[names.qualified(names.JOINT_STATES)]
    samples = [((m.header.stamp.sec * 10**9 + m.header.stamp.nanosec) - start_ns) // PERIOD_NS
               for m in states]
    assert samples == list(range(len(samples)))           # from the first one, no gap
    assert len(samples) >= (kill_ns - 1_000_000_000 - start_ns) // PERIOD_NS
    assert len(samples) <= (kill_ns - start_ns) // PERIOD_NS + 50
    assert counts[0][names.qualified(names.TORQUE_CMD)] >= len(samples) - 50


def test_a_frozen_recorder_counts_every_message_it_lost(tmp_path):
    bag = tmp_path / 'frozen'
    recorder = start_recorder(bag, tmp_path)
    graph = start_fake_graph(tmp_path, '--count', '3000', '--ack-timeout', '5', '--depth', '100')
    try:
        start_ns = wait_event(graph, 'start', 60)['start_ns']
        time.sleep(max(0.0, (start_ns - time.time_ns()) / 1e9 + 0.8))
        stop_ns = time.time_ns()
        recorder.send(signal.SIGSTOP)       # the publishers' 100-sample queues overflow
        time.sleep(1.0)
        recorder.send(signal.SIGCONT)
        published = wait_event(graph, 'done', 30)
        assert stop_ns < published['end_ns'] - 1e9, 'test too late: stopped after publishing'
        published = published['counts']
        recorder.send(signal.SIGINT)
        assert recorder.wait(20) == 0, recorder.stderr
        log = recorder.stderr
    finally:
        graph.stop()
        recorder.stop()
    assert 'lost' in log
    with BagReader(bag) as reader:
        stats = json.loads(dict(reader.metadata())['rip_recording']['topics'])
        counts = {name: topic.message_count for name, topic in reader.topics.items()}
    for topic in (names.JOINT_STATES, names.TORQUE_CMD, names.REFERENCE):
        name = names.qualified(topic)
        assert counts[name] + stats[name]['lost'] == published[name] == 3000, stats[name]
    assert sum(stats[names.qualified(t)]['lost'] for t in (names.JOINT_STATES, names.TORQUE_CMD,
                                                           names.REFERENCE)) > 0
