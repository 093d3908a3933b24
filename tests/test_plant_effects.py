# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The rig's effects on the true plant (rip_model.effects, .pushes, the encoders' offsets).

Checked against what can be derived - the paper's plant when every effect is off, the energy
balance with the friction's work, the dead-zone's and the cable's closed forms, the
pushes' Poisson statistics - and against an independent model of dry friction: a
discontinuous Coulomb/Stribeck law with Karnopp sticking, integrated in small Euler steps
(`stick_slip` below), which shares nothing with the plant's kernel but eq. (1).
"""

import math
from dataclasses import fields, replace

import numpy as np
import pytest

from rip_model.dynamics import mass_matrix, total_energy
from rip_model.effects import (STRIBECK_VELOCITY, PlantEffects, deadzone_torque, dry_friction,
                               friction_step_limit)
from rip_model.errors import ParameterError
from rip_model.integrate import plant_rk4_step, rk4_step
from rip_model.params import PlantParams
from rip_model.pushes import PushParams, PushTrain
from rip_sim.plant import PlantSimulator
from rip_sim.sensors import SensorModel, SensorParams

PLANT = PlantParams()
HANGING = (0.0, math.pi, 0.0, 0.0)
DRY = PlantEffects(coulomb_arm=0.05, coulomb_pendulum=0.002, stiction_ratio=1.5)


def test_with_every_effect_off_it_is_the_paper_plant_to_the_bit():
    rng = np.random.default_rng(7)
    for _ in range(5000):
        x = tuple(rng.uniform(-5.0, 5.0, 4))
        u, d = rng.uniform(-1.0, 1.0), rng.uniform(-0.1, 0.1)
        assert plant_rk4_step(PLANT, PlantEffects(), x, u, d, 1e-3) == \
            rk4_step(PLANT, x, u, d, 1e-3)


def test_the_kernels_get_the_effects_in_the_order_of_their_fields():
    effects = PlantEffects(coulomb_arm=1, coulomb_pendulum=2.0, stiction_ratio=3.0, deadzone=4.0,
                           arm_spring=5.0)
    values = effects.as_tuple()
    assert values == tuple(float(getattr(effects, f.name)) for f in fields(effects))
    assert all(type(v) is float for v in values)


def test_energy_falls_by_the_work_of_every_friction_and_the_cable_holds_its_own():
    """E(t) + 1/2 k q1^2 + (work of viscous and dry friction) = E(0), u = d = 0."""
    effects = replace(DRY, arm_spring=0.05)
    x, dt = (0.3, math.pi - 1.0, 2.0, 0.0), 1e-4
    start = total_energy(PLANT, x) + 0.5 * effects.arm_spring * x[0] ** 2
    work, power = 0.0, friction_power(effects, x)
    for _ in range(30000):                       # 3 s
        x = plant_rk4_step(PLANT, effects, x, 0.0, 0.0, dt)
        new_power = friction_power(effects, x)
        work += 0.5 * (power + new_power) * dt   # trapezoid
        power = new_power
    end = total_energy(PLANT, x) + 0.5 * effects.arm_spring * x[0] ** 2
    assert work > 0.01 and start - end == pytest.approx(work, rel=1e-4)


def friction_power(effects, x):
    w1, w2 = x[2], x[3]
    return (PLANT.P6 * w1 * w1 + PLANT.P7 * w2 * w2
            + dry_friction(effects.coulomb_arm, effects.stiction_ratio, w1) * w1
            + dry_friction(effects.coulomb_pendulum, effects.stiction_ratio, w2) * w2)


def test_the_dead_zone_swallows_small_commands_and_takes_its_width_off_large_ones():
    assert [deadzone_torque(u, 0.03) for u in (0.02, -0.03, 0.05, -0.05, 0.0)] == \
        [0.0, 0.0, pytest.approx(0.02), pytest.approx(-0.02), 0.0]
    effects = PlantEffects(deadzone=0.03)
    assert plant_rk4_step(PLANT, effects, HANGING, 0.029, 0.0, 1e-3) == \
        rk4_step(PLANT, HANGING, 0.0, 0.0, 1e-3)                 # as if nothing were sent
    assert plant_rk4_step(PLANT, effects, HANGING, 0.08, 0.0, 1e-3) == pytest.approx(
        rk4_step(PLANT, HANGING, 0.05, 0.0, 1e-3), rel=1e-12, abs=1e-15)


def test_the_cable_holds_the_arm_where_its_torque_balances_the_motor():
    """A constant torque u against a spring k settles the arm at q1 = u / k."""
    plant = PLANT.with_values(P6=0.05)            # more damping: settled within the run
    effects = PlantEffects(arm_spring=0.01)
    sim = PlantSimulator(plant, SensorParams(sample_rate=100.0), HANGING, 1e-3, effects)
    for _ in range(6000):                         # 60 s
        sim.advance(0.004)
    assert sim.state[0] == pytest.approx(0.4, abs=1e-3)
    assert sim.state[1] == pytest.approx(math.pi, abs=1e-3)


def stick_slip(effects, x, torque, duration, dt=2e-5, still=1e-4):
    """
    The independent model: Coulomb/Stribeck friction with a sign, Karnopp sticking.

    A joint slower than `still` sticks while the torque that holds it stays within its
    static friction; the held joints' accelerations are 0 and the free ones follow eq. (1)
    with that constraint. Semi-implicit Euler steps of dt. Returns rows (t, q1, q2, w1, w2).
    """
    q1, q2, w1, w2 = x
    coulomb = (effects.coulomb_arm, effects.coulomb_pendulum)
    static = tuple(c * effects.stiction_ratio for c in coulomb)

    def kinetic(i, w):
        return math.copysign(coulomb[i] * (1.0 + (effects.stiction_ratio - 1.0)
                                           * math.exp(-(w / STRIBECK_VELOCITY) ** 2)), w)
    rows = []
    for k in range(int(round(duration / dt))):
        t = k * dt
        s, c = math.sin(q2), math.cos(q2)
        m = mass_matrix(PLANT, q2)
        h1 = (torque(t) - 2.0 * PLANT.P2 * s * c * w1 * w2 + PLANT.P3 * s * w2 * w2
              - PLANT.P6 * w1 - effects.arm_spring * q1)
        h2 = PLANT.P2 * s * c * w1 * w1 + PLANT.P5 * s - PLANT.P7 * w2
        h, w = (h1, h2), (w1, w2)
        held = [abs(w[i]) <= still and coulomb[i] > 0.0 for i in range(2)]
        while True:
            friction = [0.0 if held[i] else (kinetic(i, w[i]) if abs(w[i]) > still else
                                            math.copysign(coulomb[i], h[i]))
                        for i in range(2)]
            net = (h[0] - friction[0], h[1] - friction[1])
            if held[0] and held[1]:
                a, holding = (0.0, 0.0), net
            elif held[0]:
                a2 = net[1] / m[1, 1]
                a, holding = (0.0, a2), (net[0] - m[0, 1] * a2, 0.0)
            elif held[1]:
                a1 = net[0] / m[0, 0]
                a, holding = (a1, 0.0), (0.0, net[1] - m[1, 0] * a1)
            else:
                a, holding = tuple(np.linalg.solve(m, net)), (0.0, 0.0)
            slipping = [i for i in range(2) if held[i] and abs(holding[i]) > static[i]]
            if not slipping:
                break
            held[slipping[0]] = False
        w1 = 0.0 if held[0] else w1 + dt * a[0]
        w2 = 0.0 if held[1] else w2 + dt * a[1]
        q1, q2 = q1 + dt * w1, q2 + dt * w2
        rows.append((t + dt, q1, q2, w1, w2))
    return np.array(rows)


def smooth(effects, x, torque, duration, dt=1e-3):
    rows = []
    for k in range(int(round(duration / dt))):
        x = plant_rk4_step(PLANT, effects, x, torque(k * dt), 0.0, dt)
        rows.append(((k + 1) * dt, *x))
    return np.array(rows)


def test_a_coasting_arm_stops_where_the_stick_slip_model_says():
    start = (0.0, math.pi, 1.0, 0.0)
    exact = stick_slip(DRY, start, lambda t: 0.0, 3.0)
    ours = smooth(DRY, start, lambda t: 0.0, 3.0)
    for column in (1, 2):
        on_ours = np.interp(exact[:, 0], ours[:, 0], ours[:, column])
        assert np.abs(on_ours - exact[:, column]).max() < 1e-3, column
    assert exact[-1, 3] == 0.0 and abs(ours[-1, 3]) < 1e-3     # stopped, no chatter left
    flips = np.count_nonzero(np.diff(np.sign(ours[2000:, 3])) != 0)
    assert flips <= 2


def test_the_arm_breaks_away_at_its_static_friction_as_the_stick_slip_model_does():
    """A torque ramp of 0.1 N m/s: it holds until it reaches F_s = 0.075 N m (0.75 s)."""
    ramp = (lambda t: 0.1 * t)
    exact = stick_slip(DRY, HANGING, ramp, 1.5)
    ours = smooth(DRY, HANGING, ramp, 1.5)
    at = (lambda rows, t: rows[np.searchsorted(rows[:, 0], t), 1])
    assert at(exact, 0.74) == 0.0 and abs(at(ours, 0.74)) < 1.5e-3    # held (ours creeps)
    assert at(exact, 1.5) > 0.15 and at(ours, 1.5) == pytest.approx(at(exact, 1.5), rel=0.1)


def test_where_the_friction_is_too_stiff_for_plant_dt_the_plant_takes_shorter_steps():
    heavy = PlantEffects(coulomb_arm=0.2, stiction_ratio=1.5)
    limit = friction_step_limit(PLANT, heavy)
    assert limit == pytest.approx(2.5 * 0.003 * (PLANT.P1 - PLANT.P3 ** 2 / PLANT.P4) / 0.3)
    sensors = SensorParams(sample_rate=100.0)
    assert PlantSimulator(PLANT, sensors, HANGING, 1e-3).substeps == 10
    sim = PlantSimulator(PLANT, sensors, HANGING, 1e-3, heavy)
    assert sim.substeps == math.ceil(0.01 / limit) and 0.01 / sim.substeps <= limit
    assert friction_step_limit(PLANT, PlantEffects()) == math.inf
    live = PlantSimulator(PLANT, sensors, HANGING, 1e-3)
    live.set_model(PLANT, heavy)           # a live change of the friction: steps follow
    assert live.substeps == sim.substeps
    live.set_model(PLANT, PlantEffects())
    assert live.substeps == 10
    x = (0.0, math.pi, 1.0, 0.0)            # and it coasts to a stop without chatter
    sim.state = x
    speeds = []
    for _ in range(300):
        sim.advance(0.0)
        speeds.append(sim.state[2])
    assert abs(speeds[-1]) < 3e-3          # within the smoothing velocity of rest
    assert np.count_nonzero(np.diff(np.sign(speeds[200:])) != 0) <= 2


@pytest.mark.parametrize('changes, message', [
    (dict(coulomb_arm=-0.1), 'coulomb_arm must be >= 0'),
    (dict(stiction_ratio=0.9), 'stiction_ratio .static over Coulomb friction. must be >= 1'),
    (dict(deadzone=math.nan), 'deadzone must be a finite number')])
def test_bad_effects_are_refused_with_the_reason(changes, message):
    with pytest.raises(ParameterError, match=message):
        PlantEffects(**changes)


def test_pushes_are_a_seeded_poisson_train_of_either_sign():
    params = PushParams(push_rate=0.2, push_torque=0.05, push_duration=0.1)
    horizon = 20000.0
    pushes = PushTrain(params, 3).schedule(horizon)
    assert pushes == PushTrain(params, 3).schedule(horizon)          # the seed's, every time
    assert pushes[:5] != PushTrain(params, 4).schedule(horizon)[:5]
    expected = params.push_rate * horizon
    assert abs(len(pushes) - expected) < 4.0 * math.sqrt(expected)
    positive = sum(1 for _, torque in pushes if torque > 0.0)
    assert abs(positive - len(pushes) / 2) < 4.0 * math.sqrt(len(pushes) / 4)
    assert {abs(torque) for _, torque in pushes} == {0.05}
    i = next(i for i in range(1, len(pushes) - 1)
             if pushes[i][0] - pushes[i - 1][0] > 0.2 and pushes[i + 1][0] - pushes[i][0] > 0.2)
    start, torque = pushes[i]
    train = PushTrain(params, 3)
    assert [train.torque_at(t) for t in (start - 0.05, start, start + 0.099, start + 0.1)] == \
        [0.0, torque, torque, 0.0]
    assert PushTrain(PushParams(), 3).schedule(horizon) == []


def test_the_encoders_read_the_offset_at_the_true_zero():
    sensors = SensorParams(arm_zero_offset=0.1, pendulum_zero_offset=-0.03)
    assert SensorModel(sensors).measure_angles((0.0, 0.0, 0.0, 0.0)) == [0.1, -0.03]
    assert SensorModel(SensorParams()).measure_angles((-0.0, 0.0, 0.0, 0.0)) == [-0.0, 0.0]
