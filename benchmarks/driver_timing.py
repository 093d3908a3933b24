# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Driver cycle timing, hardware-timed and software-timed, against the stand-ins and the sim.

    python benchmarks/driver_timing.py [--duration S] [--rates 100,250,500,1000]
                                       [--timings hardware,software] [--realtime-priority P]
                                       [--standin-duration S] [--answer-ms MS]
                                       [--overrun-every N] [--baseline-duration S] [--no-sim]

Part 1, the nidaqmx backend against the stand-ins of the nidaqmx API (tests/
ni_standin.py) on a card whose clock runs in real time (RealTimeCard: the stand-in's
edges on the monotonic clock, its Wait For Next Sample Clock sleeping to the next edge). The
driver loop (rip_driver.driver_loop) runs in a thread at `--realtime-priority`; a controller
thread answers every sample `--answer-ms` after the cycle published it, and every
`--overrun-every` cycles the loop body overruns by 1.5 periods, so there are late cycles to
count. Per timing and rate: cycles, late cycles as the driver counted them and as the card
saw them (waits that returned late), held outputs, missed samples, answers written within the
cycle they answer, answers not written (stale, counted), answers that came after the next
sample was out (the held command of the next cycle), and answers written after their cycle
had ended (the floor: none; how far past, and how many of them the driver itself saw as
`late_writes`). For hardware timing a cycle answers the sample its reads latched - the
card's latest edge when the arm counter is read, which is the edge the wait returned on
unless the thread was held up for a period or more in between - and ends at the card's
next edge; the lag of the host's estimate of each edge behind that edge is shown. For
software timing the end is the next instant of the host clock.

Part 2, the driver node (`python -m rip_driver.driver_node`, backend sim, which emulates the
card's clock for timing hardware) as its own process, the loop closed from here like a
controller: every joint_states is answered with a torque_cmd (a slow 0.05 N m sine). After S
seconds the driver gets SIGINT and prints its timing summary, which is read back: timing,
cycles, late, held, missed, stale commands and the period error p50 / p99 / max (wake-up to
wake-up). The joint_states stamps' period error is shown beside it. For scale, each rate also
runs a bare SampleClock loop in a thread here (--baseline-duration seconds): what this
machine's scheduler gives any loop.

Floors: (1) hardware timing against the stand-ins, per rate: every answer written within the
cycle it answers or counted stale, never written after its cycle; late cycles counted as the
card saw them and reported in the summary (and, shown beside it, missed edges as the card
counted them); (2) software timing, sim node at 500 Hz: p99 period error <= 0.5 ms. The last
line of the output is one JSON object with every figure.

SCHED_FIFO is only granted with CAP_SYS_NICE or an rtprio limit; the tables say whether it
was (inside `unshare -rn`, as scripts/test runs, it is not). Uses LOCALHOST discovery and this
process's ROS_DOMAIN_ID.
"""

from __future__ import annotations

import argparse
import json
import math
import queue
import re
import signal
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'tests'))
from node_processes import NodeProcess, Probe, wait_until  # noqa: E402
from ni_standin import PCI_6221, StandInCard, backend  # noqa: E402

from rip_core.velocity import VelocityEstimator  # noqa: E402
from rip_driver.daq import DaqConfig  # noqa: E402
from rip_driver.driver_loop import DriverLoop  # noqa: E402
from rip_driver.encoders import EncoderChannel  # noqa: E402
from rip_driver.realtime import make_current_thread_realtime  # noqa: E402
from rip_driver.safety import SafetyLayer, SafetyLimits  # noqa: E402
from rip_driver.sample_clock import (  # noqa: E402
    WARMUP_EDGES, PeriodStatistics, SampleClock)
from rip_model.motor import MotorParams  # noqa: E402
from rip_msgs import names, qos  # noqa: E402
from rip_msgs.convert import time_to_ns  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402

SUMMARY = re.compile(r'timing: (\w+) timing: (\d+) cycles at [\d.]+ Hz, (\d+) late \((\d+) held '
                     r'the output\), (\d+) missed, (\d+) stale commands not written, (\d+) '
                     r'written late; period error p50 ([\d.]+) ms, p99 ([\d.]+) ms, '
                     r'max ([\d.]+) ms')
FLOOR_RATE, FLOOR_P99_MS = 500.0, 0.5


class RealTimeCard(StandInCard):
    """The stand-in card on the monotonic clock: its wait sleeps until the edge it moves to."""

    def __init__(self, period_ns: int) -> None:
        self.late: list[bool] = []   # each wait: did it return late, as the card saw it
        self.edges: list[int] = []   # the edge each wait returned on
        self.sampled: list[int] = []  # each wait: the edge the arm counter's read latched on
        super().__init__(period_ns)

    def value(self, task, edge) -> float:
        if task.channel == DaqConfig.arm_counter:
            self.sampled.append(edge)
        return 0.0                   # the rig at rest: no soft limit, the motor model at 0 rad/s

    @property
    def now_ns(self) -> int:
        return time.monotonic_ns()

    @now_ns.setter
    def now_ns(self, value: int) -> None:
        while (left := value - time.monotonic_ns()) > 0:
            time.sleep(left * 1e-9)

    def wait_for_next_sample_clock(self, handle, timeout_s, is_late):
        status = super().wait_for_next_sample_clock(handle, timeout_s, is_late)
        self.late.append(bool(is_late._obj.value))
        self.edges.append(self.last_edge)
        return status


def standin_run(timing: str, rate: float, duration: float, priority: int, answer_s: float,
                overrun_every: int) -> dict:
    """The driver loop on the nidaqmx backend and the real-time stand-in card (see module doc)."""
    period_ns = round(1e9 / rate)
    card = RealTimeCard(period_ns)
    if timing == 'software':
        card.t0_ns = time.monotonic_ns()      # no clock task starts it: the counters still count
    daq, tasks = backend([], DaqConfig(sample_rate=rate, timing=timing), devices=(PCI_6221,),
                         card=card)
    safety = SafetyLayer(SafetyLimits(), MotorParams())
    safety.enable()   # the driver active
    loop = DriverLoop(daq, EncoderChannel(), EncoderChannel(initial_angle=math.pi),
                      VelocityEstimator(1.0 / rate), safety,
                      stamp_ns=time.monotonic_ns, monotonic_s=time.monotonic)
    samples: queue.Queue = queue.Queue()
    answers = []    # (cycle number, tick, stale before, stale after)
    writes = []     # the controller thread's writes: (ns, the driver's tick then)
    ticks = []      # the tick of each cycle
    granted = {}

    def cycles() -> None:
        granted['fifo'] = not make_current_thread_realtime(priority) and priority > 0
        for n in range(round(duration * rate)):
            result = loop.cycle()
            ticks.append(result.tick)
            samples.put((n, result.tick))
            if overrun_every and n % overrun_every == overrun_every - 1:
                time.sleep(1.5 * period_ns * 1e-9)
        samples.put(None)

    def controller() -> None:
        make_current_thread_realtime(max(priority - 1, 0))
        while (item := samples.get()) is not None:
            n, tick = item
            time.sleep(max(0.0, answer_s - (time.monotonic_ns() - tick.woke_ns) * 1e-9))
            stale = loop.stale_commands
            loop.command(0.05 * math.sin(2 * math.pi * n / rate))
            answers.append((n, tick, stale, loop.stale_commands))

    with daq:
        control = threading.Thread(target=controller)
        card_write = tasks[0].write            # the AO task: note who writes when

        def write(volts: float) -> None:
            if threading.current_thread() is control:   # under the loop's lock: its cycle
                writes.append((time.monotonic_ns(), loop._tick))
            card_write(volts)
        tasks[0].write = write
        threads = [threading.Thread(target=cycles), control]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
        summary = loop.timing_summary()
    # the arm counter is read after every wait: sample 0 is the clock's last warm-up wait
    first_sample = WARMUP_EDGES if timing == 'hardware' else 0

    def cycle_end_ns(n: int) -> int:
        if timing == 'hardware':   # the edge after the one the sample was latched on
            return card.t0_ns + (card.sampled[first_sample + n] + 1) * period_ns
        return ticks[n].deadline_ns + period_ns                   # the next host instant

    cycle_of = {id(tick): n for n, tick in enumerate(ticks)}
    counts = dict(in_cycle=0, stale=0, next_cycle=0, after=0)
    overshoot_us = [0.0]   # how far past the end of its cycle an 'after' write came
    written = iter(writes)
    for n, tick, stale_before, stale_after in answers:
        if stale_after > stale_before:
            counts['stale'] += 1
            continue
        write_ns, driver_tick = next(written)
        attributed = cycle_of[id(driver_tick)]   # the cycle the driver wrote it in
        if write_ns < cycle_end_ns(n):
            counts['in_cycle'] += 1
        elif attributed != n and write_ns < cycle_end_ns(attributed):
            counts['next_cycle'] += 1   # the next sample was out: the held command of its cycle
        else:                           # written after the cycle it was written in: never
            counts['after'] += 1
            overshoot_us.append((write_ns - cycle_end_ns(attributed)) * 1e-3)
    clock = daq.clock
    # the waits from sample 0 on: the clock's first wait and its warm-up count nothing
    run_late, run_edges = card.late[1 + WARMUP_EDGES:], card.edges[WARMUP_EDGES:]
    if timing == 'hardware':   # the host's estimate of each edge against the card's edge
        lag = [(tick.deadline_ns - card.t0_ns - card.sampled[first_sample + n] * period_ns)
               * 1e-3 for n, tick, _, _ in answers]
        edge_lag_us = {f'edge_lag_{k}_us': round(float(v), 1) for k, v in zip(
            ('p50', 'p99', 'max'), (*np.percentile(lag, [50, 99]), max(lag)))}
    else:
        edge_lag_us = {}
    return dict(timing=clock.timing, rate=rate, fifo=granted['fifo'],
                cycles=loop.statistics.cycles, late=clock.late_cycles,
                late_seen_by_card=sum(run_late) if timing == 'hardware' else None,
                held=loop.held_cycles, missed=clock.missed_samples,
                missed_seen_by_card=(int(np.diff(run_edges).sum()) - len(run_edges) + 1
                                     if timing == 'hardware' else None),
                answers=len(answers),
                written_in_cycle=counts['in_cycle'], stale=counts['stale'],
                written_in_next_cycle=counts['next_cycle'], written_after_cycle=counts['after'],
                late_writes=loop.late_writes, after_max_us=round(max(overshoot_us), 1),
                **edge_lag_us,
                reported=f'{clock.late_cycles} late' in summary,
                **{k: round(v, 4) for k, v in loop.statistics.percentiles_ms().items()})


def bare_loop(rate: float, duration: float, priority: int) -> dict:
    """The driver's software sample clock alone, in a fresh thread at `priority`."""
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


def sim_node_run(timing: str, rate: float, duration: float, priority: int, log_dir: Path) -> dict:
    """The driver node on the sim backend, answered from here; its exit summary read back."""
    probe = Probe(f'timing_{timing}_{int(rate)}')
    states = probe.subscribe(JointState, names.JOINT_STATES, 100_000)
    pub = probe.publisher(Float64, names.TORQUE_CMD, qos.CONTROL_PUB_QOS)
    t0 = time.monotonic()
    probe.node.create_subscription(
        JointState, names.JOINT_STATES,
        lambda _m: pub.publish(Float64(data=0.05 * math.sin(time.monotonic() - t0))),
        qos.CONTROL_SUB_QOS)
    driver = NodeProcess.python_module(
        'rip_driver.driver_node', '--ros-args', '-p', 'backend:=sim', '-p', f'timing:={timing}',
        '-p', f'sample_rate:={rate}', '-p', f'realtime_priority:={priority}',
        log_dir=log_dir, name=f'driver_{timing}_{int(rate)}')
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
    cycles, late, held, missed, stale, late_writes = (int(g) for g in match.groups()[1:7])
    p50, p99, worst = (float(g) for g in match.groups()[7:])
    stamps = np.array([time_to_ns(m.header.stamp) for _, m in received], dtype=np.int64)
    period_ns = 1e9 / rate
    steps = np.diff(stamps)
    errors_ms = np.abs(steps[steps < 1.5 * period_ns] - period_ns) * 1e-6   # consecutive only
    return dict(timing=match.group(1), rate=rate, cycles=cycles, late=late, held=held,
                missed=missed, stale=stale, late_writes=late_writes, p50=p50, p99=p99, max=worst,
                received=len(received),
                stamp_p50=float(np.percentile(errors_ms, 50)),
                stamp_p99=float(np.percentile(errors_ms, 99)), stamp_max=float(errors_ms.max()),
                fifo=priority > 0 and 'not granted' not in stderr)


def print_standin(runs: list[dict], args) -> None:
    print(f'nidaqmx backend against the stand-in card in real time, {args.standin_duration:g} s '
          f'per run, answers {args.answer_ms:g} ms after each sample, an overrun of 1.5 periods '
          f'every {args.overrun_every} cycles')
    print(f'{"timing":>8} {"rate":>5} {"FIFO":>4} {"cycles":>6} {"late":>5} {"card":>5} '
          f'{"held":>5} {"missed":>6} {"card":>5} | {"answers":>7} {"in cycle":>8} {"stale":>5} '
          f'{"next":>5} {"after":>5} {"µs":>6} {"seen":>4} | {"edge lag p50/max":>16} | '
          f'{"wake-up period error p50/p99/max":>33}')
    for r in runs:
        card = '-' if r['late_seen_by_card'] is None else r['late_seen_by_card']
        card_missed = '-' if r['missed_seen_by_card'] is None else r['missed_seen_by_card']
        lag = (f'{r["edge_lag_p50_us"]:.0f} / {r["edge_lag_max_us"]:.0f} us'
               if 'edge_lag_p50_us' in r else '-')
        print(f'{r["timing"]:>8} {r["rate"]:5.0f} {"yes" if r["fifo"] else "no":>4} '
              f'{r["cycles"]:6d} {r["late"]:5d} {card:>5} {r["held"]:5d} {r["missed"]:6d} '
              f'{card_missed:>5} | {r["answers"]:7d} {r["written_in_cycle"]:8d} {r["stale"]:5d} '
              f'{r["written_in_next_cycle"]:5d} {r["written_after_cycle"]:5d} '
              f'{r["after_max_us"]:6.1f} {r["late_writes"]:4d} | {lag:>16} | '
              f'{r["p50"]:.3f} / {r["p99"]:.3f} / {r["max"]:.3f} ms')


def print_sim(runs: list[dict], args) -> None:
    print(f'driver node, sim backend, {args.duration:g} s per run, realtime_priority '
          f'{args.realtime_priority}')
    print(f'{"timing":>8} {"rate":>5} {"FIFO":>4} {"cycles":>7} {"late":>5} {"held":>5} '
          f'{"missed":>6} {"stale":>5} {"late w":>6} | {"driver period error p50/p99/max":>31} | '
          f'{"stamps p50/p99/max":>22} | {"bare loop p50/p99/max, late":>30}')
    for r in runs:
        b = r['base']
        bare = (f'{b["p50"]:.3f} / {b["p99"]:.3f} / {b["max"]:.3f} ms, {b["late"]:d}'
                if b else '-')
        print(f'{r["timing"]:>8} {r["rate"]:5.0f} {"yes" if r["fifo"] else "no":>4} '
              f'{r["cycles"]:7d} {r["late"]:5d} {r["held"]:5d} {r["missed"]:6d} {r["stale"]:5d} '
              f'{r["late_writes"]:6d} | {r["p50"]:.3f} / {r["p99"]:.3f} / {r["max"]:7.3f} ms | '
              f'{r["stamp_p50"]:.3f} / {r["stamp_p99"]:.3f} / {r["stamp_max"]:.3f} ms | '
              f'{bare:>30}')


def floors(standin: list[dict], sim: list[dict]) -> dict:
    hardware = [r for r in standin if r['timing'] == 'hardware']
    result = {}
    if hardware:       # per rate, Hz
        result['hardware_commands_within_their_cycle'] = {
            f'{r["rate"]:g}': r['written_after_cycle'] == 0 for r in hardware}
        result['hardware_late_cycles_counted_and_reported'] = {
            f'{r["rate"]:g}': r['late'] == r['late_seen_by_card'] and r['reported']
            for r in hardware}
        result['hardware_missed_edges_counted'] = {
            f'{r["rate"]:g}': r['missed'] == r['missed_seen_by_card'] for r in hardware}
    software = [r for r in sim if r['timing'] == 'software' and r['rate'] == FLOOR_RATE]
    if software:
        result['software_p99_at_500hz_ms'] = software[0]['p99']
        result['software_p99_at_500hz_met'] = software[0]['p99'] <= FLOOR_P99_MS
    return result


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--duration', type=float, default=10.0,
                        help='seconds per sim node run')
    parser.add_argument('--rates', default='100,250,500,1000', help='sample rates in Hz')
    parser.add_argument('--timings', default='hardware,software', help='timings to measure')
    parser.add_argument('--realtime-priority', type=int, default=50,
                        help='driver realtime_priority (0 = normal scheduler)')
    parser.add_argument('--standin-duration', type=float, default=5.0,
                        help='seconds per stand-in run (0 = skip)')
    parser.add_argument('--answer-ms', type=float, default=0.5,
                        help='stand-in controller: answer this long after the sample')
    parser.add_argument('--overrun-every', type=int, default=200,
                        help='stand-in loop: overrun 1.5 periods every N cycles (0 = never)')
    parser.add_argument('--baseline-duration', type=float, default=5.0,
                        help='seconds of the bare loop per rate (0 = skip)')
    parser.add_argument('--no-sim', action='store_true', help='skip the sim node runs')
    parser.add_argument('--log-dir', default=None,
                        help='keep the driver logs here (default: a temporary directory)')
    args = parser.parse_args()
    rates = [float(r) for r in args.rates.split(',')]
    timings = args.timings.split(',')
    standin = [standin_run(timing, rate, args.standin_duration, args.realtime_priority,
                           args.answer_ms * 1e-3, args.overrun_every)
               for timing in timings for rate in rates] if args.standin_duration > 0 else []
    sim = []
    if not args.no_sim:
        with tempfile.TemporaryDirectory() as tmp:
            log_dir = Path(args.log_dir or tmp)
            log_dir.mkdir(parents=True, exist_ok=True)
            for rate in rates:
                base = (bare_loop(rate, args.baseline_duration, args.realtime_priority)
                        if args.baseline_duration > 0 else None)
                sim += [dict(sim_node_run(timing, rate, args.duration, args.realtime_priority,
                                          log_dir), base=base) for timing in timings]
    if standin:
        print_standin(standin, args)
    if sim:
        print_sim(sim, args)
    verdicts = floors(standin, sim)
    for name, value in verdicts.items():
        print(f'floor {name}: {value}')
    print(json.dumps(dict(benchmark='driver_timing', standin=standin, sim=sim, floors=verdicts)))
    return 0


if __name__ == '__main__':
    sys.exit(main())
