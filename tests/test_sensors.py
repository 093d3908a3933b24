# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Encoder quantization, noise, delay and the velocity estimator."""

import math

import pytest

from rip_core.errors import GuardParameterError
from rip_core.velocity import VelocityEstimator
from rip_model.encoder import angle_to_counts, counts_to_angle
from rip_model.errors import ParameterError
from rip_sim.sensors import SensorModel, SensorParams


def test_counts_angle_round_trip():
    assert counts_to_angle(1000, 4000) == pytest.approx(math.pi / 2)
    assert counts_to_angle(2000, 4000, offset=math.pi) == pytest.approx(2 * math.pi)
    for counts in (-4001, -1, 0, 1, 1234, 8000):
        assert angle_to_counts(counts_to_angle(counts, 4000, 0.3), 4000, 0.3) == counts


def test_quantization_error_is_below_one_count():
    model = SensorModel(SensorParams(counts_per_rev=4000))
    resolution = 2 * math.pi / 4000
    for angle in (0.0, 0.001, -0.001, 1.0, math.pi, -2.5):
        q1, q2 = model.measure_angles((angle, angle, 0, 0))
        assert 0.0 <= angle - q1 < resolution + 1e-12


def test_velocity_estimator_difference_and_filter():
    est = VelocityEstimator(0.01)
    assert est.update([0.0, 0.0]) == [0.0, 0.0]
    assert est.update([0.01, -0.02]) == pytest.approx([1.0, -2.0])
    filtered = VelocityEstimator(0.01, cutoff_hz=10.0)
    alpha = 0.01 / (0.01 + 1 / (2 * math.pi * 10.0))
    filtered.update([0.0, 0.0])
    assert filtered.update([0.01, 0.0]) == pytest.approx([alpha * 1.0, 0.0])
    with pytest.raises(GuardParameterError):
        VelocityEstimator(0.0)


def test_rig_velocity_from_counts_tracks_a_ramp():
    params = SensorParams(counts_per_rev=4000, sample_rate=100.0, velocity_from_angles=True)
    model = SensorModel(params)
    speed = 2.0
    estimates = [model.sample((speed * k / 100.0, 0.0, speed, 0.0))[2] for k in range(200)]
    mean = sum(estimates[1:]) / len(estimates[1:])
    assert mean == pytest.approx(speed, rel=0.01)
    quantum = 2 * math.pi / 4000 * 100.0
    assert max(abs(v - speed) for v in estimates[1:]) <= quantum + 1e-9


def test_delay_holds_samples_back():
    model = SensorModel(SensorParams(delay_samples=2))
    out = [model.sample((float(k), 0.0, 0.0, 0.0))[0] for k in range(5)]
    assert out == [0.0, 0.0, 0.0, 1.0, 2.0]


def test_noise_is_seeded_and_has_the_requested_spread():
    a = SensorModel(SensorParams(angle_noise_std=0.002, seed=7))
    b = SensorModel(SensorParams(angle_noise_std=0.002, seed=7))
    xs = [a.measure_angles((0, 0, 0, 0))[1] for _ in range(4000)]
    assert xs[:10] == [b.measure_angles((0, 0, 0, 0))[1] for _ in range(10)]
    std = (sum(x * x for x in xs) / len(xs)) ** 0.5
    assert std == pytest.approx(0.002, rel=0.05)
