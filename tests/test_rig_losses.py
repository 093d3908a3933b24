# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The controller against the rig's effects: the pendulum zero's estimate, the feed-forward of
the torque losses and the catch test's arm margin (rip_controller.zero_offset,
rip_controller.compensation, rip_controller.supervisor).

The references are closed forms: the arm's equilibrium under an uncorrected offset is
e1 = (k2 / k1) delta; the dead-zone's and the friction's inverses compose to the identity
for commands well away from zero; an arm that cannot stop inside the margin is refused.
"""

import math
from dataclasses import replace

import numpy as np
import pytest

from rip_controller.closed_loop import ClosedLoopSetup, run_closed_loop
from rip_controller.compensation import TORQUE_SCALE, compensated_torque
from rip_controller.errors import GainError
from rip_controller.gains import ControllerParams
from rip_controller.laws import LqrLaw
from rip_controller.reference import ReferenceParams
from rip_controller.supervisor import Controller, Mode
from rip_controller.zero_offset import WARM_UP, zero_offset_state, zero_offset_update
from rip_model.effects import deadzone_torque
from rip_sim.sensors import SensorParams, rig_sensors

STILL = ReferenceParams(type='constant', amplitude=0.0)
LOSSES = dict(coulomb_arm=0.05, stiction_ratio=1.5, deadzone=0.03)


def _hold(offset: float, controller: ControllerParams, sensors: SensorParams,
          duration: float = 40.0):
    """The closed loop holding a constant reference from near upright."""
    return run_closed_loop(ClosedLoopSetup(
        sensors=replace(sensors, pendulum_zero_offset=offset), duration=duration,
        controller=controller.with_values(control_rate=sensors.sample_rate,
                                          delay_samples=sensors.delay_samples),
        reference=STILL, initial_state=(0.0, 0.05, 0.0, 0.0)))


def _balance(offset: float, controller: ControllerParams, sensors: SensorParams,
             duration: float = 40.0) -> dict:
    run = _hold(offset, controller, sensors, duration)
    assert all(t.target is Mode.BALANCE for t in run.transitions[1:]), run.transitions
    return run.series


RIGS = {'ideal 1 kHz': SensorParams(sample_rate=1000.0),
        'rig 100 Hz, one sample late': rig_sensors(100.0, delay_samples=1, seed=3)}


@pytest.mark.parametrize('offset', [0.03, -0.03])
@pytest.mark.parametrize('sensors', RIGS.values(), ids=RIGS)
def test_an_uncorrected_offset_moves_the_arm_by_k2_over_k1_times_it(sensors, offset):
    p = ControllerParams(pendulum_offset_time=0.0)
    s = _balance(offset, p, sensors, duration=30.0)
    late = s['time'] >= 20.0
    # y -> 0 with the pendulum truly upright (e2 = -delta): e1 = (k2 / k1) delta, q1 = -e1;
    # the adaptive law's y settles near 0 only as far as its leakage lets it
    expected = -(p.k2 / p.k1) * offset
    assert np.mean(s['q1'][late]) == pytest.approx(expected, rel=0.25)
    assert abs(np.mean(s['q2'][late])) < 0.1 * abs(offset)   # the pendulum truly upright


@pytest.mark.parametrize('offset', [0.03, -0.03])
@pytest.mark.parametrize('sensors', RIGS.values(), ids=RIGS)
def test_the_lqr_holds_an_uncorrected_offset_where_its_arm_clip_allows(sensors, offset):
    # u = -K (e1, q2, e1', q2') = 0 with the pendulum truly upright (the encoder reads
    # delta): e1 = q1 - q_d = -(K_q2 / K_q1) delta, an equilibrium only if the clip of e1 is
    # wider. 0.03 rad needs about 0.56 rad: the default clip holds it, a clip of 0.5 rad
    # leaves the LQR none and the arm runs to its limit.
    # With a quantised pendulum angle the torque dithers between counts (at 100 Hz one count
    # in a period is 0.16 rad/s of velocity) and the arm rests where the dither's mean torque
    # is zero: within about three counts of q2, times K_q2 / K_q1, of the exact point.
    p = ControllerParams(law='lqr', pendulum_offset_time=0.0).with_values(
        control_rate=sensors.sample_rate, delay_samples=sensors.delay_samples)
    gain = LqrLaw(p).design.gain
    lean = -(gain[1] / gain[0]) * offset
    assert 0.5 < abs(lean) < p.lqr_arm_error_max
    counts = sensors.counts_per_rev
    band = 3.0 * abs(gain[1] / gain[0]) * 2.0 * math.pi / counts if counts else 0.0
    s = _balance(offset, p, sensors, duration=30.0)
    late = s['time'] >= 20.0
    assert np.mean(s['q1'][late]) == pytest.approx(lean, rel=0.01, abs=band)
    assert np.ptp(s['q1'][late]) < 0.01        # at rest
    # with the clip at 0.5 rad the arm term cannot cancel K_q2 delta: the arm drifts on, to
    # its limit or on its way there
    clipped = _hold(offset, p.with_values(lqr_arm_error_max=0.5), sensors, duration=30.0)
    arm = clipped.series['q1'][clipped.series['time'] >= 20.0]
    assert (clipped.transitions[-1].target is Mode.SAFE
            and 'arm' in clipped.transitions[-1].reason) or np.ptp(arm) > 0.2


@pytest.mark.parametrize('offset', [0.03, -0.03, 0.08])
@pytest.mark.parametrize('sensors', RIGS.values(), ids=RIGS)
def test_the_estimated_offset_brings_the_arm_back_to_its_reference(sensors, offset):
    # no friction on this plant and none learnt: the at-rest part of a friction fed forward
    # (a few mN m the online model reads into a plant without any) moves where the arm rests
    p = ControllerParams(arm_friction_learning=False)
    s = _balance(offset, p, sensors)
    late = s['time'] >= 30.0
    arm = np.mean(s['q1'][late])
    # the arm's mean is -(k2 / k1) (delta - delta_hat): within 2 mrad of delta
    assert abs(arm) * p.k1 / p.k2 < 0.002, arm


def test_the_estimate_starts_from_the_configured_offset_and_a_reset_returns_there():
    c = Controller(ControllerParams(pendulum_offset=0.02))
    assert c.pendulum_zero_offset == 0.02
    c.zero_offset[0] = 0.05
    c.reset(0.0)
    assert c.pendulum_zero_offset == 0.02
    c.set_params(c.params.with_values(pendulum_offset=-0.01))
    assert c.pendulum_zero_offset == -0.01
    with pytest.raises(GainError, match='pendulum_offset_limit'):
        ControllerParams(pendulum_offset=0.2, pendulum_offset_limit=0.1)


def test_the_estimator_holds_during_warm_up_and_clips_to_its_limit():
    state = zero_offset_state(0.0)
    period, tau, limit = 0.01, 0.5, 0.04
    steps_warm = int(WARM_UP * tau / period) - 1
    for _ in range(steps_warm):
        zero_offset_update(state, tau, limit, 0.02, 0.01, 0.5, 0.001, 0.3, 0.0, 0.0, period)
    assert state[0] == 0.0
    for _ in range(20 * steps_warm):
        zero_offset_update(state, tau, limit, 0.02, 0.01, 0.5, 0.001, 0.3, 0.0, 0.0, period)
    assert state[0] == limit
    zero_offset_update(state, 0.0, limit, 0.02, 0.01, 0.5, 0.001, -0.3, 0.0, 0.0, period)
    assert state[0] == limit   # tau 0: kept


@pytest.mark.parametrize('u', [-0.6, -0.07, 0.04, 0.1, 0.5])
@pytest.mark.parametrize('velocity', [-1.0, 1.0])
def test_the_compensation_inverts_the_dead_zone_and_the_friction(u, velocity):
    c, d = 0.05, 0.03
    sent = compensated_torque(u, velocity, c, d, 0.05, 10.0)
    friction = c * math.copysign(1.0, velocity)        # the arm moving: kinetic friction
    delivered = deadzone_torque(sent, d) - friction
    # u exactly, but for the smoothing of the inverse: d (1 - tanh(|u_f| / u_s)) short
    motor = u + friction
    short = d * (1.0 - math.tanh(abs(motor) / TORQUE_SCALE))
    assert delivered == pytest.approx(u - math.copysign(short, motor), abs=1e-6)
    assert compensated_torque(u, velocity, 0.0, 0.0, 0.05, 10.0) == u
    assert compensated_torque(u, velocity, c, d, 0.05, 0.2) == pytest.approx(
        max(-0.2, min(0.2, sent)))


def test_an_arm_at_rest_gets_the_friction_in_the_direction_pushed():
    c = 0.05
    for u in (-0.01, 0.01):
        sent = compensated_torque(u, 0.0, c, 0.0, 0.05, 10.0)
        motor = u + c * math.tanh(u / TORQUE_SCALE)
        assert sent == pytest.approx(motor)
        assert abs(motor) > abs(u) and motor * u > 0
    assert not math.isfinite(compensated_torque(math.nan, 0.0, c, 0.03, 0.05, 10.0))


RATES = {'1 kHz': rig_sensors(1000.0, seed=1),
         '100 Hz, one sample late': rig_sensors(100.0, delay_samples=1, seed=1)}


def _cycle(sensors: SensorParams, **controller) -> tuple[float, float]:
    """Peak-to-peak arm and pendulum [rad] after 10 s of balancing with the losses."""
    from rip_model.effects import PlantEffects
    setup = ClosedLoopSetup(
        sensors=sensors, duration=30.0, reference=STILL, effects=PlantEffects(**LOSSES),
        controller=ControllerParams(control_rate=sensors.sample_rate,
                                    delay_samples=sensors.delay_samples, **controller),
        initial_state=(0.0, 0.1, 0.0, 0.0))
    s = run_closed_loop(setup).series
    late = s['time'] >= 10.0
    assert np.all(s['mode'][late] == Mode.BALANCE.index)
    return float(np.ptp(s['q1'][late])), float(np.ptp(s['q2'][late]))


@pytest.mark.parametrize('law', ['adaptive', 'exact'])
@pytest.mark.parametrize('sensors', RATES.values(), ids=RATES)
def test_the_fed_in_losses_shrink_the_stick_slip_cycle_below_the_floor(sensors, law):
    arm, pendulum = _cycle(sensors, law=law, arm_friction_compensation=LOSSES['coulomb_arm'],
                           deadzone_compensation=LOSSES['deadzone'])
    assert arm <= 0.08 and pendulum <= 0.012, (arm, pendulum)


@pytest.mark.parametrize('law', ['adaptive', 'exact'])
@pytest.mark.parametrize('sensors', RATES.values(), ids=RATES)
def test_the_learnt_friction_shrinks_the_stick_slip_cycle_below_the_floor(sensors, law):
    # told nothing: the online model learns the arm's friction while the pendulum balances
    # and the command makes up for it
    arm, pendulum = _cycle(sensors, law=law)
    assert arm <= 0.08 and pendulum <= 0.012, (arm, pendulum)


def test_without_the_feed_forward_the_exact_law_cycles_beyond_the_floor():
    arm, pendulum = _cycle(RATES['1 kHz'], law='exact', arm_friction_learning=False)
    assert arm > 0.08 or pendulum > 0.012, (arm, pendulum)


def test_a_catch_whose_arm_cannot_stop_inside_the_reach_is_refused():
    # pendulum near upright and slow, the arm at its reference but running towards the
    # limit: the rollout's arm cannot brake within catch_arm_reach arm_limit
    state = (1.2, 0.05, 1.5, 0.0)
    for reach, caught in ((1.0, True), (0.6, False)):
        c = Controller(ControllerParams(catch_arm_reach=reach, online_model=False))
        c.start(0.0)
        c.step(0.0, state, (1.2, 0.0, 0.0), 0.001)
        assert (c.mode is Mode.BALANCE) is caught, (reach, c.transitions)
    with pytest.raises(GainError, match='catch_arm_reach'):
        ControllerParams(catch_arm_reach=0.0)


def test_the_predictor_gets_the_torque_the_arm_gets():
    state, ref = (0.0, 0.01, 0.3, 0.0), (0.0, 0.0, 0.0)
    plain, fed = (Controller(ControllerParams(lqr_catch=False, delay_samples=1, **told))
                  for told in ({}, {'arm_friction_compensation': 0.05,
                                    'deadzone_compensation': 0.03}))
    a, b = (c.step(0.0, state, ref, 0.001) for c in (plain, fed))
    assert a.mode is b.mode is Mode.BALANCE and abs(a.torque) < 0.9   # b not clipped
    assert b.torque == pytest.approx(compensated_torque(a.torque, 0.3, 0.05, 0.03, 0.05, 1.0),
                                     abs=0.02)   # dq1 of the predicted state, not 0.3 exactly
    assert abs(b.torque - a.torque) > 0.05
    np.testing.assert_array_equal(fed.predictor.commands, plain.predictor.commands)
    assert fed.predictor.commands[-1] == a.torque


def test_the_friction_made_up_for_is_the_told_one_else_the_learnt_one_in_balance():
    # the online model's estimate set by hand: fed forward in BALANCE unless a value is told,
    # or learning or the online model is off; never in the swing-up. The online model gets
    # the motor's torque (the law's plus the friction made up for) only while it learns.
    from rip_controller.compensation import motor_torque
    from rip_controller.online_model import FRICTION
    state, ref, learnt = (0.0, 0.01, 0.3, 0.0), (0.0, 0.0, 0.0), 0.2
    cases = (({}, learnt), ({'arm_friction_compensation': 0.05}, 0.05),
             ({'arm_friction_learning': False}, 0.0), ({'online_model': False}, 0.0))
    plain = Controller(ControllerParams(lqr_catch=False, delay_samples=1,
                                        arm_friction_learning=False))
    net = plain.step(0.0, state, ref, 0.001).torque
    for extra, coulomb in cases:
        c = Controller(ControllerParams(lqr_catch=False, delay_samples=1, **extra))
        c.online_model.p_hat[FRICTION] = learnt
        out = c.step(0.0, state, ref, 0.001)
        assert out.mode is Mode.BALANCE and c.predictor.commands[-1] == net, extra
        expected = compensated_torque(net, 0.3, coulomb, 0.0, 0.05, 1.0)
        assert out.torque == pytest.approx(expected, abs=0.02), extra
        learning = extra.get('arm_friction_learning', True) and extra.get('online_model', True)
        recorded = c.online_model.sent[0]
        assert recorded == (pytest.approx(motor_torque(net, 0.3, coulomb, 0.05), abs=0.02)
                            if learning else net), extra
    hanging, swing = (0.0, math.pi - 0.2, 1.0, 0.0), []
    for learning in (True, False):
        c = Controller(ControllerParams(arm_friction_learning=learning))
        c.online_model.p_hat[FRICTION] = learnt
        c.start(0.0)
        out = c.step(0.0, hanging, ref, 0.001)
        assert out.mode is Mode.SWING_UP
        swing.append(out.torque)
    assert swing[0] == swing[1] != 0.0                  # nothing made up for in the swing-up


def test_the_offset_time_must_span_the_loop_and_a_lower_limit_holds_at_once():
    with pytest.raises(GainError, match='pendulum_offset_time'):
        ControllerParams(control_rate=100.0, pendulum_offset_time=0.1)
    ControllerParams(control_rate=100.0, pendulum_offset_time=0.0)     # no estimate: fine
    c = Controller(ControllerParams())
    c.zero_offset[0] = 0.08
    c.set_params(c.params.with_values(pendulum_offset_limit=0.05))
    assert c.pendulum_zero_offset == 0.05
