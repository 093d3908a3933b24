"""Fixed-step RK4 integration of the plant with the inputs held constant over the step."""

from __future__ import annotations

import math

from rip_sim.dynamics import State, accelerations
from rip_sim.errors import ParameterError
from rip_sim.params import PlantParams


def rk4_step(p: PlantParams, state: State, torque: float, disturbance: float,
             dt: float) -> State:
    """Advance `state` by `dt` [s] with torque u and disturbance d held (zero-order hold)."""
    q1, q2, w1, w2 = state
    h = 0.5 * dt
    a1, b1 = accelerations(p, state, torque, disturbance)
    w1b, w2b = w1 + h * a1, w2 + h * b1
    a2, b2 = accelerations(p, (q1 + h * w1, q2 + h * w2, w1b, w2b), torque, disturbance)
    w1c, w2c = w1 + h * a2, w2 + h * b2
    a3, b3 = accelerations(p, (q1 + h * w1b, q2 + h * w2b, w1c, w2c), torque, disturbance)
    w1d, w2d = w1 + dt * a3, w2 + dt * b3
    a4, b4 = accelerations(p, (q1 + dt * w1c, q2 + dt * w2c, w1d, w2d), torque, disturbance)
    k = dt / 6.0
    return (q1 + k * (w1 + 2.0 * w1b + 2.0 * w1c + w1d),
            q2 + k * (w2 + 2.0 * w2b + 2.0 * w2c + w2d),
            w1 + k * (a1 + 2.0 * a2 + 2.0 * a3 + a4),
            w2 + k * (b1 + 2.0 * b2 + 2.0 * b3 + b4))


def substeps_per_period(period: float, dt: float) -> int:
    """How many integration steps of `dt` fill one input period; the two must be commensurate."""
    if not (math.isfinite(dt) and dt > 0.0):
        raise ParameterError(f'integration step dt must be > 0 s, got {dt!r}')
    if not (math.isfinite(period) and period > 0.0):
        raise ParameterError(f'input period must be > 0 s, got {period!r}')
    n = max(1, round(period / dt))
    if abs(n * dt - period) > 1e-9 * max(1.0, period):
        raise ParameterError(
            f'input period {period:g} s is not a whole multiple of the integration step {dt:g} s')
    return n


def simulate_open_loop(p: PlantParams, initial_state: State, torques, period: float,
                       dt: float) -> list[State]:
    """States at the start of each input period for a torque sequence, one value per period.

    Each torque is held for `period` seconds, integrated in RK4 steps of `dt` (the period
    must be a whole multiple of dt). Entry k of the result is the state at t = k * period,
    before torques[k] acts.
    """
    n = substeps_per_period(period, dt)
    h = period / n
    states = []
    x = tuple(float(v) for v in initial_state)
    for u in torques:
        states.append(x)
        u = float(u)
        for _ in range(n):
            x = rk4_step(p, x, u, 0.0, h)
    return states
