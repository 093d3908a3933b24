# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""`rip bag analyze` on short and long 1 kHz bags against reading the same bags with `rosbags`.

    python benchmarks/bag_analyze.py [--duration S ...] [--repeat N]
                                     (default: 30 and 600 s, best of 5)

Makes each bag without running ROS for S seconds: a headless closed-loop run of the sim
set-up (rip_controller.closed_loop, ClosedLoopSetup(duration=S)) written with rip_bag's
BagWriter as the lock-step graph would record it - joint_states (effort = the torque applied
before the sample), torque_cmd and reference per sample, controller/mode on change, the seven
diagnostics at 100 Hz, rip_params of the controller - CDR from rclpy.serialization and
rip_msgs.convert. Then times, per bag, `--repeat` times each, alternating:
`rip bag analyze BAG --json` as a user runs it (wall and CPU time of the process, messages
per second over the bag's messages), and rosbags' AnyReader with deserialize of every
message (in this process, rosbags imported before the first). The figures are the best of
the repeats (the least disturbed by other load on the machine; the median is shown too),
and the speedup is rosbags' best over analyze's best, in wall and in CPU time. The floor
(3x in wall time) holds for every bag: on a short one the analyze process's own start-up
is most of its time, on a long one the reading.

The analyze process runs as on an installed system started from a shell: with its bytecode
cached - where PYTHONDONTWRITEBYTECODE is set (as in some sandboxes) every run would
compile rip's modules from source, about a third of its CPU time on a 30 s bag; here the
bytecode goes to a temporary PYTHONPYCACHEPREFIX, written by one untimed run per bag first
(which also reads the bag into the page cache for both readers) - and without the ROS
wheels' re-exec guard this process inherited, so that it starts the interpreter twice as a
shell's `rip` does (the ros_wheels_bootstrapper .pth sets LD_LIBRARY_PATH and re-executes
Python: about 20 ms). Prints measured figures only; the final JSON line holds each bag's
figures under "bags" (in --duration order), the first bag's also at the top level, and
"floor_met" for all of them.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from rclpy.serialization import serialize_message

from rip_bag import layout
from rip_bag.bag_metadata import Topic
from rip_bag.msgdef import message_definition
from rip_bag.runinfo import PARAMS_RECORD, params_record
from rip_bag.writer import BagWriter
from rip_controller.closed_loop import ClosedLoopSetup, run_closed_loop
from rip_controller.reference import ReferenceGenerator
from rip_msgs import names
from rip_msgs.convert import make_float, make_joint_state, make_reference, make_string
from rip_studies.recorded_run import CONTROLLER

START_NS = 1_800_000_000 * 10**9   # stamps and log times start here [ns since the epoch]
LATENCY_NS = 200_000               # receive time - stamp [ns]
DIAGNOSTICS_EVERY = 10             # samples between two diagnostics (100 Hz)
FLOOR = 3.0                        # analyze's speedup over rosbags, wall time [1]


def write_bag(directory: Path, duration: float) -> tuple[int, float]:
    """(messages written, seconds of headless simulation) of the bag at `directory`."""
    setup = ClosedLoopSetup(duration=duration)
    run = run_closed_loop(setup)
    s = run.series
    generator = ReferenceGenerator(setup.reference)
    period_ns = round(1e9 * setup.sensors.sample_period)
    types = {names.JOINT_STATES: 'sensor_msgs/msg/JointState',
             names.TORQUE_CMD: 'std_msgs/msg/Float64',
             names.REFERENCE: 'trajectory_msgs/msg/JointTrajectoryPoint',
             names.MODE: 'std_msgs/msg/String',
             **{names.diagnostic_topic(d): 'std_msgs/msg/Float64' for d in names.DIAGNOSTICS}}
    count = 0
    with BagWriter(layout.new_bag(directory)) as bag:
        channels = {t: bag.add_topic(Topic(names.qualified(t), ty), message_definition(ty))
                    for t, ty in types.items()}
        flat = setup.controller.flat()
        bag.add_metadata(PARAMS_RECORD, params_record(
            CONTROLLER, {**flat, 'autostart': True, 'use_sim_time': True}))

        def put(topic: str, msg, log_ns: int) -> None:
            nonlocal count
            bag.write(channels[topic], serialize_message(msg), log_ns, log_ns)
            count += 1
        mode = None
        applied = 0.0
        for k in range(len(s['time'])):
            stamp = START_NS + k * period_ns
            log_ns = stamp + LATENCY_NS
            t = k * period_ns / 1e9
            put(names.REFERENCE, make_reference(t, *generator.sample(t)), log_ns - 1000)
            put(names.JOINT_STATES, make_joint_state(
                stamp, (s['q1'][k], s['q2'][k], s['dq1'][k], s['dq2'][k]), applied), log_ns)
            put(names.TORQUE_CMD, make_float(s['torque'][k]), log_ns + 1000)
            applied = float(s['torque'][k])
            if s['mode'][k] != mode:
                mode = s['mode'][k]
                put(names.MODE, make_string(names.MODES[int(mode)]), log_ns + 2000)
            if k % DIAGNOSTICS_EVERY == 0:
                for d in names.DIAGNOSTICS:
                    put(names.diagnostic_topic(d), make_float(float(s[d][k])), log_ns + 3000)
    return count, run.wall_time_s


def analyze_run(bag: Path, env: dict) -> tuple[float, float, dict]:
    """(wall s, CPU s, the metrics) of one `rip bag analyze BAG --json` process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    result = subprocess.run([sys.executable, '-m', 'rip_bringup.cli', 'bag', 'analyze',
                             str(bag), '--json'], capture_output=True, text=True, env=env)
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if result.returncode != 0:
        raise RuntimeError(f'rip bag analyze failed:\n{result.stderr}')
    cpu = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
    return wall, cpu, json.loads(result.stdout)


def rosbags_run(bag: Path) -> tuple[float, float, int, int]:
    """(wall s, CPU s, messages, refused) of one rosbags_read."""
    started, cpu = time.perf_counter(), time.process_time()
    read, refused = rosbags_read(bag)
    return time.perf_counter() - started, time.process_time() - cpu, read, refused


def rosbags_read(directory: Path) -> tuple[int, int]:
    """(messages read and deserialized by rosbags' AnyReader, of which it refused after
    decoding for trailing bytes). rclpy's serialize_message pads a JointTrajectoryPoint
    to 68 bytes where the graph's messages have 64; rosbags decodes it, then raises
    'CDR message size mismatch' - the work is done, the message is counted as refused."""
    from rosbags.highlevel import AnyReader, AnyReaderError
    n = refused = 0
    with AnyReader([directory]) as reader:
        for connection, _, raw in reader.messages():
            try:
                reader.deserialize(raw, connection.msgtype)
            except AnyReaderError:
                refused += 1
            n += 1
    return n, refused


def measure(bag: Path, duration: float, repeat: int, env: dict) -> dict:
    """Make a bag of `duration` s at `bag`, time both readers on it; print, return the figures."""
    started = time.perf_counter()
    count, sim_wall = write_bag(bag, duration)
    made = time.perf_counter() - started
    size = (bag / f'{bag.name}_0.mcap').stat().st_size
    print(f'bag: {duration:g} s at 1 kHz, {count} messages, {size / 2**20:.1f} MiB, '
          f'made in {made:.1f} s (headless simulation {sim_wall:.1f} s)')
    analyze_run(bag, env)                               # bytecode and page cache
    analyze, plain = [], []
    for _ in range(repeat):
        analyze.append(analyze_run(bag, env))
        plain.append(rosbags_run(bag))
    metrics = analyze[-1][2]
    read, refused = plain[-1][2:]
    best = {'analyze_s': min(r[0] for r in analyze),
            'analyze_cpu_s': min(r[1] for r in analyze),
            'rosbags_s': min(r[0] for r in plain), 'rosbags_cpu_s': min(r[1] for r in plain)}
    median = {'analyze_s': statistics.median(r[0] for r in analyze),
              'rosbags_s': statistics.median(r[0] for r in plain)}
    speedup = best['rosbags_s'] / best['analyze_s']
    cpu_speedup = best['rosbags_cpu_s'] / best['analyze_cpu_s']
    print(f'  rip bag analyze: {best["analyze_s"]:.3f} s wall '
          f'(median {median["analyze_s"]:.3f}), '
          f'{best["analyze_cpu_s"]:.3f} s CPU, {count / best["analyze_s"]:,.0f} messages/s '
          f'(samples {metrics["loop_timing"]["samples"]}, rms_e1 '
          f'{metrics["rms_e1_rad"]:.4f} rad)')
    print(f'  rosbags AnyReader + deserialize: {best["rosbags_s"]:.3f} s wall (median '
          f'{median["rosbags_s"]:.3f}), {best["rosbags_cpu_s"]:.3f} s CPU, '
          f'{read / best["rosbags_s"]:,.0f} messages/s ({read} messages, {refused} refused '
          f'for trailing padding)')
    print(f'  best of {repeat}: rip bag analyze {speedup:.1f}x faster in wall time, '
          f'{cpu_speedup:.1f}x in CPU time (floor 3x); load average '
          f'{os.getloadavg()[0]:.2f}')
    return {'duration_s': duration, 'messages': count, 'bag_mib': size / 2**20,
            'made_s': made, 'repeat': repeat, **best,
            'analyze_median_s': median['analyze_s'], 'rosbags_median_s': median['rosbags_s'],
            'analyze_messages_per_s': count / best['analyze_s'],
            'rosbags_messages_per_s': read / best['rosbags_s'],
            'rosbags_refused': refused, 'speedup': speedup, 'cpu_speedup': cpu_speedup,
            'floor_met': speedup >= FLOOR, 'samples': metrics['loop_timing']['samples'],
            'rms_e1_rad': metrics['rms_e1_rad'], 'load_average': os.getloadavg()[0]}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--duration', type=float, nargs='+', default=[30.0, 600.0],
                        metavar='S', help='simulated seconds of each bag')
    parser.add_argument('--repeat', type=int, default=5, help='timed runs of each reader')
    args = parser.parse_args()
    from rosbags.highlevel import AnyReader  # noqa: F401  imported before the first timing
    with tempfile.TemporaryDirectory() as tmp:
        env = {k: v for k, v in os.environ.items()
               if k not in ('PYTHONDONTWRITEBYTECODE', '_ROS_WHEELS_BOOTSTRAP_COMPLETE')}
        env['PYTHONPYCACHEPREFIX'] = str(Path(tmp) / 'pycache')
        bags = [measure(Path(tmp) / f'bag{k}', duration, args.repeat, env)
                for k, duration in enumerate(args.duration)]
        print(f'floor {FLOOR:g}x met on {sum(b["floor_met"] for b in bags)} of {len(bags)} '
              'bags')
        print(json.dumps({'benchmark': 'bag_analyze', **bags[0], 'bags': bags,
                          'floor_met': all(b['floor_met'] for b in bags)}))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
