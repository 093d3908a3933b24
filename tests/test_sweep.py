# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""`rip scenario sweep` (issue 9, item 5): draws, conditions, statistics, engines, the CLI."""

import dataclasses
import io
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from rip_bringup.cli import build_parser, main
from rip_bringup.sweep import Progress, execute, plan_sweep
from rip_model.params import PlantParams
from rip_studies.scenarios import SCENARIOS, UNCERTAINTY_RANGE
from rip_studies.sweep_axes import (AXES, AXES_LIST, Condition, condition_grid, condition_labels,
                                    condition_setup)
from rip_studies.sweep_plan import (draw_plant, percentile, premise_violation, sensor_seed,
                                    summarize, uncertain_plants)
from rip_studies.sweep_runs import SweepRun

NOMINAL = PlantParams()
# Small and fast: starts near upright, 100 Hz control, scored from 1 s of 2 s.
QUICK = ['paper-case1', '--draws', '2', '--duration', '2', '--score-from', '1']


def plan(argv):
    return plan_sweep(build_parser().parse_args(['scenario', 'sweep', *argv]))


def run_cli(argv, timeout=300):
    return subprocess.run([sys.executable, '-m', 'rip_bringup.cli', 'scenario', 'sweep', *argv],
                          capture_output=True, text=True, timeout=timeout)


def without_wall_times(result):
    """The parts of a sweep result that must not depend on the engine or the machine."""
    skip = {'wall_time_s', 'sim_s_per_wall_s', 'engine'}
    out = {k: v for k, v in result.items() if k not in skip}
    out['conditions'] = [{k: v for k, v in c.items() if k != 'wall_time_s'}
                         for c in result['conditions']]
    return out


# --- statistics ---------------------------------------------------------------------------

def run_result(draw, balanced, caught, swing, rms, sat, q1=1.0):
    return SweepRun(task_id=draw, condition=0, draw=draw, balanced=balanced, caught=caught,
                    swing_up_time_s=swing, rms_e1_rad=rms, saturation_fraction=sat,
                    max_abs_q1_rad=q1, sim_time_s=10.0, wall_time_s=0.5)


def test_summary_against_hand_computed_numbers():
    results = [run_result(0, True, True, 1.0, 0.1, 0.0, q1=2.0),
               run_result(1, True, True, 2.0, 0.2, 0.1),
               run_result(2, False, True, 3.0, 0.3, 0.2, q1=2.9),
               run_result(3, False, False, None, 0.4, 0.5)]
    s = summarize(results, rejected=3)
    assert s['draws'] == 4 and s['balanced_fraction'] == 0.5
    # swing-up times sorted 1, 2, 3, inf: p50 at position 1.5 -> 2.5; p95 at 2.85 touches inf
    assert s['swing_up_time_p50_s'] == pytest.approx(2.5)
    assert s['swing_up_time_p95_s'] == math.inf and s['never_caught_draws'] == 1
    # rms 0.1 .. 0.4: p50 = 0.25, p95 at position 2.85 -> 0.3 + 0.85 * 0.1
    assert s['rms_e1_p50_rad'] == pytest.approx(0.25)
    assert s['rms_e1_p95_rad'] == pytest.approx(0.385)
    assert s['saturation_fraction_p50'] == pytest.approx(0.15)
    assert s['saturation_fraction_p95'] == pytest.approx(0.2 + 0.85 * 0.3)
    assert s['max_abs_q1_rad'] == 2.9 and s['rejected_draws'] == 3
    assert s['failed_draws'] == [2, 3]
    assert s['sim_time_s'] == 40.0 and s['wall_time_s'] == 2.0


def test_summary_leaves_out_runs_that_start_balanced():
    results = [run_result(0, True, True, None, 0.1, 0.0), run_result(1, True, True, 4.0, 0.1, 0.0)]
    s = summarize(results)
    assert s['swing_up_time_p50_s'] == 4.0 and s['swing_up_time_p95_s'] == 4.0
    assert s['never_caught_draws'] == 0 and s['failed_draws'] == []
    only_upright = summarize([results[0]])
    assert only_upright['swing_up_time_p50_s'] is None


def test_percentile_is_numpys_linear_one_on_finite_values():
    values = np.random.default_rng(5).normal(size=37)
    for q in (0, 5, 50, 95, 100):
        assert percentile(values, q) == pytest.approx(np.percentile(values, q))
    assert percentile([], 50) is None
    assert percentile([1.0, math.inf], 0) == 1.0 and percentile([1.0, math.inf], 50) == math.inf


# --- draws --------------------------------------------------------------------------------

def test_draws_are_deterministic_functions_of_seed_and_index():
    a = draw_plant(NOMINAL, 0.2, seed=7, index=3)
    assert draw_plant(NOMINAL, 0.2, seed=7, index=3) == a
    assert draw_plant(NOMINAL, 0.2, seed=8, index=3).factors != a.factors
    assert draw_plant(NOMINAL, 0.2, seed=7, index=4).factors != a.factors
    for k, (name, value) in enumerate(NOMINAL.as_dict().items()):
        assert 0.8 <= a.factors[k] <= 1.2
        assert getattr(a.plant, name) == pytest.approx(value * a.factors[k], rel=1e-12)
    assert sensor_seed(7, 3) == sensor_seed(7, 3) != sensor_seed(7, 4)


def test_uncertainty_scenario_uses_the_same_draws():
    assert UNCERTAINTY_RANGE == (1 - 0.3, 1 + 0.3)
    plants, rejected = uncertain_plants(NOMINAL, 5)
    for i, (plant, factors) in enumerate(plants):
        d = draw_plant(NOMINAL, 0.3, 2024, i)
        assert plant == d.plant and factors == d.factors
        assert all(UNCERTAINTY_RANGE[0] <= f <= UNCERTAINTY_RANGE[1] for f in factors)
    assert rejected == sum(draw_plant(NOMINAL, 0.3, 2024, i).rejected for i in range(5))


def test_same_draw_index_same_plant_under_every_condition():
    p = plan(QUICK + ['--rates', '100', '250', '--delays', '0', '1', '--noise', '0', '0.001',
                      '--spread', '0.1', '0.3'])
    assert len(p.conditions) == 2 * 2 * 2 * 2
    by_draw = {}
    for task in p.tasks:
        spread = p.conditions[task.condition].spread
        by_draw.setdefault((spread, task.draw), set()).add(
            (task.setup.plant, task.setup.sensors.seed))
    assert len(by_draw) == 2 * 2
    assert all(len(v) == 1 for v in by_draw.values())     # one plant and noise seed per draw
    # between spreads: the same direction of error where the first attempt was accepted
    for i in range(2):
        lo, hi = draw_plant(NOMINAL, 0.1, 2024, i), draw_plant(NOMINAL, 0.3, 2024, i)
        if lo.rejected == hi.rejected == 0:
            assert np.allclose((np.array(lo.factors) - 1) / 0.1,
                               (np.array(hi.factors) - 1) / 0.3)


def independent_rejections(nominal, spread, seed, index):
    """Replays draw `index`'s generator and checks the premises from their formulas."""
    rng = np.random.default_rng([seed, index])
    n = 0
    while True:
        f = 1.0 + spread * (2.0 * rng.random(7) - 1.0)
        P = [v * fi for v, fi in zip(nominal.as_dict().values(), f)]
        if P[0] * P[3] > P[2] ** 2 and P[2] > P[3]:
            return n
        n += 1


def test_rejected_draws_are_counted_and_reported_per_condition():
    near = NOMINAL.with_values(P4=0.0180)      # P3 = 0.0185: a 3 % margin to P3 <= P4
    expected = sum(independent_rejections(near, 0.3, 2024, i) for i in range(6))
    assert expected > 0
    _, rejected = uncertain_plants(near, 6)
    assert rejected == expected
    assert premise_violation(near.with_values(P4=0.0185).as_dict()).startswith('P3 <= P4')
    assert 'singular' in premise_violation({**near.as_dict(), 'P1': 0.001})
    assert premise_violation(near.as_dict()) is None
    p = plan(QUICK[:1] + ['--draws', '6', '--duration', '0.5', '--score-from', '0', '--spread',
                          '0.3', '0', '--rates', '100', '--set', 'P4=0.018'])
    zero = sum(independent_rejections(near, 0.0, 2024, i) for i in range(6))
    assert p.rejected == {0.3: expected, 0.0: zero} and zero == 0
    for task in p.tasks:
        assert task.setup.plant.P3 > task.setup.plant.P4   # no draw breaks the premises
    result, _ = execute(p, 1, None, Progress(len(p.tasks), enabled=False))
    assert [c['rejected_draws'] for c in result['conditions']] == [expected, 0]


def test_condition_grid_is_the_cartesian_product_in_axis_order():
    axes = {a: [None] for a in AXES}
    axes.update(rate_hz=[100.0, 250.0], delay_samples=[0, 1], spread=[0.2])
    grid = condition_grid(axes)
    assert [(c.rate_hz, c.delay_samples) for c in grid] == [(100.0, 0), (100.0, 1),
                                                           (250.0, 0), (250.0, 1)]
    axes.update(law=['adaptive', 'exact'], rate_hz=[100.0], delay_samples=[1])
    assert condition_labels(condition_grid(axes)) == ['adaptive, +-0.2, 100 Hz, delay 1',
                                                      'exact, +-0.2, 100 Hz, delay 1']


def test_condition_sensors_mirror_the_scenarios():
    base = SCENARIOS['paper-case1'].setup
    cond = Condition('adaptive', 'square', 0.6, 4000, 0.001, 0.2, 100.0, 1, 'none')
    s100 = condition_setup(base, cond, set())
    assert s100.sensors.velocity_from_angles and s100.sensors.velocity_cutoff_hz == 0.0
    assert s100.sensors.sample_rate == 100.0 and s100.sensors.delay_samples == 1
    assert s100.sensors.counts_per_rev == 4000 and s100.sensors.angle_noise_std == 0.001
    assert s100.controller.u_max == 0.6 and s100.controller.swing_u_max == 0.6
    assert s100.reference.type == 'square'
    assert s100.controller.delay_samples == 1 and s100.controller.control_rate == 100.0
    s250 = condition_setup(base, Condition(**{**cond.as_dict(), 'rate_hz': 250.0}), set())
    assert s250.sensors.velocity_cutoff_hz == 30.0
    ideal = condition_setup(base, Condition(**{**cond.as_dict(), 'counts_per_rev': 0}), set())
    assert not ideal.sensors.velocity_from_angles      # paper-case1: true velocities
    user = replace_sensors(base, velocity_cutoff_hz=20.0)
    assert condition_setup(user, Condition(**{**cond.as_dict(), 'rate_hz': 250.0}),
                           {'velocity_cutoff_hz'}).sensors.velocity_cutoff_hz == 20.0


def replace_sensors(setup, **changes):
    from dataclasses import replace
    return replace(setup, sensors=replace(setup.sensors, **changes))


# --- the command --------------------------------------------------------------------------

def test_json_is_one_object_with_a_condition_per_grid_point(tmp_path):
    r = run_cli(QUICK + ['--rates', '100', '250', '--delays', '0', '1', '--workers', '2',
                         '--json', '--plot', str(tmp_path)])
    assert r.returncode == 0, r.stderr
    data = json.loads(r.stdout)
    assert data['scenario'] == 'paper-case1' and len(data['conditions']) == 4
    assert data['sim_s_per_wall_s'] > 0 and data['wall_time_s'] > 0 and data['runs'] == 8
    assert data['sim_time_s'] == pytest.approx(8 * 2.0)
    keys = {'rate_hz', 'delay_samples', 'spread', 'draws', 'balanced_fraction',
            'swing_up_time_p50_s', 'swing_up_time_p95_s', 'rms_e1_p50_rad', 'rms_e1_p95_rad',
            'saturation_fraction_p50', 'rejected_draws', 'noise_std_rad', 'counts_per_rev',
            'u_max_Nm', 'reference', 'law'}
    for c in data['conditions']:
        assert keys <= set(c)
        assert c['draws'] == 2 and 0.0 <= c['balanced_fraction'] <= 1.0
    assert [(c['rate_hz'], c['delay_samples']) for c in data['conditions']] == [
        (100.0, 0), (100.0, 1), (250.0, 0), (250.0, 1)]
    assert 'sweep: 8/8 runs' in r.stderr                 # progress, plain lines off a TTY
    for name in ('balanced_fraction.png', 'swing_up_time.png', 'rms_e1.png'):
        assert (tmp_path / name).read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_progress_bar_on_a_terminal():
    class Tty(io.StringIO):
        def isatty(self):
            return True
    stream = Tty()
    progress = Progress(4, stream)
    for _ in range(4):
        progress.advance(1)
    text = stream.getvalue()
    assert text.startswith('\r[') and '100.0% 4/4 runs' in text and text.endswith('\n')


# --- figures ------------------------------------------------------------------------------

# rms e1 ranges [rad] whose log axis the default ticks labelled with overlapping 2x10^-2 ...
RMS_RANGES = [(0.0147, 0.73), (0.0316, 0.0474), (6.8e-5, 3.4e-4), (1e-5, 3.0), (0.04, 0.0404)]


@pytest.mark.parametrize('lo, hi', RMS_RANGES + [(0.0068, 0.034), (0.002, 0.0098)])
def test_log_ticks_are_in_the_range_and_apart(lo, hi):
    from rip_studies.sweep_plots import MAX_LOG_TICKS, log_ticks
    ticks = log_ticks(lo, hi)
    assert len(ticks) >= 2 and all(lo <= t <= hi for t in ticks)
    assert np.min(np.diff(np.log10(ticks))) >= np.log10(hi / lo) / MAX_LOG_TICKS


def test_log_ticks_take_the_densest_series_that_fits():
    from rip_studies.sweep_plots import log_ticks
    assert log_ticks(0.0147, 0.73) == pytest.approx([0.02, 0.05, 0.1, 0.2, 0.5])
    assert log_ticks(1e-5, 3.0) == pytest.approx([1e-5, 1e-4, 1e-3, 1e-2, 0.1, 1.0])
    assert log_ticks(2e-9, 3e3) == pytest.approx([1e-8, 1e-5, 1e-2, 10.0])  # n-th
    assert log_ticks(0.0316, 0.0474) == pytest.approx([0.032, 0.036, 0.04, 0.044])  # even


@pytest.mark.parametrize('lo, hi', RMS_RANGES)
def test_rms_histogram_labels_are_plain_numbers_apart(lo, hi, tmp_path, monkeypatch):
    """rms_e1.png as written: its x tick labels, rendered, do not overlap."""
    import matplotlib.pyplot as plt
    from rip_studies.sweep_plots import write_sweep_figures
    close, figures = plt.close, []
    monkeypatch.setattr(plt, 'close', figures.append)       # keep the figures to look at
    runs = [run_result(i, True, True, 1.0, float(v), 0.0)
            for i, v in enumerate(np.geomspace(lo, hi, 10))]
    paths = write_sweep_figures([summarize(runs)], [runs], ['a'], tmp_path)
    assert paths[2].name == 'rms_e1.png'
    fig = figures[2]
    renderer = fig.canvas.get_renderer()
    labels = [t for t in fig.axes[0].get_xticklabels(which='both') if t.get_text()]
    boxes = sorted((t.get_window_extent(renderer) for t in labels), key=lambda b: b.x0)
    for f in figures:
        close(f)
    assert len(boxes) >= 2
    assert all(a.x1 < b.x0 for a, b in zip(boxes, boxes[1:])), [t.get_text() for t in labels]
    for t in labels:                     # 0.02, 1e-05: no 2x10^-2
        float(t.get_text().replace('\N{MINUS SIGN}', '-'))


def test_same_seeds_same_results_on_every_engine():
    """In-process, a local process pool and a Dask LocalCluster give identical results."""
    distributed = pytest.importorskip('distributed')
    argv = QUICK + ['--rates', '100', '250', '--noise', '0', '0.002']
    p = plan(argv)
    serial, _ = execute(p, 1, None, Progress(len(p.tasks), enabled=False))   # this process
    pool = run_cli(argv + ['--json', '--workers', '2'])
    with distributed.LocalCluster(processes=True, n_workers=2, threads_per_worker=1,
                                  host='127.0.0.1', dashboard_address=None) as cluster:
        dask = run_cli(argv + ['--json', '--cluster', cluster.scheduler_address])
    results = [json.loads(json.dumps(serial))]
    for r in (pool, dask):
        assert r.returncode == 0, r.stderr
        results.append(json.loads(r.stdout))
    assert results[2]['engine'].startswith('dask tcp://127.0.0.1:')
    assert without_wall_times(results[0]) == without_wall_times(results[1])
    assert without_wall_times(results[0]) == without_wall_times(results[2])
    # the seeded noise changes the runs: the comparison covers the sensor seeds too
    quiet, noisy = results[0]['conditions'][0], results[0]['conditions'][2]
    assert (quiet['noise_std_rad'], noisy['noise_std_rad']) == (0.0, 0.002)
    assert quiet['rate_hz'] == noisy['rate_hz'] and quiet['rms_e1_p50_rad'] != noisy['rms_e1_p50_rad']


def test_require_balanced_sets_the_exit_code():
    # 0.01 N m cannot lift the pendulum in 3 s: no draw balances
    weak = ['swing-up', '--draws', '1', '--duration', '3', '--score-from', '1', '--rates', '100',
            '--u-max', '0.01', '--workers', '1']
    low = run_cli(weak + ['--require-balanced', '0.5'])
    assert low.returncode == 1, low.stderr
    assert 'balanced in less than 0.5' in low.stderr and 'Traceback' not in low.stderr
    assert run_cli(weak + ['--require-balanced', '0']).returncode == 0


@pytest.mark.parametrize('argv, message', [
    (['--draws', '0'], '--draws must be >= 1'),
    (['--draws', 'many'], "--draws: 'many' is not a whole number"),
    (['--spread', '1.0'], "--spread: '1.0' must be in [0, 1)"),
    (['--spread', '-0.1'], 'must be in [0, 1)'),
    (['--rates', '0'], "--rates: '0' must be > 0 Hz"),
    (['--rates', 'fast'], 'is not a number'),
    (['--rates', '333'], 'not a whole multiple'),
    (['--rates', '100', '100'], '--rates lists 100 twice'),
    (['--delays', '1.5'], 'is not a whole number'),
    (['--noise', 'nan'], 'not a finite number'),
    (['--counts', '-1'], 'must be a whole number >= 0'),
    (['--u-max', '0'], 'must be > 0 N m'),
    (['--reference', 'triangle'], 'must be one of'),
    (['--law', 'bogus'], '--law bogus'),
    (['--set', 'sample_rate=100'], 'use --rates'),
    (['--set', 'bogus=1'], 'unknown parameter'),
    (['--score-from', '5'], 'before the scoring window'),
    (['--workers', '0'], '--workers must be >= 1'),
    (['--require-balanced', '1.5'], 'must be in [0, 1]'),
    (['--seed', '-1'], '--seed must be >= 0'),
    (['--draws'], 'expected one argument'),
])
def test_bad_input_is_one_line_and_exit_code_2(argv, message, capsys):
    try:
        code = main(['scenario', 'sweep', *QUICK, *argv])
    except SystemExit as exc:       # argparse's own errors
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and message in err, err


def test_unknown_scenario_from_the_command_line():
    r = run_cli(['nope'])
    assert r.returncode == 2 and 'unknown scenario' in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and 'Traceback' not in r.stderr


def test_every_axis_is_an_option_a_condition_field_and_a_refused_set_name(capsys):
    """An axis added to AXES_LIST is known to the command, the grid and the --set check."""
    assert [f.name for f in dataclasses.fields(Condition)] == list(AXES)
    with pytest.raises(SystemExit):
        main(['scenario', 'sweep', '--help'])
    usage = capsys.readouterr().out
    assert [a.flag for a in AXES_LIST if a.flag not in usage] == []
    for axis in AXES_LIST:
        for key in axis.owns:
            assert main(['scenario', 'sweep', 'paper-case1', '--set', f'{key}=1']) == 2
            assert axis.flag in capsys.readouterr().err, key
