# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The plant node's pure parts: loop timing accounting and the plant simulator."""

import math

import numpy as np
import pytest

from rip_controller.closed_loop import ClosedLoopSetup, run_closed_loop
from rip_controller.reference import ReferenceGenerator
from rip_controller.supervisor import Controller
from rip_model.errors import ParameterError
from rip_model.params import PlantParams
from rip_sim.loop_timing import LoopTiming, TickGrid
from rip_sim.plant import PlantSimulator
from rip_sim.sensors import SensorParams


def plant_ticks(dispatch: np.ndarray, period: float, rng) -> tuple[list[int], int]:
    """
    Return the period integrated to at each published sample, and the overruns.

    The real-time plant's tick rule as plant_node runs it, for ticks dispatched at
    `dispatch`: the timer's next due time is the first period start after the dispatch (as
    rcl's timers skip the periods a late call missed), read with up to 0.1 T of error (the
    clock read apart from the timer's own).
    """
    noise = rng.uniform(-0.1, 0.1, len(dispatch)) * period
    next_due = (np.floor(dispatch / period) + 1) * period + noise
    grid, ticks, published, overruns = TickGrid(period, next_due[0]), 0, [0], 0
    for due in next_due[1:]:
        behind = grid.slot(due) - ticks
        if behind <= 0:
            continue
        overruns += behind > 1
        ticks += behind
        published.append(ticks)
    return published, overruns


def test_timer_jitter_never_skips_a_sample():
    # ticks due every T, dispatched 0..0.95 T after their due times, the first one 0.9 T
    # late: placed by their dispatch times, the sooner ones would count a period back
    rng = np.random.default_rng(7)
    period, n = 1e-3, 20000
    delay = rng.uniform(0.0, 0.95 * period, n)
    delay[0] = 0.9 * period
    published, overruns = plant_ticks(np.arange(n) * period + delay, period, rng)
    assert (published, overruns) == (list(range(n)), 0)


@pytest.mark.parametrize('stall', [1.3, 2.3, 2.6])
def test_a_stall_is_one_overrun_and_the_grid_stays_with_the_timer(stall):
    # tick 50 held up by `stall` periods, the periods it covered dispatched at once behind
    # it; after it every sample is again the one of its own period (model time = wall time)
    rng = np.random.default_rng(3)
    period, n = 1e-3, 400
    due = np.arange(n) * period
    dispatch = due + rng.uniform(0.0, 0.45 * period, n)
    dispatch[50] = due[50] + stall * period
    covered = int(stall)   # the ticks due during the stall
    dispatch[51:51 + covered] = dispatch[50]
    published, overruns = plant_ticks(dispatch, period, rng)
    assert overruns == 1
    assert published[:50] == list(range(50))
    assert published[50] == 50 + covered   # the stalled tick integrates to its own period
    assert published[51:] == list(range(51 + covered, n))
    grid = TickGrid(period, due[1])
    assert grid.lateness(50, dispatch[50]) == pytest.approx(stall * period)


def test_latency_is_publication_to_first_command_and_misses_are_counted():
    t = LoopTiming()
    t.published(0.0)          # before any controller: not counted
    t.published(1.0)
    t.command(1.25)           # first command: counting starts with the next sample
    t.published(2.0)          # no answer: a miss
    t.published(3.0)
    t.command(3.1)            # answer, 0.1 s
    t.command(3.2)            # a second command in the same window
    t.published(4.0)          # still open: left out
    s = t.summary()
    assert (s['samples'], s['answered'], s['extra_commands']) == (2, 1, 1)
    assert s['miss_fraction'] == 0.5
    assert s['latency_s']['max'] == pytest.approx(0.1)


def test_warmup_leaves_out_the_first_seconds_after_the_first_command():
    t = LoopTiming(warmup=1.0)
    t.published(0.0)
    t.command(0.1)
    for k in range(1, 5):     # samples at 0.5 .. 2.0 s, each answered after 10 ms
        t.published(k * 0.5)
        t.tick(0.001 * k, 0)
        t.command(k * 0.5 + 0.01)
    s = t.summary()
    assert s['samples'] == 2 and s['miss_fraction'] == 0.0
    assert s['tick_lateness_s']['max'] == pytest.approx(0.004)


def test_close_ends_the_count_the_samples_after_it_are_not_misses():
    t = LoopTiming()
    t.command(0.0)
    for k in range(1, 4):     # three answered samples
        t.published(float(k))
        t.command(k + 0.1)
    t.published(4.0)          # out when the stop came: left out, as the open sample is
    t.close()
    t.command(4.1)
    for k in range(5, 9):     # the peers stopped: no answers, and a late tick
        t.published(float(k))
        t.tick(0.5, 1)
    s = t.summary()
    assert (s['samples'], s['answered'], s['miss_fraction'], s['overruns']) == (3, 3, 0.0, 0)
    assert s['tick_lateness_s']['max'] is None


def test_plant_simulator_reproduces_the_headless_loop():
    setup = ClosedLoopSetup(duration=0.5, plant_dt=0.0005)
    expected = run_closed_loop(setup).series
    sim = PlantSimulator(setup.plant, setup.sensors, setup.initial_state, setup.plant_dt)
    controller, reference = Controller(setup.controller), ReferenceGenerator(setup.reference)
    for k in range(len(expected['time'])):
        assert sim.state == (expected['q1'][k], expected['q2'][k], expected['dq1'][k],
                             expected['dq2'][k])
        t = k * sim.period
        u = controller.step(t, sim.measure(), reference.sample(t), sim.period).torque
        sim.advance(u)
    assert sim.substeps == 2 and sim.ticks == 500


@pytest.mark.parametrize('state', [(0.0, 1.0), (0.0, math.nan, 0.0, 0.0)])
def test_plant_simulator_refuses_a_bad_initial_state(state):
    with pytest.raises(ParameterError, match='initial_state'):
        PlantSimulator(PlantParams(), SensorParams(), state, 0.001)


def test_plant_simulator_needs_a_whole_number_of_steps_per_sample():
    with pytest.raises(ParameterError, match='whole multiple'):
        PlantSimulator(PlantParams(), SensorParams(sample_rate=300.0), (0, math.pi, 0, 0), 0.001)
