"""The plant node's pure parts: loop timing accounting and the plant simulator."""

import math

import numpy as np
import pytest

from rip_controller.closed_loop import ClosedLoopSetup, run_closed_loop
from rip_controller.reference import ReferenceGenerator
from rip_controller.supervisor import Controller
from rip_sim.errors import ParameterError
from rip_sim.loop_timing import LoopTiming, TickGrid
from rip_sim.params import PlantParams
from rip_sim.plant import PlantSimulator
from rip_sim.sensors import SensorParams


def plant_ticks(dispatch: np.ndarray, period: float) -> tuple[int, int]:
    """Samples published and overruns of the real-time plant's tick rule, as plant_node runs it."""
    grid, ticks, samples, overruns = TickGrid(period, dispatch[0]), 0, 1, 0
    for now in dispatch[1:]:
        behind = grid.slot(now) - ticks
        if behind <= 0:
            continue
        overruns += behind > 1
        ticks += behind
        samples += 1
    return samples, overruns


def test_timer_jitter_below_half_a_period_never_skips_a_sample():
    # ticks due every T, each dispatched 0..0.45 T after its due time; the first one late
    # (0.45 T): a grid started there would put the sooner ones a period back
    rng = np.random.default_rng(7)
    period, n = 1e-3, 20000
    delay = rng.uniform(0.0, 0.45 * period, n)
    delay[0] = 0.45 * period
    samples, overruns = plant_ticks(np.arange(n) * period + delay, period)
    assert (samples, overruns) == (n, 0)


def test_a_tick_late_by_more_than_half_a_period_is_one_overrun_and_time_catches_up():
    period = 1e-3
    due = np.arange(100) * period
    dispatch = due + 0.1 * period
    dispatch[50] += 2.3 * period        # a stall: tick 50 comes after tick 52 was due
    dispatch[51:53] = dispatch[50]      # the timer's missed ticks fire at once behind it
    samples, overruns = plant_ticks(dispatch, period)
    assert overruns == 1 and samples == 100 - 2   # periods 50-52 integrated in one tick
    grid = TickGrid(period, dispatch[0])
    assert [grid.slot(t) for t in dispatch[:50]] == list(range(50))
    assert grid.slot(dispatch[50]) == 52
    assert grid.lateness(50, dispatch[50]) == pytest.approx(2.3 * period)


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
