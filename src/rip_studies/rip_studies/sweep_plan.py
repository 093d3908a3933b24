# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Robustness sweep core: seeded plant draws and per-condition statistics.

Numbers in, numbers out; no ROS and no controller in here (rip_studies.sweep_axes spans the
conditions, rip_studies.sweep_runs turns a condition and a draw into a closed-loop run;
rip_studies.sweep_engines calls `summarize` on the results).

Plant draws. Draw i of a sweep with seed S has its own generator, numpy's
default_rng([S, i]); each attempt takes seven uniforms u_k in [0, 1) and scales the nominal
P_k by 1 + spread (2 u_k - 1), a factor in [1 - spread, 1 + spread). An attempt that breaks
the method's premises is redrawn from the same generator and counted as rejected:
    - a singular mass matrix (P1 P4 <= P3^2, refused by PlantParams), or
    - P3 <= P4, where the region G < 0 of eq. (19a) is empty and condition (18) cannot
      hold for any gains.
So draw i is the same plant under every condition that shares the spread (paired
comparison), and - when its first attempt is accepted - the same direction of error under
every spread. The sensor noise of draw i is seeded from (S, i) too (`sensor_seed`).

Statistics of one condition over its draws (`summarize`): percentiles by linear
interpolation between the order statistics (numpy's default, "type 7"), where +inf sorts
last and an interpolation that touches +inf is +inf. A draw that never caught the pendulum
has swing-up time +inf (so p95 is +inf when more than 5 % of the draws never caught); a draw
that starts in BALANCE has none and is left out of the swing-up percentiles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rip_model.errors import ParameterError
from rip_model.params import PlantParams
from rip_studies.errors import SweepError

MAX_ATTEMPTS = 1000          # attempts per draw before the premises are declared unreachable


@dataclass(frozen=True)
class PlantDraw:
    index: int                    # draw index, the same under every condition
    plant: PlantParams
    factors: tuple[float, ...]    # P_k(true) / P_k(nominal), k = 1..7
    rejected: int                 # attempts refused before this one


def premise_violation(values: dict[str, float]) -> str | None:
    """Why P1..P7 (a dict) break the method's premises, or None when they hold."""
    try:
        plant = PlantParams(**values)
    except ParameterError as exc:
        return str(exc)
    if plant.P3 <= plant.P4:
        return f'P3 <= P4 ({plant.P3:.4g} <= {plant.P4:.4g}): no region where G < 0'
    return None


def draw_plant(nominal: PlantParams, spread: float, seed: int, index: int) -> PlantDraw:
    """Draw `index` of a sweep with `seed` (see the module docstring)."""
    if not 0.0 <= spread < 1.0:
        raise SweepError(f'spread must be in [0, 1), got {spread!r}')
    rng = np.random.default_rng([seed, index])
    names = list(nominal.as_dict())
    for attempt in range(MAX_ATTEMPTS):
        factors = 1.0 + spread * (2.0 * rng.random(len(names)) - 1.0)
        values = {k: float(v * f) for (k, v), f in zip(nominal.as_dict().items(), factors)}
        if premise_violation(values) is None:
            return PlantDraw(index, PlantParams(**values), tuple(float(f) for f in factors),
                             attempt)
    raise SweepError(f'draw {index}: no plant within +-{spread:g} of the nominal one satisfies '
                     f'the premises in {MAX_ATTEMPTS} attempts (nominal: '
                     f'{premise_violation(nominal.as_dict()) or "ok"})')


def uncertain_plants(nominal: PlantParams, draws: int, seed: int = 2024, spread: float = 0.3):
    """
    Draw the plants 0 .. draws-1.

    Returns ([(plant, factors), ...], total rejected attempts).

    The defaults are those of the `uncertainty` scenario (each P_i in [0.7, 1.3]).
    """
    plants = [draw_plant(nominal, spread, seed, i) for i in range(draws)]
    return [(d.plant, d.factors) for d in plants], sum(d.rejected for d in plants)


def sensor_seed(seed: int, index: int) -> int:
    """Seed of the sensor noise generator for draw `index` (independent of the plant draw)."""
    return int(np.random.SeedSequence([seed, index, 1]).generate_state(1)[0])


def percentile(values, q: float) -> float | None:
    """Return the q-th percentile, q in 0..100, linear between order statistics; None if empty."""
    v = sorted(float(x) for x in values)
    if not v:
        return None
    pos = (len(v) - 1) * q / 100.0
    lo, hi = math.floor(pos), math.ceil(pos)
    frac = pos - lo
    if frac == 0.0 or v[lo] == v[hi]:
        return v[lo]
    if math.isinf(v[hi]):
        return math.inf
    return v[lo] + frac * (v[hi] - v[lo])


def summarize(results: list, rejected: int = 0) -> dict:
    """
    Statistics of one condition from its runs (rip_studies.sweep_runs.SweepRun).

    Swing-up times count a run never caught as infinite, and leave out runs that started in
    BALANCE (no swing-up time); rms e1, saturation and |q1| leave out runs without a value.
    """
    n = len(results)
    swing = [r.swing_up_time_s if r.caught else math.inf for r in results
             if not (r.caught and r.swing_up_time_s is None)]
    rms = [r.rms_e1_rad for r in results if r.rms_e1_rad is not None]
    sat = [r.saturation_fraction for r in results if r.saturation_fraction is not None]
    q1 = [r.max_abs_q1_rad for r in results if r.max_abs_q1_rad is not None]
    return {
        'draws': n,
        'balanced_fraction': sum(bool(r.balanced) for r in results) / n if n else None,
        'swing_up_time_p50_s': percentile(swing, 50),
        'swing_up_time_p95_s': percentile(swing, 95),
        'never_caught_draws': sum(not r.caught for r in results),
        'rms_e1_p50_rad': percentile(rms, 50),
        'rms_e1_p95_rad': percentile(rms, 95),
        'saturation_fraction_p50': percentile(sat, 50),
        'saturation_fraction_p95': percentile(sat, 95),
        'max_abs_q1_rad': max(q1) if q1 else None,
        'rejected_draws': rejected,
        'failed_draws': sorted(r.draw for r in results if not r.balanced),
        'sim_time_s': float(sum(r.sim_time_s for r in results)),
        'wall_time_s': float(sum(r.wall_time_s for r in results)),
    }
