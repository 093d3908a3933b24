# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The headless loop runs the controller's compiled step inside a compiled loop; the node
runs the same step one sample at a time from Python; without numba the same source runs
interpreted. All three must give the same numbers, to the bit."""

import json
import os
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from rip_controller.closed_loop import SERIES_FIELDS, run_closed_loop, synchronized
from rip_controller.reference import evaluate
from rip_controller.supervisor import Controller
from rip_core.jit import COMPILED
from rip_model.effects import PlantEffects
from rip_model.pushes import PushParams
from rip_sim.plant import PlantSimulator
from rip_studies.scenarios import SCENARIOS

# swing-up, catch, LQR stage, blend and the adaptive law, with a delay and a noisy encoder
SETUP = synchronized(replace(
    SCENARIOS['swing-up'].setup, duration=3.0,
    sensors=replace(SCENARIOS['swing-up'].setup.sensors, sample_rate=250.0, delay_samples=1,
                    angle_noise_std=0.001, seed=3),
    controller=SCENARIOS['swing-up'].setup.controller.with_values(delay_samples=1)))

INTERPRETED = '''
import json, sys
from rip_controller.closed_loop import run_closed_loop
from test_compiled_loop import SETUP
run = run_closed_loop(SETUP)
json.dump({k: v.tolist() for k, v in run.series.items()}, sys.stdout)
'''


def stepwise(setup) -> dict[str, np.ndarray]:
    """The loop as the node graph runs it: Controller.step once per sample from Python."""
    plant = PlantSimulator(setup.plant, setup.sensors, setup.initial_state, setup.plant_dt,
                           setup.effects, setup.random_pushes)
    controller = Controller(setup.controller)
    rows, applied = [], None
    for k in range(int(round(setup.duration / plant.period))):
        t = plant.time_of(k)
        x = plant.state
        ref = evaluate(setup.reference, t)
        out = controller.step(t, plant.measure(), ref, plant.period, applied)
        law = out.law
        rows.append((t, *x, ref[0], out.torque, out.mode.index,
                     *((law.y, law.e1, law.e2, law.F_hat, law.G_hat) if law else (np.nan,) * 5),
                     *out.weight_norms))
        applied = out.torque
        plant.advance(applied)
    return dict(zip(SERIES_FIELDS, np.array(rows).T))


def test_the_run_catches_so_that_every_stage_is_compared():
    modes = run_closed_loop(SETUP).series['mode']
    assert {1.0, 2.0} <= set(np.unique(modes))


# every effect of a real rig on (rip_model.effects, .pushes, the sensors' zero offsets)
RIG_EFFECTS = replace(
    SETUP, effects=PlantEffects(coulomb_arm=0.05, coulomb_pendulum=0.002, stiction_ratio=1.5,
                                deadzone=0.03, arm_spring=0.01),
    random_pushes=PushParams(push_rate=2.0, push_torque=0.05, push_duration=0.1),
    sensors=replace(SETUP.sensors, arm_zero_offset=0.1, pendulum_zero_offset=-0.03))


@pytest.mark.parametrize('setup', [SETUP, RIG_EFFECTS], ids=['paper', 'rig-effects'])
def test_the_stepwise_controller_equals_the_compiled_loop(setup):
    loop = run_closed_loop(setup).series
    steps = stepwise(setup)
    for name in SERIES_FIELDS:
        np.testing.assert_array_equal(steps[name], loop[name], err_msg=name)


@pytest.mark.skipif(not COMPILED, reason='numba not installed')
def test_the_compiled_loop_equals_the_interpreted_source(tmp_path):
    env = dict(os.environ, NUMBA_DISABLE_JIT='1', NUMBA_CACHE_DIR=str(tmp_path),
               PYTHONPATH=os.path.dirname(__file__))
    out = subprocess.run([sys.executable, '-c', INTERPRETED], capture_output=True, text=True,
                         env=env, timeout=300, check=True)
    interpreted = json.loads(out.stdout)
    compiled = run_closed_loop(SETUP).series
    for name in SERIES_FIELDS:
        np.testing.assert_array_equal(np.array(interpreted[name], dtype=float), compiled[name],
                                      err_msg=name)
