# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Closed loop over ROS in real time: command latency and misses at 1000, 500 and 250 Hz.

Runs plant, reference and controller as separate processes (real DDS, LOCALHOST discovery,
a domain of its own) for --duration seconds per configuration and prints what the plant
measured (rip_sim.loop_timing): per state sample, the time from its publication to the
first torque_cmd that arrived after it and before the next sample (p50 / p99 / max), the
fraction of samples without such a command (misses), windows with more than one command
(the bound on misattributed late answers), the plant's tick lateness and overruns, and the
CPU time each node used. The first second after the controller's first command is left
out (timing_warmup). Each configuration lists its executor (RIP_EXECUTOR) and the QoS of
rip_msgs.qos in use.

    python benchmarks/graph_latency.py [--duration 60] [--rates 1000 500 250]
                                       [--executors events single] [--record]
                                       [--compose] [--reference-rate HZ] [--profile DIR]
    python benchmarks/graph_latency.py --live [--repeats 3] [--duration 60] [--domain N]

--live: at the first rate, alternately without and with the live view (rip_live.live_node
as a fourth process on a free port, with a plain WebSocket client subscribed to every
channel, as the Foxglove app would be), --repeats times each, so the difference can be
set against the run-to-run spread; adds the live node's CPU, the live node's and the plant's
CPU time per sample the plant published (us; less sensitive to the machine's load than the
timing figures) and the messages the client got.
--compose: plant, reference and controller in one process with one executor
(rip_bringup.compose, what `rip launch sim --compose` runs); its CPU is the three together.
--record: the recorder (rip_bag.recorder_node) records every topic into a temporary bag
meanwhile, as a real run would; its CPU is listed on its own, outside the three nodes' sum.
--profile DIR: every node runs under cProfile over the measured duration, CPU time of its
Python thread (DIR/<node>-<rate>.prof; slower, so its timing figures are not the loop's),
and the top functions by own CPU time are printed.
CPU is also split by thread: the node's Python thread (its callbacks and rclpy) against the
middleware's threads (DDS transport and events), from /proc/<pid>/task.
Scheduling as `rip launch` in real time: the loop's processes under SCHED_FIFO where the
system permits it (--rt-priority N sets the priority, 0 the default scheduler) and holding
a CPU wake-up latency request of 0 us (idle CPUs poll; --cpu-latency-us N or off); the
recorder and the live view neither; each row names the processes that got each.
The last line is JSON.
Floors (with --record, 60 s): at 1 kHz misses <= 0.1 %, p99 <= 0.5 ms, plant + reference +
controller <= 60 % of one core; at 500 Hz misses <= 0.05 %. Timing figures are only
meaningful on a quiet machine: run it when nothing else is; CPU per node much less so.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import yaml

from rip_bringup.launch import COMPOSE_MODULE, loop_scheduling
from rip_controller.reference_node import REAL_TIME_RATE
from rip_core import transport
from rip_core.scheduling import (CPU_LATENCY_ENV, OVERRIDE_OF, PRIORITY_ENV, holds_cpu_latency,
                                 scheduling_from)
from rip_msgs import names
from rip_msgs.qos import CONTROL_PUB_QOS, CONTROL_SUB_QOS

# what the nodes run with: the caller's discovery range, else LOCALHOST
DISCOVERY = os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
NODES = (('plant', 'rip_sim.plant_node'), ('reference', 'rip_controller.reference_node'),
         ('controller', 'rip_controller.controller_node'))
RECORDER = ('recorder', 'rip_bag.recorder_node')
COMPOSED = ('composed', COMPOSE_MODULE)   # --compose: NODES in one process
START_S = 4.0   # start-up allowance before the measured duration
PROFILE_TOP = 12   # functions printed per node with --profile
# A node under cProfile counting the CPU time of its Python thread (not the waits), from the
# SIGUSR1 sent at the start of the measured duration (start-up and compilation left out).
PROFILED = """import cProfile, runpy, signal, time
profiler = cProfile.Profile(time.thread_time)
signal.signal(signal.SIGUSR1, lambda *_: profiler.enable())
try:
    runpy.run_module('{module}', run_name='__main__')
except SystemExit:
    pass
finally:
    profiler.disable()
    profiler.dump_stats('{path}')
"""


def cpu_seconds(pid: int, tid: int | None = None) -> float:
    path = f'/proc/{pid}/stat' if tid is None else f'/proc/{pid}/task/{tid}/stat'
    with open(path) as f:
        fields = f.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


LIVE = ('live', 'rip_live.live_node')


class Viewer:
    """A WebSocket client subscribed to every channel of the live view, reading in a thread."""

    def __init__(self, proc: subprocess.Popen) -> None:
        sys.path.insert(0, str(Path(__file__).resolve().parent.parent / 'tests'))
        from foxglove_ws import FoxgloveClient
        port = None
        deadline = time.monotonic() + 20.0
        while port is None and time.monotonic() < deadline:
            m = re.search(r'serving the live view on ws://[^:]+:(\d+)', proc.stderr.readline())
            port = int(m.group(1)) if m else None
        if port is None:
            raise SystemExit('the live node did not report its port')
        threading.Thread(target=lambda: [None for _ in proc.stderr], daemon=True).start()
        self.client = FoxgloveClient(port)
        self.received = 0
        self.running = True
        self.thread = threading.Thread(target=self._read, daemon=True)
        self.thread.start()

    def _read(self) -> None:
        subscribed = False
        while self.running:
            for m in self.client.collect(0.5):
                if isinstance(m, dict) and m.get('op') == 'advertise' and not subscribed:
                    self.client.subscribe([c['id'] for c in m['channels']])
                    subscribed = True
                elif isinstance(m, bytes):
                    self.received += 1

    def close(self) -> int:
        self.running = False
        self.thread.join(2.0)
        self.client.close()
        return self.received


def run_config(rate: float, executor: str, duration: float, domain: int,
               live: bool = False, record: bool = False, profile: Path | None = None,
               reference_rate: float | None = None, compose: bool = False) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        report = Path(tmp) / 'timing.json'
        env = dict(os.environ, RIP_EXECUTOR=executor, ROS_DOMAIN_ID=str(domain),
                   ROS_AUTOMATIC_DISCOVERY_RANGE=DISCOVERY)
        params = {'plant': [f'sample_rate:={rate}', f'timing_report:={report}'],
                  'reference': [f'rate:={reference_rate or rate}'], 'controller': []}
        params['live'] = ['port:=0']
        params['recorder'] = []
        nodes = NODES + ((LIVE,) if live else ()) + ((RECORDER,) if record else ())
        if compose:   # the three in one process; their parameters by node (a -p sets all)
            composed = Path(tmp) / 'composed.yaml'
            composed.write_text(json.dumps({f'{names.NAMESPACE}/{name}': {'ros__parameters': {
                k: yaml.safe_load(v) for k, v in (p.split(':=', 1) for p in params[name])}}
                for name, _ in NODES}))
            params[COMPOSED[0]] = []
            nodes = (COMPOSED,) + nodes[len(NODES):]

        def command(name, module):
            profiled = profile is not None and name in dict(NODES)
            run = (['-c', PROFILED.format(module=module,
                                          path=profile / f'{name}-{rate:g}.prof')]
                   if profiled else ['-m', module])
            options = ['-o', str(Path(tmp) / 'bag')] if name == 'recorder' else []
            if name == COMPOSED[0]:
                return [sys.executable, '-m', module, *(m for _, m in NODES), '--ros-args',
                        '--params-file', str(composed)]
            return [sys.executable, *run, *options, '--ros-args',
                    *sum((['-p', p] for p in params[name]), [])]

        procs = {name: subprocess.Popen(command(name, module), env=env,
                                        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                        text=True, start_new_session=True)
                 for name, module in nodes}
        viewer = Viewer(procs['live']) if live else None
        time.sleep(START_S)
        if profile is not None:
            for name in set(procs) & set(dict(NODES)):
                procs[name].send_signal(signal.SIGUSR1)
        fifo = sorted(n for n, p in procs.items()
                      if os.sched_getscheduler(p.pid) == os.SCHED_FIFO)   # as granted
        latency = sorted(n for n, p in procs.items() if holds_cpu_latency(p.pid))
        cpu0 = {n: cpu_seconds(p.pid) for n, p in procs.items()}
        main0 = {n: cpu_seconds(p.pid, p.pid) for n, p in procs.items()}
        received0 = viewer.received if viewer else 0
        load0 = os.getloadavg()[0]
        time.sleep(duration)
        cpu = {n: (cpu_seconds(p.pid) - cpu0[n]) / duration for n, p in procs.items()}
        main_thread = {n: (cpu_seconds(p.pid, p.pid) - main0[n]) / duration
                       for n, p in procs.items()}
        received = (viewer.close() - received0) if viewer else 0
        for p in procs.values():
            p.send_signal(signal.SIGINT)
        for name, p in procs.items():
            _, err = p.communicate(timeout=20)
            if p.returncode != 0:
                raise SystemExit(f'{name} exited with {p.returncode}:\n{err[-2000:]}')
        summary = json.loads(report.read_text())
    summary['cpu'] = cpu
    summary['cpu_main_thread'] = main_thread
    summary['sched_fifo'] = fifo
    summary['cpu_latency_held'] = latency
    summary['load'] = (load0, os.getloadavg()[0])
    summary['viewer_messages_per_s'] = received / duration
    return summary


def print_profiles(directory: Path) -> None:
    """Print the top functions by own time of each node's cProfile stats."""
    import pstats
    for path in sorted(directory.glob('*.prof')):
        stats = pstats.Stats(str(path))
        print(f'--- {path.stem}: {stats.total_tt:.2f} s CPU of the Python thread')
        rows = sorted(stats.stats.items(), key=lambda item: -item[1][2])[:PROFILE_TOP]
        for (file, line, function), (_, calls, own, cumulative, _) in rows:
            print(f'{own:8.2f} s own {cumulative:8.2f} s cum {calls:9d} calls  '
                  f'{Path(file).name}:{line} {function}')


def ms(value) -> str:
    return '-' if value is None else f'{value * 1e3:.3f}'


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--duration', type=float, default=60.0, help='seconds per configuration')
    parser.add_argument('--rates', type=float, nargs='+', default=[1000.0, 500.0, 250.0])
    parser.add_argument('--executors', nargs='+', default=['events', 'single'],
                        help='events and/or single; the second and later run at the first '
                             'rate only, for comparison')
    parser.add_argument('--live', action='store_true',
                        help='compare without / with the live view at the first rate')
    parser.add_argument('--repeats', type=int, default=1,
                        help='with --live: runs of each configuration (alternating)')
    parser.add_argument('--domain', type=int, default=None,
                        help='ROS_DOMAIN_ID of every run (default: one of 40-89 per run)')
    parser.add_argument('--reference-rate', type=float, default=REAL_TIME_RATE, metavar='HZ',
                        help='the reference node\'s rate (default: its own, %(default)g); '
                             '0 = the loop\'s rate (one point per sample)')
    parser.add_argument('--compose', action='store_true',
                        help='plant, reference and controller in one process '
                             '(rip_bringup.compose, as `rip launch sim --compose`)')
    parser.add_argument('--record', action='store_true',
                        help='run the recorder too (every topic, into a temporary bag)')
    parser.add_argument('--profile', type=Path, metavar='DIR',
                        help='run the nodes under cProfile, stats into DIR')
    parser.add_argument('--rt-priority', type=int, metavar='N',
                        help='run the loop\'s processes under SCHED_FIFO at priority N, 0 = '
                             'the default scheduler (RIP_RT_PRIORITY; the recorder and the '
                             'live view keep the default scheduler); default: as `rip launch` '
                             'in real time')
    parser.add_argument('--cpu-latency-us', metavar='N',
                        help='the CPU wake-up latency the loop\'s processes hold (us; off: no '
                             'request; RIP_CPU_LATENCY_US); default: as `rip launch` in real '
                             'time')
    args = parser.parse_args()
    if args.rt_priority is not None:
        os.environ[PRIORITY_ENV] = str(args.rt_priority)
    if args.cpu_latency_us is not None:
        os.environ[CPU_LATENCY_ENV] = args.cpu_latency_us
    scheduling, passed = loop_scheduling(os.environ, lockstep=False)
    for name, value in passed.items():   # what the launch passes as parameters, as overrides
        os.environ[OVERRIDE_OF[name]] = str(value)
    wanted, _ = scheduling_from({}, os.environ)   # asked for; FIFO lists the granted
    if args.profile is not None:
        args.profile.mkdir(parents=True, exist_ok=True)
    if args.live:
        configs = [(args.rates[0], args.executors[0], live)
                   for _ in range(args.repeats) for live in (False, True)]
    else:
        configs = [(r, args.executors[0], False) for r in args.rates]
        configs += [(args.rates[0], e, False) for e in args.executors[1:]]
    print(f'closed loop over ROS, real time, {args.duration:g} s per configuration, '
          f'{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f} at start')
    print(f'scheduling: {scheduling}; the recorder and the live view the default')
    print(f'reference node at {args.reference_rate:g} Hz' if args.reference_rate
          else 'reference node at the loop\'s rate')
    print(f'QoS: joint_states/torque_cmd/reference publishers {CONTROL_PUB_QOS.reliability.name} '
          f'KEEP_LAST {CONTROL_PUB_QOS.depth}, subscribers {CONTROL_SUB_QOS.reliability.name} '
          f'KEEP_LAST {CONTROL_SUB_QOS.depth}; DDS: '
          f'{transport.describe({**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": DISCOVERY})} '
          f'(RIP_TRANSPORT=shm: rmw_fastrtps\'s shared memory and UDP)')
    header = (f'{"rate Hz":>8} {"executor":>8} {"samples":>8} {"p50 ms":>8} {"p99 ms":>8} '
              f'{"max ms":>8} {"misses %":>9} {"extra":>6} {"tick p99":>9} {"overruns":>8}  '
              'CPU plant/reference/controller (Python thread)'
              + ('  recorder' if args.record else '')
              + ('  live  us/sample live/plant  load  msgs/s' if args.live else ''))
    print(header)
    results = []
    for i, (rate, executor, live) in enumerate(configs):
        domain = args.domain if args.domain is not None else 40 + (os.getpid() + i) % 50
        s = run_config(rate, executor, args.duration, domain, live, args.record, args.profile,
                       args.reference_rate, args.compose)
        lat, tick = s['latency_s'], s['tick_lateness_s']
        loop = [COMPOSED[0]] if args.compose else [n for n, _ in NODES]
        cpu = ('/'.join(f'{s["cpu"][n] * 100:.0f}%' for n in loop)
               + (' in one process' if args.compose else '')
               + ' (' + '/'.join(f'{s["cpu_main_thread"][n] * 100:.0f}%' for n in loop)
               + ')' + (f'  {s["cpu"]["recorder"] * 100:.0f}%' if args.record else ''))
        # CPU time per published sample (the timing counts them over about the measured time)
        per_sample = {n: c * args.duration / max(1, s['samples']) * 1e6
                      for n, c in s['cpu'].items()}
        extra = (f'  {s["cpu"].get("live", 0.0) * 100:4.1f}% '
                 f'{per_sample.get("live", 0.0):6.1f} / {per_sample.get("plant", 0.0):5.1f}  '
                 f'{s["load"][0]:5.2f} {s["viewer_messages_per_s"]:6.0f}' if args.live else '')
        print(f'{rate:8.0f} {executor:>8} {s["samples"]:8d} {ms(lat["p50"]):>8} '
              f'{ms(lat["p99"]):>8} {ms(lat["max"]):>8} {s["miss_fraction"] * 100:9.3f} '
              f'{s["extra_commands"]:6d} {ms(tick["p99"]):>9} {s["overruns"]:8d}  {cpu}'
              + (' live' if live else '') + extra
              + (f'  FIFO: {",".join(s["sched_fifo"])}' if s['sched_fifo'] else '')
              + (f'  latency: {",".join(s["cpu_latency_held"])}' if s['cpu_latency_held']
                 else ''), flush=True)
        results.append({'rate': rate, 'reference_rate': args.reference_rate or rate,
                        'executor': executor, 'live': live,
                        'p50_ms': lat['p50'] * 1e3, 'p99_ms': lat['p99'] * 1e3,
                        'max_ms': lat['max'] * 1e3, 'miss_percent': s['miss_fraction'] * 100,
                        'samples': s['samples'], 'cpu_us_per_sample': per_sample,
                        'cpu': s['cpu'], 'cpu_main_thread': s['cpu_main_thread'],
                        'cpu_loop_nodes': sum(s['cpu'][n] for n in loop),
                        'sched_fifo': s['sched_fifo'],
                        'cpu_latency_held': s['cpu_latency_held'],
                        'record': args.record, 'compose': args.compose, 'load': s['load'],
                        'viewer_messages_per_s': s['viewer_messages_per_s']})
    if args.profile is not None:
        print_profiles(args.profile)
    print(f'load average {os.getloadavg()[0]:.2f} at the end')
    print(json.dumps({'duration_s': args.duration, 'cpus': os.cpu_count(),
                      'rt_priority': wanted.realtime_priority or None,
                      'cpu_latency_us': (wanted.cpu_latency_us if wanted.cpu_latency_us >= 0
                                         else None),
                      'runs': results}))


if __name__ == '__main__':
    main()
