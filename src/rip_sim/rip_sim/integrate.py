"""Fixed-step RK4 integration of the plant with the inputs held constant over the step."""

from __future__ import annotations

import math

from rip_sim.dynamics import State, rk4_kernel
from rip_sim.errors import ParameterError
from rip_sim.params import PlantParams


def rk4_step(p: PlantParams, state: State, torque: float, disturbance: float,
             dt: float) -> State:
    """Advance `state` by `dt` [s] with torque u and disturbance d held (zero-order hold)."""
    return rk4_kernel(p.P1, p.P2, p.P3, p.P4, p.P5, p.P6, p.P7, float(state[0]),
                      float(state[1]), float(state[2]), float(state[3]), float(torque),
                      float(disturbance), float(dt))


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
    """
    States at the start of each input period for a torque sequence, one value per period.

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
