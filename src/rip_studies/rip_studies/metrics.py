# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Closed-loop metrics from time series, shared by headless scenarios and bag analysis.

A series is a dict of equal-length numpy arrays (rip_controller.closed_loop.SERIES_FIELDS):
time [s], q1, q2 [rad], dq1, dq2 [rad/s], q_d [rad], torque [N m], mode (index into
rip_msgs.names.MODES), and where available F_hat, G_hat, Wf_norm, Wg_norm.

Scoring window: samples with time >= score_from. Definitions:
    balanced            the pendulum was caught (mode BALANCE reached) and, from the first
                        catch on, the mode never left BALANCE
    swing_up_time_s     time of the first catch; None when the run starts in BALANCE
    rms_e1_rad          sqrt(mean((q_d - q1)^2)) over the window, q1 in the frame the
                        reference is given in: the arm encoder's (a headless run's q1 is
                        the true angle, so its arm_zero_offset is added back; the arm has
                        no physical zero of its own, only the encoder's)
    max_abs_q2_rad      max |q2| wrapped to (-pi, pi] over the window
    max_abs_u_Nm, rms_u_Nm, saturation_fraction (|u| >= 0.999 u_max) over the window
    time_in_mode_s      total time spent in each mode over the whole run
    weight_convergence_time_s   first time after which both weight norms stay within
                        5 % of their final values (None without weights or balance)
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np

from rip_controller.tracking import wrap_angles
from rip_msgs.names import MODES

BALANCE = MODES.index('BALANCE')
CONVERGENCE_BAND = 0.05


@dataclass(frozen=True)
class RunMetrics:
    """The metrics of one run (the module doc defines each); `as_dict()` is its JSON form."""

    balanced: bool
    swing_up_time_s: float | None
    score_from_s: float
    rms_e1_rad: float | None
    max_abs_q2_rad: float | None
    max_abs_u_Nm: float | None
    rms_u_Nm: float | None
    saturation_fraction: float | None
    time_in_mode_s: dict[str, float]
    weight_convergence_time_s: float | None
    sim_time_s: float

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """Return the metric names, the keys of `as_dict()`."""
        return tuple(f.name for f in fields(cls))

    def as_dict(self) -> dict:
        return asdict(self)


def _rms(x: np.ndarray) -> float | None:
    return float(np.sqrt(np.mean(np.square(x)))) if len(x) else None


def _max_abs(x: np.ndarray) -> float | None:
    return float(np.max(np.abs(x))) if len(x) else None


def sample_durations(time: np.ndarray) -> np.ndarray:
    """Duration each sample holds for [s] (the last one gets the median period)."""
    if len(time) < 2:
        return np.zeros(len(time))
    dt = np.diff(time)
    return np.append(dt, np.median(dt))


def convergence_time(time: np.ndarray, values: np.ndarray,
                     band: float = CONVERGENCE_BAND) -> float | None:
    """First time after which `values` stays within band * |final| of its final value."""
    ok = np.isfinite(values)
    if not ok.any():
        return None
    t, v = time[ok], values[ok]
    final = v[-1]
    outside = np.abs(v - final) > band * max(abs(final), 1e-12)
    if not outside.any():
        return float(t[0])
    last = int(np.nonzero(outside)[0][-1])
    return float(t[last + 1]) if last + 1 < len(t) else None


def run_metrics(series: dict[str, np.ndarray], score_from: float, u_max: float,
                arm_zero_offset: float = 0.0) -> RunMetrics:
    """
    Return the metrics above of one run's `series`.

    arm_zero_offset [rad]: what the arm encoder read at the series' q1 = 0.
    """
    time = np.asarray(series['time'])
    mode = np.asarray(series['mode'])
    window = time >= score_from
    in_balance = np.nonzero(mode == BALANCE)[0]
    caught = len(in_balance) > 0
    first = int(in_balance[0]) if caught else None
    balanced = caught and bool(np.all(mode[first:] == BALANCE))
    swing_up_time = None if not caught or first == 0 else float(time[first] - time[0])
    e1 = (np.asarray(series['q_d'])[window] - np.asarray(series['q1'])[window]
          - arm_zero_offset)
    q2 = wrap_angles(np.asarray(series['q2'])[window])
    u = np.asarray(series['torque'])[window]
    held = sample_durations(time)
    time_in_mode = {name: float(held[mode == i].sum()) for i, name in enumerate(MODES)}
    convergence = None
    if caught and 'Wf_norm' in series and 'Wg_norm' in series:
        sel = slice(first, None)
        tf = convergence_time(time[sel], np.asarray(series['Wf_norm'])[sel])
        tg = convergence_time(time[sel], np.asarray(series['Wg_norm'])[sel])
        if tf is not None and tg is not None:
            convergence = max(tf, tg) - float(time[first])
    return RunMetrics(
        balanced=balanced,
        swing_up_time_s=swing_up_time,
        score_from_s=score_from,
        rms_e1_rad=_rms(e1),
        max_abs_q2_rad=_max_abs(q2),
        max_abs_u_Nm=_max_abs(u),
        rms_u_Nm=_rms(u),
        saturation_fraction=float(np.mean(np.abs(u) >= 0.999 * u_max)) if len(u) else None,
        time_in_mode_s=time_in_mode,
        weight_convergence_time_s=convergence,
        sim_time_s=float(time[-1] - time[0] + held[-1]) if len(time) else 0.0,
    )


def closed_loop_metrics(run, score_from: float) -> RunMetrics:
    """run_metrics of a headless run (rip_controller.closed_loop.ClosedLoopRun)."""
    setup = run.setup
    return run_metrics(run.series, score_from, setup.controller.u_max,
                       setup.sensors.arm_zero_offset)


def finite_or_none(value):
    """JSON has no NaN: map non-finite floats to None (recursively through dicts/lists)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: finite_or_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_none(v) for v in value]
    return value
