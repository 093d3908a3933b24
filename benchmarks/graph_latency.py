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
                                       [--executors events single]
    python benchmarks/graph_latency.py --live [--repeats 3] [--duration 60] [--domain N]

--live: at the first rate, alternately without and with the live view (rip_live.live_node
as a fourth process on a free port, with a plain WebSocket client subscribed to every
channel, as the Foxglove app would be), --repeats times each, so the difference can be
set against the run-to-run spread; adds the live node's CPU and the messages the client got.
The last line is JSON.
Floors at 1 kHz: p99 <= 1 ms, misses <= 0.5 %. Timing figures are only meaningful on a
quiet machine: run it when nothing else is.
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

from rip_msgs.qos import CONTROL_PUB_QOS, CONTROL_SUB_QOS

NODES = (('plant', 'rip_sim.plant_node'), ('reference', 'rip_controller.reference_node'),
         ('controller', 'rip_controller.controller_node'))
START_S = 4.0   # start-up allowance before the measured duration


def cpu_seconds(pid: int) -> float:
    with open(f'/proc/{pid}/stat') as f:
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
               live: bool = False) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        report = Path(tmp) / 'timing.json'
        env = dict(os.environ, RIP_EXECUTOR=executor, ROS_DOMAIN_ID=str(domain),
                   ROS_AUTOMATIC_DISCOVERY_RANGE=os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE',
                                                                'LOCALHOST'))
        params = {'plant': [f'sample_rate:={rate}', f'timing_report:={report}'],
                  'reference': [f'rate:={rate}'], 'controller': []}
        params['live'] = ['port:=0']
        nodes = NODES + ((LIVE,) if live else ())
        procs = {name: subprocess.Popen([sys.executable, '-m', module, '--ros-args',
                                         *sum((['-p', p] for p in params[name]), [])],
                                        env=env, stdout=subprocess.DEVNULL,
                                        stderr=subprocess.PIPE, text=True,
                                        start_new_session=True)
                 for name, module in nodes}
        viewer = Viewer(procs['live']) if live else None
        time.sleep(START_S)
        cpu0 = {n: cpu_seconds(p.pid) for n, p in procs.items()}
        received0 = viewer.received if viewer else 0
        load0 = os.getloadavg()[0]
        time.sleep(duration)
        cpu = {n: (cpu_seconds(p.pid) - cpu0[n]) / duration for n, p in procs.items()}
        received = (viewer.close() - received0) if viewer else 0
        for p in procs.values():
            p.send_signal(signal.SIGINT)
        for name, p in procs.items():
            _, err = p.communicate(timeout=20)
            if p.returncode != 0:
                raise SystemExit(f'{name} exited with {p.returncode}:\n{err[-2000:]}')
        summary = json.loads(report.read_text())
    summary['cpu'] = cpu
    summary['load'] = (load0, os.getloadavg()[0])
    summary['viewer_messages_per_s'] = received / duration
    return summary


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
    args = parser.parse_args()
    if args.live:
        configs = [(args.rates[0], args.executors[0], live)
                   for _ in range(args.repeats) for live in (False, True)]
    else:
        configs = [(r, args.executors[0], False) for r in args.rates]
        configs += [(args.rates[0], e, False) for e in args.executors[1:]]
    print(f'closed loop over ROS, real time, {args.duration:g} s per configuration, '
          f'{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f} at start')
    print(f'QoS: joint_states/torque_cmd/reference publishers {CONTROL_PUB_QOS.reliability.name} '
          f'KEEP_LAST {CONTROL_PUB_QOS.depth}, subscribers {CONTROL_SUB_QOS.reliability.name} '
          f'KEEP_LAST {CONTROL_SUB_QOS.depth}')
    header = (f'{"rate Hz":>8} {"executor":>8} {"samples":>8} {"p50 ms":>8} {"p99 ms":>8} '
              f'{"max ms":>8} {"misses %":>9} {"extra":>6} {"tick p99":>9} {"overruns":>8}  '
              'CPU plant/reference/controller' + ('  live  load  msgs/s' if args.live else ''))
    print(header)
    results = []
    for i, (rate, executor, live) in enumerate(configs):
        domain = args.domain if args.domain is not None else 40 + (os.getpid() + i) % 50
        s = run_config(rate, executor, args.duration, domain, live)
        lat, tick = s['latency_s'], s['tick_lateness_s']
        cpu = '/'.join(f'{s["cpu"][n] * 100:.0f}%' for n, _ in NODES)
        extra = (f'  {s["cpu"].get("live", 0.0) * 100:4.1f}% {s["load"][0]:5.2f} '
                 f'{s["viewer_messages_per_s"]:6.0f}' if args.live else '')
        print(f'{rate:8.0f} {executor:>8} {s["samples"]:8d} {ms(lat["p50"]):>8} '
              f'{ms(lat["p99"]):>8} {ms(lat["max"]):>8} {s["miss_fraction"] * 100:9.3f} '
              f'{s["extra_commands"]:6d} {ms(tick["p99"]):>9} {s["overruns"]:8d}  {cpu}'
              + (' live' if live else '') + extra, flush=True)
        results.append({'rate': rate, 'executor': executor, 'live': live,
                        'p50_ms': lat['p50'] * 1e3, 'p99_ms': lat['p99'] * 1e3,
                        'max_ms': lat['max'] * 1e3, 'miss_percent': s['miss_fraction'] * 100,
                        'cpu': s['cpu'], 'load': s['load'],
                        'viewer_messages_per_s': s['viewer_messages_per_s']})
    print(f'load average {os.getloadavg()[0]:.2f} at the end')
    print(json.dumps({'duration_s': args.duration, 'cpus': os.cpu_count(), 'runs': results}))


if __name__ == '__main__':
    main()
