# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Reference generators: derivatives consistent with the positions, continuity across changes."""

import math

import numpy as np
import pytest

from rip_controller.errors import TrajectoryError
from rip_controller.reference import ReferenceGenerator, ReferenceParams, evaluate, smoothstep5

TYPES = [ReferenceParams(type='constant', offset=0.2),
         ReferenceParams(type='sine', amplitude=0.5, frequency=1.5, offset=0.1),
         ReferenceParams(type='step', amplitude=0.4, frequency=1.0, transition_time=0.8),
         ReferenceParams(type='square', amplitude=0.3, frequency=2.0, transition_time=0.4)]


def finite_difference_check(sample, t0=0.0, t1=8.0, h=1e-5):
    for t in np.linspace(t0, t1, 400):
        q_m, v_m, _ = sample(t - h)
        q_p, v_p, _ = sample(t + h)
        _, v, a = sample(t)
        assert v == pytest.approx((q_p - q_m) / (2 * h), abs=2e-4)
        assert a == pytest.approx((v_p - v_m) / (2 * h), abs=2e-3)


@pytest.mark.parametrize('params', TYPES, ids=lambda p: p.type)
def test_derivatives_match_positions(params):
    finite_difference_check(lambda t: evaluate(params, t))


def test_sine_closed_form():
    p = ReferenceParams(type='sine', amplitude=0.5, frequency=1.0)
    assert evaluate(p, math.pi / 2) == pytest.approx((0.5, 0.0, -0.5))


def test_square_levels_and_boundedness():
    p = ReferenceParams(type='square', amplitude=0.3, frequency=2.0, transition_time=0.4)
    half = math.pi / 2.0
    assert evaluate(p, 0.1)[0] == pytest.approx(0.3)
    assert evaluate(p, half + 0.1)[0] == pytest.approx(-0.3)
    samples = np.array([evaluate(p, t) for t in np.linspace(0, 10, 5000)])
    assert np.max(np.abs(samples[:, 0])) <= 0.3 + 1e-12          # eq. (16): bounded


def test_smoothstep_ends_flat():
    assert smoothstep5(0.0) == (0.0, 0.0, 0.0) and smoothstep5(1.0) == (1.0, 0.0, 0.0)
    assert smoothstep5(0.5)[0] == pytest.approx(0.5)


def test_live_change_has_no_jump_and_converges():
    gen = ReferenceGenerator(ReferenceParams(type='sine', amplitude=0.5, frequency=1.0))
    before = gen.sample(3.0)
    gen.update(3.0, amplitude=0.2, frequency=2.0)
    assert gen.sample(3.0) == pytest.approx(before)
    finite_difference_check(gen.sample, 3.0 + 1e-4, 6.0)
    # a second change in the middle of the blend stays continuous too
    mid = gen.sample(4.0)
    gen.update(4.0, type='constant', offset=0.3)
    assert gen.sample(4.0) == pytest.approx(mid)
    finite_difference_check(gen.sample, 4.0 + 1e-4, 7.0)
    assert gen.sample(10.0) == pytest.approx((0.3, 0.0, 0.0))


def test_invalid_change_keeps_the_old_parameters():
    gen = ReferenceGenerator()
    with pytest.raises(TrajectoryError, match='frequency must be > 0'):
        gen.update(1.0, frequency=-1.0)
    with pytest.raises(TrajectoryError, match='type must be one of'):
        gen.update(1.0, type='triangle')
    assert gen.params == ReferenceParams()
