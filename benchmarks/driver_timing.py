"""Driver cycle timing with the sim backend at 100 Hz, 500 Hz and 1 kHz.

    python benchmarks/driver_timing.py [--duration S] [--rates 100,500,1000]
                                       [--realtime-priority P]    (default 10 s each, P 50)

For each rate, starts the driver node (`python -m rip_driver.driver_node`, backend sim) as
its own process and closes the loop from here like a controller: every joint_states is
answered with a torque_cmd (a slow 0.05 N m sine), so the driver's executor has the real
load. After S seconds the driver gets SIGINT and prints its timing summary, which is read
back: cycles, late cycles, missed samples and the period error p50 / p99 / max of its
sample clock (wake-up to wake-up, rip_driver.sample_clock). The period error of the
joint_states stamps received here (read time of the encoders) is shown beside it. For
scale, each rate also runs a bare loop first: the same SampleClock at the same priority in a
thread of this process, with no ROS and no DAQ (--baseline-duration seconds) - what this
machine's scheduler gives any loop; the driver's worst cases cannot be better than it.
Floor: at 500 Hz p99 period error <= 0.5 ms. The issue's figure is --duration 60.

SCHED_FIFO is only granted with CAP_SYS_NICE or an rtprio limit; the table says whether
the driver got it (inside `unshare -rn`, as scripts/test runs, it does not). Uses LOCALHOST
discovery and this process's ROS_DOMAIN_ID.
"""

from __future__ import annotations

import argparse
import math
import re
import signal
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'tests'))
from rosgraph import NodeProcess, Probe, wait_until  # noqa: E402

from rip_driver.realtime import make_current_thread_realtime  # noqa: E402
from rip_driver.sample_clock import PeriodStatistics, SampleClock  # noqa: E402
from rip_msgs import names, qos  # noqa: E402
from rip_msgs.convert import time_to_ns  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402

SUMMARY = re.compile(r'timing: (\d+) cycles at [\d.]+ Hz, (\d+) late, (\d+) missed; period error '
                     r'p50 ([\d.]+) ms, p99 ([\d.]+) ms, max ([\d.]+) ms')
FLOOR_RATE, FLOOR_P99_MS = 500.0, 0.5


def bare_loop(rate: float, duration: float, priority: int) -> dict:
    """The driver's sample clock alone, in a fresh thread at `priority`."""
    result = {}

    def loop():
        make_current_thread_realtime(priority)
        clock = SampleClock(1.0 / rate)
        stats = PeriodStatistics(clock.period_ns)
        for _ in range(round(duration * rate)):
            stats.record(clock.wait())
        result.update(stats.percentiles_ms(), late=clock.late_cycles)
    thread = threading.Thread(target=loop)
    thread.start()
    thread.join()
    return result


def run_rate(rate: float, duration: float, priority: int, log_dir: Path) -> dict:
    probe = Probe(f'timing_{int(rate)}')
    states = probe.subscribe(JointState, names.JOINT_STATES, 100_000)
    pub = probe.publisher(Float64, names.TORQUE_CMD, qos.CONTROL_PUB_QOS)
    t0 = time.monotonic()
    probe.node.create_subscription(
        JointState, names.JOINT_STATES,
        lambda _m: pub.publish(Float64(data=0.05 * math.sin(time.monotonic() - t0))),
        qos.CONTROL_SUB_QOS)
    driver = NodeProcess.python_module(
        'rip_driver.driver_node', '--ros-args', '-p', 'backend:=sim',
        '-p', f'sample_rate:={rate}', '-p', f'realtime_priority:={priority}',
        log_dir=log_dir, name=f'driver_{int(rate)}')
    try:
        if not wait_until(lambda: len(probe.snapshot(states)) > 0, 20.0):
            raise RuntimeError(f'no joint_states from the driver at {rate:g} Hz:\n{driver.stderr}')
        time.sleep(duration)
        driver.send(signal.SIGINT)
        driver.wait(15.0)
        stderr = driver.stderr
    finally:
        driver.stop()
        received = probe.snapshot(states)
        probe.close()
    match = SUMMARY.search(stderr)
    if not match:
        raise RuntimeError(f'no timing summary from the driver at {rate:g} Hz:\n{stderr}')
    cycles, late, missed = (int(g) for g in match.groups()[:3])
    p50, p99, worst = (float(g) for g in match.groups()[3:])
    stamps = np.array([time_to_ns(m.header.stamp) for _, m in received], dtype=np.int64)
    steps = np.diff(stamps)
    period_ns = 1e9 / rate
    regular = steps[steps < 1.5 * period_ns]           # consecutive samples only
    errors_ms = np.abs(regular - period_ns) * 1e-6
    return dict(rate=rate, cycles=cycles, late=late, missed=missed, p50=p50, p99=p99, max=worst,
                received=len(received), stamp_p50=float(np.percentile(errors_ms, 50)),
                stamp_p99=float(np.percentile(errors_ms, 99)), stamp_max=float(errors_ms.max()),
                realtime=priority > 0 and 'not granted' not in stderr)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--duration', type=float, default=10.0, help='seconds per rate')
    parser.add_argument('--rates', default='100,500,1000', help='sample rates in Hz')
    parser.add_argument('--realtime-priority', type=int, default=50,
                        help='driver realtime_priority (0 = normal scheduler)')
    parser.add_argument('--baseline-duration', type=float, default=10.0,
                        help='seconds of the bare loop per rate (0 = skip)')
    parser.add_argument('--log-dir', default=None,
                        help='keep the driver logs here (default: a temporary directory)')
    args = parser.parse_args()
    rates = [float(r) for r in args.rates.split(',')]
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        log_dir = Path(args.log_dir or tmp)
        log_dir.mkdir(parents=True, exist_ok=True)
        for rate in rates:
            base = (bare_loop(rate, args.baseline_duration, args.realtime_priority)
                    if args.baseline_duration > 0 else None)
            results.append(dict(run_rate(rate, args.duration, args.realtime_priority, log_dir),
                                base=base))
    print(f'driver cycle timing, sim backend, {args.duration:g} s per rate, '
          f'realtime_priority {args.realtime_priority}')
    print(f'{"rate":>6} {"FIFO":>4} {"cycles":>7} {"late":>5} {"missed":>6} | '
          f'{"driver period error p50/p99/max":>31} | {"stamps p50/p99/max":>22} | '
          f'{"bare loop p50/p99/max, late":>30}')
    for r in results:
        b = r['base']
        bare = (f'{b["p50"]:.3f} / {b["p99"]:.3f} / {b["max"]:.3f} ms, {b["late"]:d}'
                if b else '-')
        print(f'{r["rate"]:5.0f}  {"yes" if r["realtime"] else "no":>4} {r["cycles"]:7d} '
              f'{r["late"]:5d} {r["missed"]:6d} | {r["p50"]:.3f} / {r["p99"]:.3f} / '
              f'{r["max"]:7.3f} ms | {r["stamp_p50"]:.3f} / {r["stamp_p99"]:.3f} / '
              f'{r["stamp_max"]:.3f} ms | {bare:>30}')
    floor = [r for r in results if r['rate'] == FLOOR_RATE]
    if floor:
        verdict = 'met' if floor[0]['p99'] <= FLOOR_P99_MS else 'NOT met'
        print(f'floor: p99 period error <= {FLOOR_P99_MS} ms at {FLOOR_RATE:g} Hz: {verdict} '
              f'({floor[0]["p99"]:.3f} ms)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
