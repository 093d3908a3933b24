# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Recording at 1 kHz: messages lost (floor: none) and the recorder's CPU share.

    python benchmarks/bag_record.py [--duration S] [--rate HZ]     (default 10 s, 1000 Hz)

Starts the recorder (`python -m rip_bag.recorder_node`) and tests/fake_graph.py --all as
separate processes - joint_states, torque_cmd, reference, disturbance and the seven
controller diagnostics at HZ, plus the latched mode and fault - for S seconds, stops the
recorder with SIGINT and reads the bag back. Prints per-topic published / recorded counts,
the recorder's CPU share while the graph published (utime + stime from /proc/<pid>/stat over
wall time, in % of one core), its longest flush pause and the largest receive latency; the
same figures as a final JSON line.
The issue's figure is --duration 60. Uses LOCALHOST discovery and a domain id of its own.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from rip_bag.reader import BagReader

ROOT = Path(__file__).resolve().parents[1]
CLOCK_TICKS = os.sysconf('SC_CLK_TCK')


def cpu_seconds(pid: int) -> float:
    """utime + stime of a process, s (fields 14 and 15 of /proc/<pid>/stat)."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS


def read_events(stream):
    for line in stream:
        if line.startswith('{'):
            yield json.loads(line)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--duration', type=float, default=10.0)
    parser.add_argument('--rate', type=float, default=1000.0)
    args = parser.parse_args()
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONUNBUFFERED='1')
    env.setdefault('ROS_DOMAIN_ID', str(150 + os.getpid() % 80))
    count = int(args.duration * args.rate)
    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / 'bench'
        recorder = subprocess.Popen([sys.executable, '-m', 'rip_bag.recorder_node', '-o', str(bag)],
                                    env=env, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                    text=True)
        graph = subprocess.Popen([sys.executable, str(ROOT / 'tests' / 'fake_graph.py'),
                                  '--all', '--count', str(count), '--rate', str(args.rate)],
                                 env=env, stdout=subprocess.PIPE, text=True)
        events = read_events(graph.stdout)
        start = next(events)
        if start['event'] != 'start':
            print(f'fake graph failed: {start}')
            recorder.kill()
            return 1
        wall0, cpu0 = time.monotonic(), cpu_seconds(recorder.pid)
        graph_cpu0 = cpu_seconds(graph.pid)
        next(events)   # published
        wall1, cpu1 = time.monotonic(), cpu_seconds(recorder.pid)
        graph_cpu1 = cpu_seconds(graph.pid)
        done = next(events)
        graph.wait(30)
        recorder.send_signal(signal.SIGINT)
        recorder.communicate(timeout=30)
        with BagReader(bag) as reader:
            recorded = {name: t.message_count for name, t in reader.topics.items()}
            stats = dict(reader.metadata())['rip_recording']
            size = reader.file_size
    published = done['counts']
    wall = wall1 - wall0
    lost = {t: n - recorded.get(t, 0) for t, n in published.items()}
    latency = max(v['max_latency_ns'] for t, v in json.loads(stats['topics']).items()
                  if t.startswith('/rip/') and 'mode' not in t and 'fault' not in t)
    total = sum(published.values())
    print(f'recording benchmark: {len(published)} topics at {args.rate:g} Hz for '
          f'{args.duration:g} s ({total} messages, {total / wall:.0f} msg/s), measured now')
    for topic in sorted(published):
        print(f'  {topic:<26} published {published[topic]:>7}  recorded '
              f'{recorded.get(topic, 0):>7}  lost {lost[topic]}')
    print(f'  messages lost            {sum(lost.values())}   (floor: 0)')
    print(f'  recorder CPU             {100 * (cpu1 - cpu0) / wall:.1f} % of one core '
          f'(publisher process {100 * (graph_cpu1 - graph_cpu0) / wall:.1f} %)')
    print(f'  recorder per message     {1e6 * (cpu1 - cpu0) / total:.1f} us CPU')
    print(f'  longest flush pause      {float(stats["max_flush_ms"]):.1f} ms; '
          f'max receive latency {latency / 1e6:.1f} ms; lost by sequence gaps '
          f'{stats["lost_total"]}')
    print(f'  bag size                 {size / 2**20:.1f} MiB ({size / wall / 2**20:.2f} MiB/s)')
    print(json.dumps({'benchmark': 'bag_record', 'rate_hz': args.rate,
                      'duration_s': args.duration, 'messages': total,
                      'messages_per_s': total / wall, 'lost': sum(lost.values()),
                      'lost_by_topic': lost, 'recorder_cpu_percent': 100 * (cpu1 - cpu0) / wall,
                      'publisher_cpu_percent': 100 * (graph_cpu1 - graph_cpu0) / wall,
                      'recorder_us_per_message': 1e6 * (cpu1 - cpu0) / total,
                      'max_flush_ms': float(stats['max_flush_ms']),
                      'max_latency_ms': latency / 1e6, 'lost_by_sequence': int(stats['lost_total']),
                      'bag_mib': size / 2**20}))
    return 0 if sum(lost.values()) == 0 else 1


if __name__ == '__main__':
    sys.exit(main())
