# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Helpers of the bag tests: three independent readers, and the recorder / fake graph processes.

The readers share no code with rip_bag: the `mcap` reader (raw records), mcap-ros2-support's
decoder (CDR decoded with the bag's own schema text) and the `rosbags` library (AnyReader on
the bag directory, its own typestore built from the bag's definitions).
"""

from __future__ import annotations

import json
import subprocess
import sys
from collections import Counter, defaultdict
from pathlib import Path

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from node_processes import NodeProcess, ros_env, wait_until

TESTS = Path(__file__).resolve().parent
FAKE_GRAPH = TESTS / 'fake_graph.py'
FIXTURE = TESTS / 'fixtures' / 'small_run'


def mcap_counts(mcap: Path) -> Counter:
    """Messages per topic, read with mcap.reader.make_reader (index and CRCs checked)."""
    with open(mcap, 'rb') as handle:
        reader = make_reader(handle, validate_crcs=True)
        return Counter(channel.topic for _, channel, _ in reader.iter_messages())


def mcap_ros2_decoded(mcap: Path) -> dict[str, list]:
    """Every message decoded by mcap_ros2's DecoderFactory, per topic, in log-time order."""
    decoded = defaultdict(list)
    with open(mcap, 'rb') as handle:
        reader = make_reader(handle, decoder_factories=[DecoderFactory()])
        for _, channel, _, msg in reader.iter_decoded_messages():
            decoded[channel.topic].append(msg)
    return decoded


def rosbags_decoded(bag_dir: Path) -> dict[str, list]:
    """Every message deserialized by rosbags' AnyReader on the bag directory, per topic."""
    decoded = defaultdict(list)
    with AnyReader([Path(bag_dir)]) as reader:
        for connection, _, raw in reader.messages():
            decoded[connection.topic].append(reader.deserialize(raw, connection.msgtype))
    return decoded


def three_reader_counts(bag_dir: Path, mcap: Path) -> tuple[Counter, Counter, Counter]:
    """(mcap, mcap_ros2, rosbags) message counts per topic; every message decoded."""
    return (mcap_counts(mcap),
            Counter({t: len(m) for t, m in mcap_ros2_decoded(mcap).items()}),
            Counter({t: len(m) for t, m in rosbags_decoded(bag_dir).items()}))


def start_recorder(bag_dir: Path, log_dir: Path, name: str = 'recorder') -> NodeProcess:
    return NodeProcess.python_module('rip_bag.recorder_node', '-o', str(bag_dir),
                                     log_dir=log_dir, name=name)


def start_fake_graph(log_dir: Path, *args: str, name: str = 'fake_graph') -> NodeProcess:
    return NodeProcess([sys.executable, str(FAKE_GRAPH), *args], log_dir, name)


def events(proc: NodeProcess) -> dict[str, dict]:
    """The fake graph's JSON events so far, by name."""
    found = {}
    for line in proc.stdout.splitlines():
        if line.startswith('{'):
            event = json.loads(line)
            found[event['event']] = event
    return found


def wait_event(proc: NodeProcess, name: str, timeout: float) -> dict:
    assert wait_until(lambda: name in events(proc) or proc.proc.poll() is not None, timeout), \
        f'no {name} event from {proc.name}: {proc.stdout}\n{proc.stderr}'
    found = events(proc)
    assert name in found, f'{proc.name} ended without {name}: {proc.stdout}\n{proc.stderr}'
    return found[name]


def rip(*args: str, timeout: float = 60) -> subprocess.CompletedProcess:
    """The rip command as a user runs it (LOCALHOST discovery, the run's domain id)."""
    return subprocess.run([sys.executable, '-m', 'rip_bringup.cli', *args], capture_output=True,
                          text=True, timeout=timeout, env=ros_env())
