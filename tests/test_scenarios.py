# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The paper's scenarios as tests: each must reach its floors (issue: controllers core)."""

import json
import subprocess
import sys

import pytest

from rip_studies.errors import OverrideError
from rip_studies.scenarios import SCENARIOS, apply_overrides, evaluate


@pytest.mark.parametrize('name', ['paper-case1', 'paper-case2', 'rig-100hz', 'swing-up',
                                  'fast-sine', 'uncertainty'])
def test_scenario_reaches_its_floors(name):
    scenario = SCENARIOS[name]
    result = evaluate(scenario, scenario.setup)
    assert result['balanced'], result.get('transitions')
    assert result['passed'], result['floors']


def test_paper_case1_floors_explicitly():
    r = evaluate(SCENARIOS['paper-case1'], SCENARIOS['paper-case1'].setup)
    assert r['swing_up_time_s'] is None
    assert r['rms_e1_rad'] <= 0.06 and r['max_abs_q2_rad'] <= 0.03


def test_exact_model_law_tracks_at_least_as_well():
    setup = apply_overrides(SCENARIOS['paper-case1'].setup, {'law': 'exact'})
    r = evaluate(SCENARIOS['paper-case1'], setup)
    assert r['balanced'] and r['rms_e1_rad'] <= 0.06


def test_overrides_route_to_the_right_parameters():
    setup = apply_overrides(SCENARIOS['rig-100hz'].setup,
                            {'P5': 0.6, 'model.P5': 0.55, 'k3': 20, 'amplitude': 0.3,
                             'angle_noise_std': 0.001})
    assert setup.plant.P5 == 0.6 and setup.controller.model.P5 == 0.55
    assert setup.controller.k3 == 20.0 and setup.reference.amplitude == 0.3
    assert setup.sensors.angle_noise_std == 0.001
    with pytest.raises(OverrideError, match='unknown parameter'):
        apply_overrides(setup, {'bogus': 1})
    with pytest.raises(OverrideError, match='condition \\(18\\)'):
        apply_overrides(setup, {'k2': 0.1})


def test_cli_json_output():
    result = subprocess.run([sys.executable, '-m', 'rip_bringup.cli', 'scenario', 'run',
                             'paper-case1', '--json', '--duration', '8', '--set', 'k3=20'],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    for key in ('scenario', 'balanced', 'swing_up_time_s', 'rms_e1_rad', 'max_abs_q2_rad',
                'max_abs_u_Nm', 'rms_u_Nm', 'sim_time_s', 'wall_time_s'):
        assert key in data
    assert data['sim_time_s'] == pytest.approx(8.0) and data['balanced']


def test_cli_plot_writes_figures(tmp_path):
    result = subprocess.run([sys.executable, '-m', 'rip_bringup.cli', 'scenario', 'run',
                             'swing-up', '--duration', '6', '--plot', str(tmp_path)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    for name in ('tracking.png', 'adaptation.png'):
        assert (tmp_path / name).read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_cli_unknown_scenario_is_one_line():
    result = subprocess.run([sys.executable, '-m', 'rip_bringup.cli', 'scenario', 'run', 'nope'],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and 'unknown scenario' in result.stderr
    assert 'Traceback' not in result.stderr


def test_a_floor_names_a_metric_of_the_run_record():
    from rip_studies.metrics import RunMetrics
    from rip_studies.scenarios import Floor
    assert {f.metric for s in SCENARIOS.values() for f in s.floors} <= set(RunMetrics.names())
    with pytest.raises(ValueError, match="'rms_e1': not a metric"):
        Floor('rms_e1', '<=', 0.05)
    with pytest.raises(ValueError, match='not'):
        Floor('rms_e1_rad', '<', 0.05)
