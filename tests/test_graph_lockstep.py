# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Lock-step mode: 10 s of a scenario over ROS is deterministic and gives the headless run's
numbers. How fast it runs is printed, not asserted: speed depends on the machine's load and
is a benchmark's business (benchmarks/graph_latency.py).

The set-up is the headless scenario paper-case1 (rip_studies.scenarios), handed to the nodes
as `rip launch sim --lockstep --set ...` overrides; once with the nodes as processes, once
composed in one process (--compose), which must give the same samples. Expected agreement: exact. The nodes run
the same core code in the same order as rip_controller.closed_loop (sample k -> command ->
RK4 to k + 1, reference q_d(t_k) paired by stamp), so every state sample must equal the
headless one to 1e-12 (round-off in t_k = k T computed two ways is the only difference
allowed), and the metrics over ROS must equal the headless run's over the same samples to
1e-9 relative. The observer is the recorder (`--record`): in lock-step it paces the plant,
so the bag holds every sample of the run, which a Python probe subscribed beside a loop
running at a few kHz did not (it lost 0-30 % to DDS under load). The last sample's torque
is not observable (effort shows the torque applied before a sample); a sample the plant
published again because its answer was slow to come is in the bag once (rip_bag drops a
stamp not newer than one before). Against `rip scenario run paper-case1 --duration 10
--json`, which scores all 10000 samples, the metrics must agree to 1e-2 relative (the last sample's
torque is in it, not here). q_d is the headless generator's at t_k: the states
agreeing to 1e-12 is the proof that the controller used it. Every message of the bag
decodes with three independent readers (mcap, mcap_ros2, rosbags), with the same counts.
"""

import json
import time
from dataclasses import asdict, replace

import numpy as np
import pytest

from bag_checks import three_reader_counts
from graph_helpers import RIP, no_traceback, rip
from node_processes import NodeProcess
from rip_bag.reader import BagReader
from rip_controller.closed_loop import run_closed_loop
from rip_controller.reference import ReferenceGenerator
from rip_controller.supervisor import Mode
from rip_msgs import names
from rip_msgs.names import MODES
from rip_studies.loop_topics import read_recording
from rip_studies.metrics import run_metrics
from rip_studies.scenarios import SCENARIOS

SCENARIO = SCENARIOS['paper-case1']
DURATION_S = 10.0               # of the scenario's 20 s: scored from 5 s, balanced throughout
STATE_TOLERANCE = 1e-12          # rad, rad/s, N m
METRIC_TOLERANCE = 1e-9          # relative, against the headless run on the same samples
SCENARIO_TOLERANCE = 1e-2        # relative, against `rip scenario run --json` (all samples)


def scenario_overrides(setup) -> list[str]:
    """--set NODE.PARAM=VALUE for every parameter of the headless set-up."""
    values = {f'plant.{k}': v for k, v in setup.plant.as_dict().items()}
    values.update({f'plant.{k}': v for k, v in asdict(setup.sensors).items()})
    values['plant.plant_dt'] = setup.plant_dt
    values['plant.initial_state'] = '[' + ', '.join(repr(float(v)) for v in setup.initial_state) + ']'
    values.update({f'reference.{k}': v for k, v in vars(setup.reference).items()})
    values.update({f'controller.{k}': v for k, v in setup.controller.flat().items()})
    out = []
    for key, value in values.items():
        text = ('true' if value else 'false') if isinstance(value, bool) else (
            repr(value) if isinstance(value, float) else str(value))
        out += ['--set', f'{key}={text}']
    return out


@pytest.mark.parametrize('compose', [False, True], ids=['processes', 'composed'])
def test_lockstep_run_equals_the_headless_run(tmp_path, compose):
    setup = replace(SCENARIO.setup, duration=DURATION_S)
    assert not setup.pushes
    bag = tmp_path / 'run'
    started = time.monotonic()
    launch = NodeProcess([*RIP, 'launch', 'sim', '--lockstep', '--duration', f'{DURATION_S:g}',
                          *scenario_overrides(setup), '--record', str(bag),
                          *(['--compose'] if compose else [])],
                         tmp_path, 'launch')
    try:
        code = launch.wait(180)
        wall = time.monotonic() - started
        out, err = launch.stdout, launch.stderr
    finally:
        launch.stop()
    assert code == 0, err[-3000:]
    # every message of every topic decodes with each independent reader, rosbags included
    counts = three_reader_counts(bag, next(bag.glob('*.mcap')))
    assert counts[0] == counts[1] == counts[2], counts
    assert counts[0][names.qualified(names.JOINT_STATES)] > 0, counts
    with BagReader(str(bag)) as reader:
        rec = read_recording(reader)
    samples = [(int(t), int(stamp), tuple(x), float(e))
               for t, stamp, x, e in zip(rec.sample_log_ns, rec.stamp_ns, rec.state, rec.effort)]
    modes = rec.mode
    assert no_traceback(out, err)

    period_ns = round(1e9 / setup.sensors.sample_rate)
    ticks = round(setup.duration * setup.sensors.sample_rate)
    index = {s[1] // period_ns: s for s in samples}
    assert set(index) <= set(range(ticks)), 'stamps on the sample grid of the run'
    # a sample left unanswered is published again unchanged (rip_sim.plant_node, RESEND_S)
    assert all(s[1:] == index[s[1] // period_ns][1:] for s in samples), 'a resend differs'
    assert len(index) == ticks, f'the bag holds {len(index)} of {ticks} samples'
    span = (samples[-1][0] - samples[0][0]) / 1e9
    print(f'lock-step: {setup.duration:g} s simulated in {span:.2f} s of loop, '
          f'{wall:.2f} s wall including start-up')

    headless = run_closed_loop(setup).series
    got = sorted(index)
    measured = np.array([index[k][2] for k in got])
    expected = np.column_stack([headless[f][got] for f in ('q1', 'q2', 'dq1', 'dq2')])
    assert np.max(np.abs(measured - expected)) <= STATE_TOLERANCE
    applied = [k for k in got if k + 1 in index]   # effort of k + 1 = torque applied after k
    effort = np.array([index[k + 1][3] for k in applied])
    assert np.max(np.abs(effort - headless['torque'][applied])) <= STATE_TOLERANCE
    assert modes[-1] == 'BALANCE' and set(modes) <= {'IDLE', 'BALANCE'}

    generator = ReferenceGenerator(setup.reference)
    used = applied
    series = {'time': np.array(used) * (period_ns / 1e9), 'q1': np.array([index[k][2][0] for k in used]),
              'q2': np.array([index[k][2][1] for k in used]),
              'q_d': np.array([generator.sample(k * period_ns / 1e9)[0] for k in used]),
              'torque': np.array([index[k + 1][3] for k in used]),
              'mode': np.full(len(used), MODES.index(Mode.BALANCE.value))}
    over_ros = run_metrics(series, SCENARIO.score_from, setup.controller.u_max).as_dict()
    same_samples = run_metrics({**{f: headless[f][used] for f in ('time', 'q1', 'q2', 'q_d',
                                                                  'torque')},
                                'mode': headless['mode'][used]},
                               SCENARIO.score_from, setup.controller.u_max).as_dict()
    result = rip('scenario', 'run', SCENARIO.name, '--duration', f'{DURATION_S:g}', '--json')
    assert result.returncode == 0, result.stderr
    reference = json.loads(result.stdout)
    for metric in ('rms_e1_rad', 'max_abs_q2_rad', 'rms_u_Nm', 'max_abs_u_Nm'):
        assert over_ros[metric] == pytest.approx(same_samples[metric], rel=METRIC_TOLERANCE)
        assert over_ros[metric] == pytest.approx(reference[metric], rel=SCENARIO_TOLERANCE)
    assert over_ros['balanced'] is reference['balanced'] is True
    assert over_ros['swing_up_time_s'] == reference['swing_up_time_s']
