# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Mode supervisor transitions and the swing-up law."""

import math
from dataclasses import replace

import pytest

from rip_controller.gains import ControllerParams
from rip_controller.supervisor import Controller, Mode
from rip_controller.swingup import SwingUp
from rip_model.dynamics import pendulum_energy
from rip_model.integrate import rk4_step
from rip_model.params import PlantParams
from rip_msgs.names import MODES

REF = (0.0, 0.0, 0.0)
HANGING = (0.0, math.pi, 0.0, 0.0)
UPRIGHT = (0.0, 0.05, 0.0, 0.0)


def modes(transitions):
    return [(t.source, t.target) for t in transitions]


def test_modes_match_the_topic_contract():
    assert [m.value for m in Mode] == list(MODES)
    assert [m.index for m in Mode] == [0, 1, 2, 3]


def test_autostart_swing_up_catch_and_fall():
    c = Controller()
    out = c.step(0.0, HANGING, REF, 1e-3)
    assert out.mode is Mode.SWING_UP and modes(out.transitions) == [(Mode.IDLE, Mode.SWING_UP)]
    out = c.step(1.0, UPRIGHT, REF, 1e-3)
    assert out.mode is Mode.BALANCE and 'caught' in out.transitions[0].reason
    assert out.law is not None
    out = c.step(2.0, (0.0, 0.9, 0.0, 0.0), REF, 1e-3)
    assert out.mode is Mode.SWING_UP and 'fell' in out.transitions[0].reason
    assert out.transitions[0].fell
    assert not any(tr.fell for tr in c.transitions[:-1])   # start and catch are not falls


def test_the_last_fall_allowed_goes_safe_and_is_a_fall():
    c = Controller(replace(ControllerParams(), max_falls=1))
    c.step(0.0, HANGING, REF, 1e-3)
    c.step(1.0, UPRIGHT, REF, 1e-3)
    out = c.step(2.0, (0.0, 0.9, 0.0, 0.0), REF, 1e-3)
    assert out.mode is Mode.SAFE and out.transitions[0].fell


def test_no_catch_when_the_pendulum_is_too_fast():
    c = Controller()
    c.step(0.0, HANGING, REF, 1e-3)
    assert c.step(0.1, (0.0, 0.05, 0.0, 20.0), REF, 1e-3).mode is Mode.SWING_UP


def test_idle_without_autostart_outputs_zero_until_started():
    c = Controller(autostart=False)
    out = c.step(0.0, HANGING, REF, 1e-3)
    assert out.mode is Mode.IDLE and out.torque == 0.0
    c.start(0.1)
    assert c.step(0.2, HANGING, REF, 1e-3).mode is Mode.SWING_UP


@pytest.mark.parametrize('state, reason', [
    ((0.0, float('nan'), 0.0, 0.0), 'non-finite state'),
    ((0.0, 0.05, float('inf'), 0.0), 'non-finite state'),
    ((7.0, 0.05, 0.0, 0.0), 'beyond arm_limit'),
])
def test_safe_on_bad_state_until_reset(state, reason):
    c = Controller()
    c.step(0.0, UPRIGHT, REF, 1e-3)
    out = c.step(0.1, state, REF, 1e-3)
    assert out.mode is Mode.SAFE and out.torque == 0.0 and reason in out.transitions[-1].reason
    # stays SAFE even when the state is fine again
    assert c.step(0.2, UPRIGHT, REF, 1e-3).mode is Mode.SAFE
    c.reset(0.3)
    assert c.mode is Mode.IDLE
    assert c.step(0.4, UPRIGHT, REF, 1e-3).mode is Mode.BALANCE


def test_safe_on_non_finite_torque():
    c = Controller(ControllerParams(lqr_catch=False))
    c.step(0.0, UPRIGHT, REF, 1e-3)
    # a pendulum speed the law's arithmetic overflows on (finite, so the state test passes)
    out = c.step(0.1, (0.0, 0.0, 0.0, 1e308), REF, 1e-3)
    assert out.mode is Mode.SAFE and out.torque == 0.0
    assert 'non-finite torque' in out.transitions[-1].reason


def test_reset_restores_initial_weights():
    c = Controller(ControllerParams(lqr_catch=False))
    w0 = c.law.w_f.copy()
    for k in range(100):
        c.step(0.001 * k, (0.1, 0.05, 0.3, -0.2), (0.5, 0.0, 0.0), 1e-3)
    assert not (c.law.w_f == w0).all()
    c.reset(1.0)
    assert (c.law.w_f == w0).all()


def test_structural_parameter_change_rebuilds_the_law():
    c = Controller()
    c.set_params(ControllerParams(hidden_neurons=20))
    assert len(c.law.w_f) == 20
    c.set_params(ControllerParams(hidden_neurons=20, law='exact'))
    assert c.law.weight_norms == (0.0, 0.0)


def test_swing_up_kicks_a_resting_pendulum_and_pumps_energy():
    params = ControllerParams()
    assert SwingUp(params).torque(params, HANGING) == pytest.approx(0.5 * params.swing_u_max)
    plant = PlantParams()
    x = (0.0, math.pi - 0.01, 0.0, 0.0)
    energies = []
    swing = SwingUp(params)
    for k in range(2500):
        x = rk4_step(plant, x, swing.torque(params, x), 0.0, 1e-3)
        energies.append(pendulum_energy(plant, x[1], x[3]))
    # the energy gap to upright closes: -2 P5 at rest, close to 0 after 2.5 s
    assert energies[0] < -0.9 * 2 * plant.P5
    assert max(energies) > -0.1
