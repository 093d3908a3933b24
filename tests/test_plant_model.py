# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The plant model against what can be derived by hand: energy, equilibria, Remark 1, RK4 order."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from rip_model.dynamics import (accelerations, coriolis_matrix, friction_vector, gravity_vector,
                              linearize, lumped_drift_and_gain, affine_terms, mass_matrix,
                              total_energy)
from rip_model.errors import ParameterError
from rip_model.integrate import rk4_step, simulate_open_loop, substeps_per_period
from rip_model.params import PhysicalParams, PlantParams

PAPER = PlantParams()
FRICTIONLESS = PAPER.with_values(P6=0.0, P7=0.0)


def test_scalar_accelerations_equal_matrix_form():
    rng = np.random.default_rng(1)
    for _ in range(50):
        q1, q2, w1, w2, u, d = rng.uniform(-4, 4, 6)
        m = mass_matrix(PAPER, q2)
        rhs = (np.array([u, d]) - coriolis_matrix(PAPER, q2, w1, w2) @ [w1, w2]
               - gravity_vector(PAPER, q2) - friction_vector(PAPER, w1, w2))
        assert_allclose(accelerations(PAPER, (q1, q2, w1, w2), u, d), np.linalg.solve(m, rhs),
                        rtol=1e-12, atol=1e-12)


def test_coriolis_satisfies_skew_symmetry():
    # Mdot - 2C is skew-symmetric exactly when C comes from the Christoffel symbols.
    q2, w1, w2 = 0.7, 1.3, -2.1
    h = 1e-6
    mdot = (mass_matrix(PAPER, q2 + h * w2) - mass_matrix(PAPER, q2 - h * w2)) / (2 * h)
    n = mdot - 2 * coriolis_matrix(PAPER, q2, w1, w2)
    assert_allclose(n + n.T, 0.0, atol=1e-8)


def test_energy_conserved_without_friction():
    x = (0.0, 2.5, 1.0, -2.0)
    e0 = total_energy(FRICTIONLESS, x)
    for _ in range(20000):  # 20 s at 1 ms
        x = rk4_step(FRICTIONLESS, x, 0.0, 0.0, 1e-3)
    assert abs(total_energy(FRICTIONLESS, x) - e0) / abs(e0) < 1e-8


def test_friction_dissipates_energy():
    x = (0.0, 2.5, 1.0, -2.0)
    e0 = total_energy(PAPER, x)
    for _ in range(2000):
        x = rk4_step(PAPER, x, 0.0, 0.0, 1e-3)
    assert total_energy(PAPER, x) < e0


def test_rk4_is_fourth_order():
    x0 = (0.0, 2.5, 1.0, -2.0)
    t_end = 1.0

    def run(dt):
        x = x0
        for _ in range(round(t_end / dt)):
            x = rk4_step(PAPER, x, 0.05, 0.0, dt)
        return np.array(x)

    reference = run(1e-4)
    err_coarse = np.linalg.norm(run(0.02) - reference)
    err_fine = np.linalg.norm(run(0.01) - reference)
    assert 13.0 < err_coarse / err_fine < 19.0


def test_hanging_rest_is_an_equilibrium():
    assert accelerations(PAPER, (0.3, math.pi, 0.0, 0.0), 0.0) == pytest.approx((0.0, 0.0), abs=1e-12)
    assert accelerations(PAPER, (0.0, 0.0, 0.0, 0.0), 0.0) == pytest.approx((0.0, 0.0), abs=1e-12)


def test_upright_has_exactly_one_unstable_eigenvalue():
    a, _ = linearize(PAPER, (0.0, 0.0, 0.0, 0.0))
    eig = np.linalg.eigvals(a)
    assert sum(e.real > 1e-9 for e in eig) == 1
    # closed form: the unstable pole of the frictionless linearisation
    det = PAPER.P1 * PAPER.P4 - PAPER.P3 ** 2
    a_frictionless, _ = linearize(FRICTIONLESS, (0.0, 0.0, 0.0, 0.0))
    assert max(np.linalg.eigvals(a_frictionless).real) == pytest.approx(
        math.sqrt(PAPER.P1 * PAPER.P5 / det), rel=1e-6)


def test_hanging_with_friction_is_asymptotically_stable():
    a, _ = linearize(PAPER, (0.0, math.pi, 0.0, 0.0))
    eig = np.linalg.eigvals(a)
    # the arm angle itself is a free integrator (no spring on q1): one eigenvalue at 0
    nonzero = [e for e in eig if abs(e) > 1e-9]
    assert len(nonzero) == 3 and all(e.real < 0 for e in nonzero)


def test_arm_angle_integrator_with_arm_velocity_state():
    # Restricted to (q2, dq1, dq2) - q1 does not enter the dynamics - all poles are stable.
    a, _ = linearize(PAPER, (0.0, math.pi, 0.0, 0.0))
    assert_allclose(a[:, 0], 0.0, atol=1e-9)
    assert all(e.real < 0 for e in np.linalg.eigvals(a[1:, 1:]))


def test_remark1_sign_of_G():
    limit = math.acos(PAPER.P4 / PAPER.P3)
    for q2 in np.linspace(-math.pi, math.pi, 721):
        _, g = lumped_drift_and_gain(PAPER, (0.0, q2, 0.3, -0.2))
        if abs(abs(q2) - limit) > 1e-6:
            assert (g < 0) == (abs(q2) < limit), q2
    assert lumped_drift_and_gain(PAPER, (0, 0, 0, 0))[1] == pytest.approx(
        (PAPER.P4 - PAPER.P3) / (PAPER.P1 * PAPER.P4 - PAPER.P3 ** 2))
    assert lumped_drift_and_gain(PAPER, (0, 0, 0, 0))[1] == pytest.approx(-11.52, abs=0.01)


def test_affine_form_reproduces_accelerations():
    x = (0.2, 0.4, -1.0, 2.0)
    f1, f2, g1, g2 = affine_terms(PAPER, x)
    a1, a2 = accelerations(PAPER, x, 0.37)
    assert a1 == pytest.approx(f1 + g1 * 0.37, rel=1e-12)
    assert a2 == pytest.approx(f2 + g2 * 0.37, rel=1e-12)


def test_upright_drift_slope_is_the_linearised_model():
    # at rest near upright M0 q'' = [0, P5 q2] with M0 = [[P1, P3], [P3, P4]], so
    # F = q1'' + q2'' = P5 (P1 - P3) / (P1 P4 - P3^2) q2, about 47 q2 for the paper's P
    p = PAPER
    slope = p.P5 * (p.P1 - p.P3) / (p.P1 * p.P4 - p.P3 ** 2)
    f_small, _ = lumped_drift_and_gain(p, (0.0, 1e-4, 0.0, 0.0))
    assert f_small / 1e-4 == pytest.approx(slope, rel=1e-6)
    assert slope == pytest.approx(47.0, rel=0.01)


def test_physical_parameters_round_trip():
    phys = PhysicalParams(arm_inertia=0.004, arm_length=0.2, pendulum_mass=0.125,
                          pendulum_length=0.32, pendulum_inertia=0.0011, arm_friction=0.008,
                          pendulum_friction=0.0004)
    plant = PlantParams.from_physical(phys)
    assert plant.P3 == pytest.approx(0.125 * 0.2 * 0.16)
    back = PhysicalParams.from_plant(plant)
    for name in ('arm_inertia', 'arm_length', 'pendulum_mass', 'pendulum_length',
                 'pendulum_inertia', 'arm_friction', 'pendulum_friction'):
        assert getattr(back, name) == pytest.approx(getattr(phys, name), rel=1e-12)
    assert_allclose(list(PlantParams.from_physical(back).as_dict().values()),
                    list(plant.as_dict().values()), rtol=1e-12)


def test_paper_values_imply_negative_pendulum_inertia():
    with pytest.raises(ParameterError, match='J_p'):
        PhysicalParams.from_plant(PAPER)


@pytest.mark.parametrize('changes, message', [
    ({'P1': -1.0}, 'P1 must be positive'),
    ({'P6': float('nan')}, 'P6 must be finite'),
    ({'P3': 0.1}, 'singular'),
    ({'P9': 1.0}, 'unknown'),
])
def test_invalid_parameters_are_rejected(changes, message):
    with pytest.raises(ParameterError, match=message):
        PAPER.with_values(**changes)


def test_open_loop_substeps():
    assert substeps_per_period(0.01, 0.001) == 10
    with pytest.raises(ParameterError, match='multiple'):
        substeps_per_period(0.0105, 0.001)
    states = simulate_open_loop(PAPER, (0.0, math.pi, 0.0, 0.0), [0.1, 0.1], 0.002, 0.001)
    x = rk4_step(PAPER, rk4_step(PAPER, states[0], 0.1, 0.0, 0.001), 0.1, 0.0, 0.001)
    assert states[1] == x
