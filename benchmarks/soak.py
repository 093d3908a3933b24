# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Soak of the real-time set beside CPU hogs: falls, SAFE and deadline misses, run after run.

    python benchmarks/soak.py [--runs 10] [--duration 60] [--hogs N] [--keep DIR] [--domain N]
                              [--launcher rip|ros2]

Each run is `rip launch sim --duration S --record BAG --set plant.timing_report=FILE`: the
real-time set as a user starts it, with its own scheduling (the loop's processes under
SCHED_FIFO on the last CPU where the system permits it, rip_core.scheduling), beside
--hogs busy-loop Python processes (default: one per CPU, os.cpu_count()) started just before
the launch and stopped right after it (rip_bringup.processes.ProcessSet: each in a session
of its own, dying with this process even on SIGKILL; stopped on Ctrl-C, SIGTERM or an
error too). Before each run, before the hogs, numba's cache is filled if it is not
(rip_controller.precompile, as scripts/bootstrap does and `rip launch` would, but beside
the hogs; an edit of a kernel package starts a fresh cache, rip_core.kernel_cache). Per
run, after the hogs are gone:
  falls   from the bag's own samples (rip_studies.loop_topics.read_recording,
          rip_studies.recorded_run.series: stamps, states, the mode after each sample):
          catches (the mode entering BALANCE) after which |q2| (wrapped) exceeded the
          controller's recorded fall_angle before the next catch
  SAFE    entries into SAFE on the recorded controller/mode topic
  misses  the plant's own count, as benchmarks/graph_latency.py reports it
          (rip_sim.loop_timing via the plant's timing_report): the share of samples
          without a torque_cmd before the next sample, from 1 s after the first command
  load    the 1-minute load average at the start and the end of the run
  steal   the time the hypervisor took from the loop's CPUs during the run [ms], from
          /proc/stat (0 on a machine without one; resolution 1/CLK_TCK s): a stalled vCPU
          stops the whole loop (docs/concepts/realtime.md)
--launcher ros2: each run is the ROS user's way instead, in a shell where `ros2` and the
colcon-built workspace are sourced: `ros2 run rip_bag recorder -o BAG`, then `ros2 launch
rip_bringup sim.launch.xml params_file:=FILE` (FILE: rip_bringup's sim.yaml with the plant's
timing_report), both stopped with SIGINT after S seconds (a ROS launch has no duration);
the loop's nodes schedule themselves by the launch file's defaults.
Floor, in each run: the launch ended cleanly (exit 0), the pendulum was caught (a run
that never balances has no falls to count), 0 falls, 0 SAFE, misses <= 0.1 %, and the
plant's p99 command latency <= 0.5 ms.
One line per run; the last line is JSON with the per-run figures, the totals and
"floor_met". DDS stays on this machine: LOCALHOST discovery unless the environment says
otherwise, ROS_DOMAIN_ID from --domain, else the environment's (scripts/bootstrap sets one
of the shell's own), else one of 40-89. Inside a private network namespace (`unshare -rn`,
as scripts/test) SCHED_FIFO is not permitted and the loop runs on the default scheduler.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import yaml

from rip_bag.errors import BagError
from rip_bag.reader import BagReader
from rip_bringup.launch import NODE_SETS, loop_scheduling, params_dir
from rip_bringup.processes import STOP_STAGES, ProcessSet
from rip_controller.gains import ControllerParams
from rip_controller.tracking import wrap_angles
from rip_core.scheduling import cpu_set, fifo_refused, scheduling_from
from rip_msgs.names import NAMESPACE, PLANT_NODE
from rip_studies.loop_topics import read_recording
from rip_studies.metrics import BALANCE, finite_or_none, run_metrics
from rip_studies.recorded_run import CONTROLLER, Recording, loop_timing, series, u_max

RIP = [sys.executable, '-m', 'rip_bringup.cli']
PRECOMPILE = 'rip_controller.precompile'   # fills numba's cache; at once when it is full
# A hog: one core's worth of Python busy loop; SIGINT ends it at once, without a traceback.
HOG = 'import signal\nsignal.signal(signal.SIGINT, signal.SIG_DFL)\nwhile True:\n    pass\n'
LAUNCH_ALLOWANCE_S = 120.0   # start-up and stop beyond --duration before the launch is stopped
MISS_FLOOR_PERCENT = 0.1
P99_FLOOR_MS = 0.5   # the plant's command latency, 99th percentile


def fall_angle(rec: Recording) -> float:
    """Return the recorded controller's fall_angle [rad], its default without its parameters."""
    return float(rec.params.get(CONTROLLER, (0, {}))[1].get('fall_angle',
                                                            ControllerParams().fall_angle))


def falls(s: dict[str, np.ndarray], angle: float) -> int:
    """Catches after which |q2| (wrapped) exceeded `angle` before the next catch (module doc)."""
    balance = s['mode'] == BALANCE
    catches = np.flatnonzero(balance & ~np.append(False, balance[:-1]))
    outside = np.abs(wrap_angles(s['q2'])) > angle
    exits = np.flatnonzero(outside & ~np.append(False, outside[:-1]))
    if not len(exits):
        return 0
    first_exit = np.searchsorted(exits, catches, side='right')   # the first exit after each
    next_catch = np.append(catches[1:], len(balance))
    fell = (first_exit < len(exits)) & (exits[np.minimum(first_exit, len(exits) - 1)]
                                        < next_catch)
    return int(fell.sum())


def safe_entries(modes: list[str]) -> int:
    """Return how often the recorded mode sequence entered SAFE."""
    return sum(m == 'SAFE' and before != 'SAFE' for before, m in zip(['IDLE', *modes], modes))


def bag_figures(bag: Path) -> dict:
    """Falls, SAFE entries, the catch and the sample gaps of one recorded run (module doc)."""
    with BagReader(bag) as reader:
        rec = read_recording(reader)
    if not len(rec.stamp_ns):
        return {'samples': 0, 'safe': safe_entries(rec.mode), 'error': 'no samples in the bag'}
    s = series(rec)
    metrics = run_metrics(s, 0.0, u_max(rec))
    return {'caught': metrics.time_in_mode_s['BALANCE'] > 0.0,
            'swing_up_time_s': metrics.swing_up_time_s, 'falls': falls(s, fall_angle(rec)),
            'safe': safe_entries(rec.mode), 'samples': len(rec.stamp_ns),
            'gaps': loop_timing(rec).get('gaps')}


def stolen_ms(cpus: set[int]) -> float:
    """Return the steal time of `cpus` so far [ms] (/proc/stat; 0 where it has none)."""
    total = 0
    try:
        with open('/proc/stat') as stat:
            for line in stat:
                name, *fields = line.split()
                if name.startswith('cpu') and name[3:].isdigit() and int(name[3:]) in cpus:
                    total += int(fields[7]) if len(fields) > 7 else 0
    except OSError:
        return 0.0
    return total * 1000.0 / os.sysconf('SC_CLK_TCK')


def loop_cpus(env: dict[str, str]) -> set[int]:
    """The CPUs the launch puts the loop on (rip_bringup.launch, rip_core.runtime)."""
    chosen = dict(env)
    _, passed = loop_scheduling(chosen, lockstep=False)
    wanted, _ = scheduling_from(passed, chosen)
    fifo = wanted.realtime_priority > 0 and fifo_refused(wanted.realtime_priority) is None
    return cpu_set(wanted.cpus, os.sched_getaffinity(0), fifo) or os.sched_getaffinity(0)


def launch(argv: list[str], env: dict[str, str], log: Path, timeout: float,
           stop_at_timeout: bool = False) -> int | None:
    """
    Run a launch to its end, its output into `log`; its exit code, None past `timeout`.

    In a session of its own: a Ctrl-C here reaches it only through this function, which
    then stops it as its own Ctrl-C would (SIGINT: it stops its nodes), SIGKILL when it
    does not end within its own STOP_STAGES. `stop_at_timeout`: the timeout is the run's
    end (a ROS launch has no duration), and the exit code is the one after that SIGINT.
    """
    with open(log, 'w') as out:
        proc = subprocess.Popen(argv, env=env, stdin=subprocess.DEVNULL, stdout=out,
                                stderr=subprocess.STDOUT, start_new_session=True)
    try:
        return proc.wait(timeout)
    except subprocess.TimeoutExpired:
        return stop(proc) if stop_at_timeout else None
    finally:
        if proc.poll() is None:
            stop(proc)


def stop(proc: subprocess.Popen) -> int:
    """SIGINT to the session of `proc`, SIGKILL after STOP_STAGES; return its exit code."""
    os.killpg(proc.pid, signal.SIGINT)
    try:
        return proc.wait(sum(wait for _, wait in STOP_STAGES) + 5.0)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        return proc.wait()


def ros2_params(report: Path, where: Path) -> Path:
    """Return a copy of rip_bringup's sim.yaml with the plant's timing_report set."""
    document = yaml.safe_load((params_dir() / NODE_SETS['sim'].params_file).read_text())
    document[f'{NAMESPACE}/{PLANT_NODE}']['ros__parameters']['timing_report'] = str(report)
    path = where / f'{report.stem}.yaml'
    path.write_text(yaml.safe_dump(document))
    return path


def one_run(k: int, args, env: dict[str, str], where: Path) -> dict:
    """Launch, record and judge run `k` beside args.hogs hogs."""
    bag, report = where / f'run{k:02d}', where / f'timing{k:02d}.json'
    log = where / f'launch{k:02d}.log'
    if args.launcher == 'ros2':
        argv = ['ros2', 'launch', 'rip_bringup', 'sim.launch.xml',
                f'params_file:={ros2_params(report, where)}']
    else:
        argv = [*RIP, 'launch', 'sim', '--duration', str(args.duration), '--record', str(bag),
                '--set', f'plant.timing_report={report}']
    python = 'python3' if args.launcher == 'ros2' else sys.executable   # the nodes' Python
    subprocess.run([python, '-m', PRECOMPILE], env=env, check=True, timeout=600)
    load_start = os.getloadavg()[0]
    cpus = loop_cpus(env)
    steal_start = stolen_ms(cpus)
    hogs = ProcessSet(dict(os.environ))
    recorder = None
    try:
        for i in range(args.hogs):
            hogs.start(f'hog{i}', [sys.executable, '-c', HOG])
        if args.launcher == 'ros2':
            with open(where / f'recorder{k:02d}.log', 'w') as out:
                recorder = subprocess.Popen(['ros2', 'run', 'rip_bag', 'recorder', '-o', str(bag)],
                                            env=env, stdin=subprocess.DEVNULL, stdout=out,
                                            stderr=subprocess.STDOUT, start_new_session=True)
            code = launch(argv, env, log, args.duration, stop_at_timeout=True)
        else:
            code = launch(argv, env, log, args.duration + LAUNCH_ALLOWANCE_S)
    finally:
        if recorder is not None:
            recorder_code = stop(recorder)
            code = code if recorder_code == 0 else f'{code} (recorder {recorder_code})'
        hogs.stop([])
    run = {'run': k + 1, 'launch_code': code,
           'load': [round(load_start, 2), round(os.getloadavg()[0], 2)],
           'steal_ms': round(stolen_ms(cpus) - steal_start, 1)}
    try:
        run.update(bag_figures(bag))
    except (BagError, OSError) as exc:
        run['error'] = f'bag: {exc}'
    timing = json.loads(report.read_text()) if report.is_file() else {}
    miss = timing.get('miss_fraction')
    p99 = timing.get('latency_s', {}).get('p99')
    run.update(miss_percent=None if miss is None else miss * 100,
               p99_ms=None if p99 is None else p99 * 1e3, overruns=timing.get('overruns'))
    run['floor_met'] = (code == 0 and run.get('caught', False) and run.get('falls') == 0
                        and run.get('safe') == 0 and miss is not None
                        and run['miss_percent'] <= MISS_FLOOR_PERCENT
                        and p99 is not None and run['p99_ms'] <= P99_FLOOR_MS)
    if code != 0:
        run['launch_tail'] = log.read_text()[-2000:]
    return run


def describe(run: dict) -> str:
    """Return the one line of a run."""
    def number(key: str, form: str) -> str:
        return '-' if run.get(key) is None else format(run[key], form)
    return (f'run {run["run"]:2d}: launch exit {run["launch_code"]}, swing-up '
            f'{number("swing_up_time_s", ".2f")} s, falls {number("falls", "d")}, SAFE '
            f'{number("safe", "d")}, misses {number("miss_percent", ".3f")} % (p99 '
            f'{number("p99_ms", ".3f")} ms, {number("overruns", "d")} overruns), '
            f'{number("samples", "d")} samples in the bag, {number("gaps", "d")} gaps, '
            f'load {run["load"][0]:.2f} -> {run["load"][1]:.2f}, steal {run["steal_ms"]:g} ms: '
            + ('floor met' if run['floor_met'] else 'floor NOT met')
            + (f' ({run["error"]})' if 'error' in run else ''))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--runs', type=int, default=10)
    parser.add_argument('--duration', type=float, default=60.0,
                        help='seconds per run (the launch\'s --duration, start-up included)')
    parser.add_argument('--hogs', type=int, default=os.cpu_count() or 1,
                        help='busy-loop processes beside each run (default: one per CPU)')
    parser.add_argument('--keep', type=Path, metavar='DIR',
                        help='keep the bags, timing reports and launch logs in DIR')
    parser.add_argument('--domain', type=int, help='ROS_DOMAIN_ID of the runs (default: the '
                        'environment\'s, else one of 40-89)')
    parser.add_argument('--launcher', choices=('rip', 'ros2'), default='rip',
                        help='rip launch (default), or ros2 launch and ros2 run (needs ros2 '
                             'and the colcon-built workspace sourced)')
    args = parser.parse_args()
    if args.launcher == 'ros2' and shutil.which('ros2') is None:
        parser.error('--launcher ros2 needs `ros2` on PATH: source your ROS 2 installation and '
                     'the workspace built with colcon first')
    for stop in (signal.SIGINT, signal.SIGTERM):   # KeyboardInterrupt: cleaned up, even when
        signal.signal(stop, signal.default_int_handler)   # started with SIGINT ignored
    domain = (args.domain if args.domain is not None
              else int(os.environ.get('ROS_DOMAIN_ID') or 40 + os.getpid() % 50))
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    scheduling, _ = loop_scheduling(dict(env), lockstep=False)   # what the launch will say
    if args.launcher == 'ros2':
        scheduling = ('each loop node by its LoopScheduling parameters, the launch file\'s '
                      'defaults (rip_core.scheduling)')
    started = ('`ros2 launch rip_bringup sim.launch.xml` with `ros2 run rip_bag recorder`'
               if args.launcher == 'ros2' else '`rip launch sim --record`')
    print(f'soak: {args.runs} runs of {started} for {args.duration:g} s, '
          f'{args.hogs} hogs, {os.cpu_count()} CPUs, ROS_DOMAIN_ID={domain}, discovery '
          f'{env["ROS_AUTOMATIC_DISCOVERY_RANGE"]}, load average {os.getloadavg()[0]:.2f} '
          f'at start\nscheduling: {scheduling}', flush=True)
    runs, interrupted = [], False
    with tempfile.TemporaryDirectory(prefix='soak_') as scratch:
        where = args.keep or Path(scratch)
        where.mkdir(parents=True, exist_ok=True)
        try:
            for k in range(args.runs):
                runs.append(one_run(k, args, env, where))
                print(describe(runs[-1]), flush=True)
                if 'launch_tail' in runs[-1]:
                    print(runs[-1]['launch_tail'], flush=True)
        except KeyboardInterrupt:
            interrupted = True
            print(f'interrupted during run {len(runs) + 1}; hogs and launch stopped', flush=True)
    totals = {key: sum(r.get(key) or 0 for r in runs) for key in ('falls', 'safe')}
    misses = [r['miss_percent'] for r in runs if r['miss_percent'] is not None]
    print(f'{sum(r["floor_met"] for r in runs)} of {len(runs)} runs met the floor; load '
          f'average {os.getloadavg()[0]:.2f} at the end')
    figures = {'benchmark': 'soak', 'launcher': args.launcher, 'duration_s': args.duration,
               'hogs': args.hogs,
               'cpus': os.cpu_count(), 'domain': domain, 'scheduling': scheduling,
               'runs': runs,
               'totals': {**totals, 'runs': len(runs),
                          'runs_floor_met': sum(r['floor_met'] for r in runs),
                          'worst_miss_percent': max(misses, default=None)},
               'floor': {'falls': 0, 'safe': 0, 'miss_percent_max': MISS_FLOOR_PERCENT,
                         'p99_ms_max': P99_FLOOR_MS},
               'floor_met': bool(runs) and not interrupted and all(r['floor_met'] for r in runs),
               'interrupted': interrupted, 'kept': str(args.keep) if args.keep else None}
    print(json.dumps(finite_or_none(figures)))
    return 130 if interrupted else 0


if __name__ == '__main__':
    raise SystemExit(main())
