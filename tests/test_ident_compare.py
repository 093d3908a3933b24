# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The identified file in the controller: the params file the controller accepts, and the
side by side of `rip ident compare` (the issue's floor: swing-up and tracking succeed with
the identified P where the paper's nominal P do worse) on seeded plants of a class."""

from __future__ import annotations

import json
import math
import statistics
import subprocess
import sys

import pytest
import yaml

from rip_bringup.paramcheck import check_controller_gains, load_params_file
from rip_controller.errors import GainError
from rip_controller.gains import ControllerParams
from rip_ident.errors import IdentError
from rip_ident.fit import FitResult
from rip_ident.paramfile import load_base, write_params
from rip_model.params import PlantParams
from rip_studies import ident_compare as ic


def fit_result(values: dict[str, float]) -> FitResult:
    return FitResult(values, {n: 0.01 * v for n, v in values.items()},
                     {'arm': 0.01, 'pendulum': 0.001}, 100, 0, ['bags/a'])


def controller_from(path) -> ControllerParams:
    """The controller section as `rip launch --params` checks it."""
    section = load_params_file(path, ['plant', 'controller'])['controller']
    check_controller_gains(section, str(path))
    gains = set(ControllerParams().flat())
    return ControllerParams().with_values(**{k: v for k, v in section.items() if k in gains})


def test_a_narrow_region_g_below_zero_gets_angles_inside_it_and_the_controller_takes_the_file(tmp_path):
    # P4 / P3 = 0.9: G < 0 only for |q2| < arccos(0.9) = 0.451 rad, inside the default
    # fall_angle 0.7, so the paper's angles would be refused.
    values = {**PlantParams().as_dict(), 'P3': 0.0185, 'P4': 0.9 * 0.0185}
    edge = math.acos(0.9)
    with pytest.raises(GainError):
        ControllerParams().with_values(**{f'model.{k}': v for k, v in values.items()})
    base = load_base('src/rip_bringup/params/rig.yaml')
    path = write_params(tmp_path / 'my_rig.yaml', fit_result(values), base)
    params = controller_from(path)
    assert params.fall_angle == pytest.approx(0.9 * edge)
    assert params.catch_angle == pytest.approx(0.45 * edge)
    # the base's own values kept (rig.yaml: its control rate)
    assert params.model.as_dict() == values
    assert params.control_rate == base['/rip/controller']['ros__parameters']['control_rate']
    assert f'arccos(P4/P3) = {edge:.3f} rad' in path.read_text()
    # the paper's own P fit the defaults: nothing is added
    plain = write_params(tmp_path / 'paper.yaml', fit_result(PlantParams().as_dict()), base)
    section = yaml.safe_load(plain.read_text())['/rip/controller']['ros__parameters']
    assert 'fall_angle' not in section and 'catch_angle' not in section


def test_a_model_the_controller_refuses_is_an_error_and_nothing_is_written(tmp_path):
    values = {**PlantParams().as_dict(), 'P3': 0.0185, 'P4': 0.0190}   # P3 <= P4: no G < 0
    with pytest.raises(IdentError, match='controller would refuse'):
        write_params(tmp_path / 'my_rig.yaml', fit_result(values))
    assert list(tmp_path.iterdir()) == []


# The floor on a class: seeded draws 0..5 (seed 2024) of the heavy-arm class (P1 x 2, then
# each P x [0.8, 1.2]), each identified from the headless experiment; the rig's loop
# (100 Hz, one sample of delay, 4000-count encoders) with the default controller (online
# plant model on). The claim of the table in docs/how-to/identify.md: the identified P
# balance every draw the nominal P balance, and more.
@pytest.fixture(scope='module')
def heavy_arm():
    return ic.compare_class(ic.PLANT_CLASSES['heavy-arm'], 6, 2024, ic.ControlLoop(100.0, 1),
                            (True,), with_true=False, workers=1)


def test_identified_p_balance_wherever_the_nominal_p_do_and_where_they_do_not(heavy_arm):
    assert heavy_arm['identification_failed'] == []
    worst = heavy_arm['worst_identification_error']
    # P6 and P7 share their rows with the dry friction the fit also estimates
    assert all(worst[n] < (0.1 if n in ('P6', 'P7') else 0.03) for n in worst), worst
    nominal, identified = heavy_arm['summary']
    assert (nominal['model'], identified['model']) == ('nominal', 'identified')
    assert heavy_arm['paired'][True]['lost'] == []
    assert identified['balanced'] == 6
    assert nominal['balanced'] < identified['balanced']          # the nominal P do worse
    assert heavy_arm['paired'][True]['rescued'] == nominal['not_balanced_draws']
    # where both balance, over those draws: tracking as good (median rms e1 within 1.5 x), the
    # swing-up about as fast (median within 10 % and a 100 Hz period: both swing up on the
    # online estimate they start from). One draw's tracking is no statement: a run that
    # nearly loses the pendulum tracks 5x worse than its neighbour (seed 7, draw 4), and
    # which side a run lands on moves with the last bit of a libm result (a CPU without FMA).
    by = {(r['model'], r['draw']): r for r in heavy_arm['runs']}
    both = [d for d in range(6) if by[('nominal', d)]['balanced']]

    def median(model, key):
        return statistics.median(by[(model, d)][key] for d in both)
    assert len(both) >= 3
    assert median('identified', 'rms_e1_rad') <= 1.5 * median('nominal', 'rms_e1_rad')
    assert (median('identified', 'swing_up_time_s')
            <= 1.1 * median('nominal', 'swing_up_time_s') + 0.01)
    # and no identified run goes far astray (the worst over seeds 2024 and 7: 0.12 rad)
    assert max(by[('identified', d)]['rms_e1_rad'] for d in range(6)) < 0.15
    assert identified['falls'] == 0 < nominal['falls']


def test_rip_ident_compare_runs_a_files_twin_with_both_models(tmp_path):
    plant = ic.PLANT_CLASSES['heavy-arm'].draw(2024, 0)
    path = write_params(tmp_path / 'my_rig.yaml', fit_result(plant.as_dict()))
    run = subprocess.run([sys.executable, '-m', 'rip_bringup.cli', 'ident', 'compare', str(path),
                          '--online-model', 'true', '--json'],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    result = json.loads(run.stdout)
    assert result['plant'] == plant.as_dict() == result['identified']
    assert [(r['model'], r['online_model']) for r in result['runs']] == [
        ('nominal', True), ('identified', True)]
    bad = subprocess.run([sys.executable, '-m', 'rip_bringup.cli', 'ident', 'compare'],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and 'FILE or --class' in bad.stderr


def test_a_run_that_goes_safe_is_counted_safe():
    """The SAFE transitions come from the supervisor's own transitions, not from text."""
    plant = PlantParams()
    run = ic.Run(0, 'nominal', False, plant, plant.as_dict(), ic.ControlLoop(100.0, 1), 3,
                 {'arm_limit': 0.3})     # the swing-up moves the arm further: SAFE
    record = ic.run_one(run)
    assert record.safe and not record.balanced
    calm = ic.run_one(ic.Run(0, 'nominal', False, plant, plant.as_dict(),
                             ic.ControlLoop(100.0, 1), 3, {}))
    assert not calm.safe and calm.balanced
    (summary,) = ic.summarize([record, calm])
    assert summary['safe'] == 1 and summary['runs'] == 2 and summary['balanced'] == 1
