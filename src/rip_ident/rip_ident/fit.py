# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Least-squares identification of P1..P7 and the rig's effects, validated on a held-out part.

The effects are the dry friction of both joints, the motor's dead-zone and the pendulum
encoder's zero offset (below).

For every recording (uniformly sampled):
  1. the angles are lightly smoothed without phase (a band that passes all of the motion)
     and differentiated (rip_ident.smoothing);
  2. each sample gives two equations of the regressor (rip_model.regressor): the arm row
     Y_a P = u and the pendulum row Y_p P = 0; every column of Y and the torque about each
     sample instant are then low-passed by one zero-phase filter (cut-off 4.5 Hz by
     default): the identity is linear in P, so it holds exactly after the filter, while the
     noise of the differentiated angles is averaged down; samples of the held-out phase
     (validation), and those where the filter runs off the record, are left out; at high
     sampling rates the rows are thinned to at most FIT_RATE_HZ (the filtered signals carry
     nothing above the cut-off, neighbouring rows repeat each other);
  3. weighted least squares, iterated: each row class (arm, pendulum) of each recording is
     weighted by the inverse of its robust residual scale (1.4826 MAD) after the first,
     unweighted solution (then held: re-weighting a homogeneous row by its own residual
     would drive P to zero), and rows whose
     weighted residual exceeds OUTLIER_SIGMAS are dropped (a glitch of the encoder or a
     torque spike must not pull the fit); the weights are recomputed until the set of
     outliers stops changing (at most ITERATIONS times; at most MAX_OUTLIERS of a class);
  4. the covariance of P is the heteroscedasticity- and autocorrelation-consistent
     (Newey-West, Bartlett kernel) sandwich: the residuals are filtered, hence correlated
     over the filter's length, and the textbook sigma^2 (Y^T Y)^-1 would understate the
     uncertainty many times over. ci is the CI_Z (95 %) half-width of that, combined in
     quadrature with CORRECTION_DOUBT x the shift the noise correction made (the noise is
     modelled as white, which quantization only roughly is: a systematic doubt).

The rig's effects in the same fit (rip_model.effects): four more columns,
    arm row       + coulomb_arm      tanh(q1' / SIGN_VELOCITY)
                  + deadzone         sign(u)
    pendulum row  + coulomb_pendulum tanh(q2' / SIGN_VELOCITY)
                  + P5 delta_r cos(q2_m - delta)
the dry friction torques [N m] opposing each joint's motion, the motor's dead-zone [N m]
(the torque a command u loses, d sign(u); the few samples with |u| < d, where it loses u
instead, are a small error), and the pendulum encoder's zero offset delta [rad] (it reads
q2_m = q2 + delta): the regressor is evaluated at q2_m - delta,
and the gravity term -P5 sin(q2_m - delta - delta_r) ~ -P5 sin(q2_m - delta)
+ P5 delta_r cos(q2_m - delta) leaves a column whose coefficient, over P5, corrects delta
(at most OFFSET_ITERATIONS rounds from 0; the other terms of Y depend on delta at second
order).
The hanging pendulum's gravity term makes delta a constant torque on the pendulum joint,
which nothing else in the model produces. Static friction above the Coulomb torque is not
modelled: an arm held by it loses the whole of a small command, which the fit reads as
dead-zone (tests/test_ident_core: up to 0.01 N m high with stiction 1.2 on 0.08 N m).

Validation: the identified model is integrated (RK4, steps <= 1 ms) over the held-out part
(after its first VALIDATION_SKIP_S) from the state there - the smoothed state refined to
match the first STATE_FIT_S of the recorded angles (see initial_state) - with the recorded
torque held as it was applied, and compared with the recorded angles (rms errors over
VALIDATION_S seconds). Where samples were lost (a recorder that fell behind) the torque in
between is unknown: each stretch without loss is then simulated from the smoothed state at
its own start.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rip_core import linalg
from rip_ident import smoothing
from rip_ident.errors import ExcitationError, FitError, RecordingError
from rip_ident.experiment import FIT_PHASES, HELD_OUT_PHASE, wrap_hanging
from rip_ident.recording import Recording
from rip_model.dynamics import plant_rk4_kernel
from rip_model.effects import PlantEffects, friction_step_limit
from rip_model.errors import ParameterError
from rip_model.params import PlantParams
from rip_model.regressor import NAMES, regressor, regressor_jacobian

FIT_RATE_HZ = 200.0       # rows per second kept per recording
OUTLIER_SIGMAS = 5.0
MAX_OUTLIERS = 0.02        # never more than this fraction of a row class is dropped
ITERATIONS = 6
LIGHT_FRACTION = 0.3      # light smoothing: cut-off at this fraction of the sampling rate
LIGHT_MAX_HZ = 50.0
LIGHT_SPAN_S = 0.1
NOISE_BAND = 0.6          # noise variance estimated above this fraction of Nyquist
MAX_CORRECTION = 0.3      # largest share of the curvature the noise correction may take
CORRECTION_DOUBT = 0.5    # the noise correction's size is known to about this fraction
CI_Z = 1.96               # 95 % two-sided
VALIDATION_SKIP_S = 1.0   # held-out seconds skipped at its start (the torque jumps there)
STATE_FIT_S = 1.0         # validation: the initial state is fitted over this first stretch
VALIDATION_S = 10.0       # held-out seconds simulated and scored
MIN_MOTION_RAD = 0.02     # excitation checks
MIN_SAMPLES = 200
MIN_STRETCH_S = 1.0       # validation: shorter stretches between lost samples are skipped
GAP_FACTOR = 1.5          # a step longer than this many periods is a gap (lost samples)
SIGN_VELOCITY = 0.01      # rad/s, the smoothing of sign(q') in the dry friction's columns
OFFSET_ITERATIONS = 3     # rounds of the pendulum offset at most (the module docstring) ...
OFFSET_TOLERANCE = 1e-5   # rad: ... fewer where the correction falls below this
EFFECT_NAMES = ('coulomb_arm', 'coulomb_pendulum', 'pendulum_zero_offset', 'deadzone')
# columns: P1..P7, the two dry frictions, P5 times the offset's correction, the dead-zone
COLUMNS = len(NAMES) + len(EFFECT_NAMES)


@dataclass
class Validation:
    """The twin against the recording over the held-out part."""

    t: np.ndarray
    recorded: np.ndarray      # (n, 2) q1, q2 [rad]
    simulated: np.ndarray     # (n, 2)
    torque: np.ndarray        # (n,) applied torque [N m]
    rms: dict[str, float]     # arm, pendulum [rad]
    source: str


@dataclass
class FitResult:
    P: dict[str, float]
    ci: dict[str, float]                 # half-width of the 95 % interval, same units as P
    #                                      and as the effects
    residual_rms: dict[str, float]       # arm [N m], pendulum [N m], of the kept rows
    rows: int
    outliers: int
    sources: list[str]
    validation: list[Validation] = field(default_factory=list)
    motor: object = None                 # rip_ident.motor.MotorResult of a fit from volts
    effects: dict[str, float] = field(default_factory=dict)   # EFFECT_NAMES: N m, N m, rad

    @property
    def validation_rms(self) -> dict[str, float]:
        """Worst rms over the validated recordings [rad]."""
        if not self.validation:
            return {'arm': math.nan, 'pendulum': math.nan}
        return {k: max(v.rms[k] for v in self.validation) for k in ('arm', 'pendulum')}

    def plant(self) -> PlantParams:
        return PlantParams(**self.P)

    def as_json(self) -> dict:
        return {**{n: self.P[n] for n in NAMES}, **self.effects, 'ci': dict(self.ci),
                'residual_rms': dict(self.residual_rms),
                'validation_rms_rad': self.validation_rms, 'rows': self.rows,
                'outliers': self.outliers, 'bags': list(self.sources),
                'motor': self.motor.as_json() if self.motor else None}


@dataclass
class _Rows:
    arm_x: np.ndarray
    arm_y: np.ndarray
    pend_x: np.ndarray
    arm_j: np.ndarray         # (n, 4, 7) d Y_arm / d (q1', q2', q1'', q2'')
    pend_j: np.ndarray
    noise_var: np.ndarray     # (4,) variances of the noise in q1', q2', q1'', q2''
    step: int                 # thinning factor
    lag: int                  # HAC lag in kept rows


def _period(rec: Recording) -> float:
    if len(rec) < MIN_SAMPLES:
        raise RecordingError(f'{rec.source}: only {len(rec)} joint_states samples, need at '
                             f'least {MIN_SAMPLES}')
    dt = np.diff(rec.t)
    period = float(np.median(dt))
    inside = dt[dt < GAP_FACTOR * period]
    if not period > 0.0 or np.any(np.abs(inside - period) > 0.05 * period):
        raise RecordingError(f'{rec.source}: joint_states samples are not evenly spaced '
                             '(a real-time plant that fell behind?)')
    return period


def segments(rec: Recording, period: float) -> list[tuple[int, int]]:
    """[start, stop) index ranges without lost samples (a gap: > GAP_FACTOR periods)."""
    cuts = np.flatnonzero(np.diff(rec.t) > GAP_FACTOR * period) + 1
    edges = [0, *cuts.tolist(), len(rec)]
    return list(zip(edges[:-1], edges[1:]))


def fit_mask(rec: Recording) -> np.ndarray:
    """Return the samples used for the fit: the fit phases, or all but the held-out tail."""
    if rec.phases:
        return rec.phase_mask(FIT_PHASES)
    return rec.t < rec.t[-1] - VALIDATION_S - 1.0


def held_out_mask(rec: Recording) -> np.ndarray:
    if rec.phases:
        return rec.phase_mask((HELD_OUT_PHASE,))
    return rec.t >= rec.t[-1] - VALIDATION_S - 1.0


def check_excitation(rec: Recording, mask: np.ndarray) -> None:
    """Raise ExcitationError naming what is missing when the fit part excites too little."""
    if mask.sum() < MIN_SAMPLES:
        raise ExcitationError(f'{rec.source}: only {int(mask.sum())} samples outside the '
                              'held-out part: nothing to fit')
    pend = np.array([wrap_hanging(v) for v in rec.q2[mask]])
    if np.ptp(pend) / 2.0 <= MIN_MOTION_RAD and np.max(np.abs(pend)) <= MIN_MOTION_RAD:
        raise ExcitationError(f'{rec.source}: pendulum never moved more than '
                              f'{MIN_MOTION_RAD:g} rad: no free-swing data')
    if np.ptp(rec.q1[mask]) / 2.0 <= MIN_MOTION_RAD:
        raise ExcitationError(f'{rec.source}: arm never moved more than {MIN_MOTION_RAD:g} '
                              'rad: no arm excitation data')
    if np.max(np.abs(rec.effort[mask])) < 1e-3:
        raise ExcitationError(f'{rec.source}: the applied torque (joint_states effort) is zero '
                              'throughout: no excitation')


def light_taps(period: float) -> np.ndarray:
    """
    Return the light smoothing before differentiation.

    It passes all of the motion (up to LIGHT_FRACTION of the sampling rate, at most
    LIGHT_MAX_HZ) and only tames the noise.
    """
    return smoothing.lowpass_taps(period, min(LIGHT_FRACTION / period, LIGHT_MAX_HZ), LIGHT_SPAN_S)


def _smoothed(rec: Recording, period: float, cutoff_hz: float):
    """
    Per stretch between lost samples (its ends dropped).

    The lightly smoothed (q1, q2, q1', q2', q1'', q2'') the regressor is built from, the same
    after the fit's low-pass (for initial states), the torque about each sample, and the mask
    of trustworthy samples.
    """
    taps = smoothing.lowpass_taps(period, cutoff_hz)
    light = light_taps(period)
    m = smoothing.margin(taps) + smoothing.margin(light)
    raw = [np.zeros(len(rec)) for _ in range(6)]
    strong = [np.zeros(len(rec)) for _ in range(6)]
    valid = np.zeros(len(rec), dtype=bool)
    q2_all = np.unwrap(rec.q2)
    torque = smoothing.torque_at_samples(rec.effort)
    for a, b in segments(rec, period):
        if b - a <= 2 * m + 1:
            continue
        q1, dq1, ddq1 = smoothing.derivatives(rec.q1[a:b], period, light)
        q2, dq2, ddq2 = smoothing.derivatives(q2_all[a:b], period, light)
        for arr, st, seg in zip(raw, strong, (q1, q2, dq1, dq2, ddq1, ddq2)):
            arr[a:b] = seg
            st[a:b] = smoothing.lowpass(seg, taps)
        torque[b - 1] = rec.effort[b - 1]
        valid[a + m:b - m] = True
    return taps, light, tuple(raw), tuple(strong), torque, valid


def extended_regressor(q2, dq1, dq2, ddq1, ddq2, torque) -> np.ndarray:
    """Y of rip_model.regressor with the effects' columns (module docstring): (n, 2, 11)."""
    y = np.zeros(np.shape(q2) + (2, COLUMNS))
    y[..., :len(NAMES)] = regressor(q2, dq1, dq2, ddq1, ddq2)
    y[..., 0, 7] = np.tanh(np.asarray(dq1) / SIGN_VELOCITY)
    y[..., 1, 8] = np.tanh(np.asarray(dq2) / SIGN_VELOCITY)
    y[..., 1, 9] = np.cos(q2)
    y[..., 0, 10] = np.sign(torque)   # scale-free: a torque per volt scales it with u
    return y


# the columns of extended_regressor's (n, 2 * COLUMNS) layout that depend on q2, and so on
# the pendulum offset: the arm row's P2 and P3 terms, the pendulum row's P2, P3, P5 and delta
ANGLE_COLUMNS = (1, 2, COLUMNS + 1, COLUMNS + 2, COLUMNS + 4, COLUMNS + 9)


class _Recording:
    """One recording's smoothed signals and masks, and its low-passed columns that keep."""

    def __init__(self, rec: Recording, cutoff_hz: float) -> None:
        self.rec, self.period = rec, _period(rec)
        mask = fit_mask(rec)
        check_excitation(rec, mask)
        self.taps, light, self.signals, strong, self.torque, self.valid = _smoothed(
            rec, self.period, cutoff_hz)
        self.step = max(1, int(round(1.0 / (self.period * FIT_RATE_HZ))))
        self.keep = np.flatnonzero(mask & self.valid)[::self.step]
        _, sq2, sdq1, sdq2, _, _ = strong
        self.strong = (sq2[self.keep], sdq1[self.keep], sdq2[self.keep])
        self.noise = derivative_noise(rec, self.period, linalg.convolve(self.taps, light),
                                      self.valid)
        self.torque_filtered = self._lowpass(self.torque)
        self.fixed: dict[int, np.ndarray] = {}   # the columns free of q2, filtered once

    def _lowpass(self, column: np.ndarray) -> np.ndarray:
        out = np.zeros(len(self.rec))
        if np.any(column):
            for a, b in segments(self.rec, self.period):
                if self.valid[a:b].any():
                    out[a:b] = smoothing.lowpass(column[a:b], self.taps)
        return out

    def rows(self, pendulum_offset: float) -> _Rows:
        """
        Return the regressor rows, the pendulum angles less `pendulum_offset`.

        Built from the lightly smoothed signals and then, columns and torque alike,
        low-passed by the same filter (the identity Y P = u is linear in P, so filtering both
        sides keeps it exact, also for the terms nonlinear in q).
        """
        _, q2, dq1, dq2, ddq1, ddq2 = self.signals
        n = len(self.rec)
        y = extended_regressor(q2 - pendulum_offset, dq1, dq2, ddq1, ddq2,
                               self.torque).reshape(n, 2 * COLUMNS)
        yf = np.zeros_like(y)
        for col in range(2 * COLUMNS):
            if col in ANGLE_COLUMNS:
                yf[:, col] = self._lowpass(y[:, col])
            else:
                if col not in self.fixed:
                    self.fixed[col] = self._lowpass(y[:, col])
                yf[:, col] = self.fixed[col]
        yf = yf.reshape(n, 2, COLUMNS)
        keep = self.keep
        sq2, sdq1, sdq2 = self.strong
        j = np.zeros((len(keep), 2, 4, COLUMNS))   # the effects' columns carry no noise bias
        j[..., :len(NAMES)] = regressor_jacobian(sq2 - pendulum_offset, sdq1, sdq2)
        return _Rows(yf[keep, 0, :], self.torque_filtered[keep], yf[keep, 1, :], j[:, 0],
                     j[:, 1], self.noise, self.step,
                     max(1, int(math.ceil(len(self.taps) / self.step))))


def angle_noise(rec: Recording, period: float, valid: np.ndarray) -> tuple[float, float]:
    """
    Variance of the angle noise of (arm, pendulum) [rad^2].

    With the experiment's settle phase (both joints at rest): the variance there about a
    quadratic trend, but at least the quantization's q^2 / 12 (q = the encoder step, the
    smallest spacing of the recorded values; ~0 for continuous angles), which is what a
    moving encoder adds and a resting one hides. Without it: the variance in the top of the
    band, above NOISE_BAND x Nyquist (for white noise n and that high-pass 1 - g,
    var(n - g*n) = s^2 (1 - 2 g_0 + sum g^2)) - which counts as noise whatever motion a fast
    plant has up there.
    """
    settle = rec.phase_mask(('settle',)) if rec.phases else np.zeros(len(rec), dtype=bool)
    out = []
    for q in (np.asarray(rec.q1, dtype=float), np.unwrap(rec.q2)):
        if settle.sum() >= 50:
            t = rec.t[settle]
            resid = q[settle] - np.polyval(linalg.polyfit(t - t[0], q[settle], 2), t - t[0])
            values = np.unique(np.round(q, 12))
            spacing = np.diff(values)
            step = float(np.min(spacing[spacing > 1e-9])) if np.any(spacing > 1e-9) else 0.0
            out.append(max(float(np.var(resid)), step ** 2 / 12.0 if step > 1e-6 else 0.0))
            continue
        high = smoothing.lowpass_taps(period, NOISE_BAND * 0.5 / period)
        gain = 1.0 - 2.0 * high[len(high) // 2] + float(np.sum(high ** 2))
        resid = np.concatenate([(q[a:b] - smoothing.lowpass(q[a:b], high))[valid[a:b]]
                                for a, b in segments(rec, period)])
        out.append(float(np.var(resid)) / gain if len(resid) else 0.0)
    return out[0], out[1]


def derivative_noise(rec: Recording, period: float, taps: np.ndarray,
                     valid: np.ndarray) -> np.ndarray:
    """
    Return the variances of the noise in (q1', q2', q1'', q2'') after smoothing with `taps`.

    `taps`: the light smoothing and the fit's low-pass together.

    The angle noise (encoder quantization, electrical noise) is taken as white with the
    variance of angle_noise. Through the derivative filters h1 = h * D1 / T and
    h2 = h * D2 / T^2 (smoothing's stencils) it becomes s^2 sum h1^2 and s^2 sum h2^2; h1 is
    odd and h2 even, so the noise of a velocity and of the acceleration of the same joint are
    uncorrelated. (The regressor's noise is then J L(n), with J varying slowly against the
    filter.)
    """
    h1 = linalg.convolve(taps, smoothing.D1 / period)
    h2 = linalg.convolve(taps, smoothing.D2 / period ** 2)
    s1, s2 = angle_noise(rec, period, valid)
    return np.array([s1 * np.sum(h1 ** 2), s2 * np.sum(h1 ** 2),
                     s1 * np.sum(h2 ** 2), s2 * np.sum(h2 ** 2)])


def _robust_scale(r: np.ndarray) -> float:
    s = 1.4826 * float(np.median(np.abs(r - np.median(r))))
    return s if s > 0.0 else float(np.std(r)) or 1.0


def _hac_meat(x: np.ndarray, r: np.ndarray, lag: int) -> np.ndarray:
    """Sum over lags |k| <= lag of Bartlett-weighted g_t g_{t+k}^T, g_t = x_t r_t."""
    g = x * r[:, None]
    s = linalg.matmul(g.T, g)
    for k in range(1, min(lag, len(g) - 1) + 1):
        c = linalg.matmul(g[k:].T, g[:-k])
        s += (1.0 - k / (lag + 1.0)) * (c + c.T)
    return s


def _solve(classes, weights, inliers, scale, correct: bool = True) -> np.ndarray:
    """
    Bias-compensated weighted normal equations.

    (X^T W X - sum w^2 E[N^T N]) P = X^T W y, in columns scaled to unit norm.
    """
    a = np.zeros((COLUMNS, COLUMNS))
    noise = np.zeros((COLUMNS, COLUMNS))
    b = np.zeros(COLUMNS)
    for c, w, k in zip(classes, weights, inliers):
        x, y, wk = c[0][k], c[1][k], w[k]
        xw = (x * (wk ** 2)[:, None]).T
        a += linalg.matmul(xw, x)
        noise += c[4] * float(np.sum(wk ** 2))
        b += linalg.matmul(xw, y)
    d = np.outer(scale, scale)
    a, noise = a / d, noise / d
    # The correction must stay well inside the information: where it would take more than
    # MAX_CORRECTION of a direction's curvature (weak excitation, or "noise" that is really
    # signal above the cut-off) it is scaled down.
    ew, ev = linalg.eigh(a)
    root = linalg.matmul(ev * (1.0 / np.sqrt(np.maximum(ew, 1e-300))), ev.T)
    worst = float(np.max(linalg.eigvalsh(linalg.matmul(linalg.matmul(root, noise), root))))
    alpha = 0.0 if not correct else 1.0 if worst <= MAX_CORRECTION else MAX_CORRECTION / worst
    return linalg.solve(a - alpha * noise, b / scale) / scale


def least_squares(blocks: list[_Rows], uncertainty: bool = True):
    """
    Solve the weighted, outlier-pruned stacked problem.

    Returns (P, covariance, residual rms, rows kept, outliers, shift by the noise correction);
    the pendulum rows' right-hand side is zero. Without `uncertainty`, P alone (the rest
    None): the rounds of the pendulum offset need no interval.
    """
    classes = []   # (X, y, lag, kind, noise covariance of each row (n, 7, 7))
    for b in blocks:
        for x, y, jac, kind in ((b.arm_x, b.arm_y, b.arm_j, 'arm'),
                                (b.pend_x, np.zeros(len(b.pend_x)), b.pend_j, 'pendulum')):
            classes.append((x, y, b.lag, kind,
                            np.einsum('nai,a,naj->ij', jac, b.noise_var, jac) / len(x)))
    x_all = np.vstack([c[0] for c in classes])
    scale = np.linalg.norm(x_all, axis=0)
    if np.any(scale == 0.0):
        missing = [(*NAMES, *EFFECT_NAMES)[i] for i in np.flatnonzero(scale == 0.0)]
        raise ExcitationError(f'the recordings do not excite {", ".join(missing)} at all')
    weights = [np.ones(len(c[1])) for c in classes]
    inliers = [np.ones(len(c[1]), dtype=bool) for c in classes]
    p = None
    for iteration in range(ITERATIONS):
        first = iteration == 0
        p = _solve(classes, weights, inliers, scale)
        changed = False
        for i, c in enumerate(classes):
            r = c[1] - linalg.matmul(c[0], p)
            sigma = _robust_scale(r[inliers[i]])
            if first:
                weights[i] = np.full(len(r), 1.0 / sigma)
            sigma = sigma if first else 1.0 / weights[i][0]
            limit = max(OUTLIER_SIGMAS * sigma, float(np.quantile(np.abs(r), 1.0 - MAX_OUTLIERS)))
            new = np.abs(r) <= limit
            changed |= bool(np.any(new != inliers[i]))
            inliers[i] = new
        if not changed and not first:
            break
    if not uncertainty:
        return p, None, None, None, None, None
    shift = p - _solve(classes, weights, inliers, scale, correct=False)
    xs = [c[0][k] * w[k, None] for c, w, k in zip(classes, weights, inliers)]
    rs = [(c[1][k] - linalg.matmul(c[0][k], p)) * w[k]
          for c, w, k in zip(classes, weights, inliers)]
    bread = sum(linalg.matmul(x.T, x) for x in xs)
    try:
        bread_inv = linalg.inv(bread / np.outer(scale, scale)) / np.outer(scale, scale)
    except linalg.SingularMatrixError as exc:
        raise ExcitationError('the regressor is rank deficient: the recordings cannot tell '
                              'the parameters apart') from exc
    meat = sum(_hac_meat(x, r, c[2]) for x, r, c in zip(xs, rs, classes))
    cov = linalg.matmul(linalg.matmul(bread_inv, meat), bread_inv)
    resid = {}
    for kind in ('arm', 'pendulum'):
        rr = [c[1][k] - linalg.matmul(c[0][k], p)
              for c, k in zip(classes, inliers) if c[3] == kind]
        resid[kind] = float(np.sqrt(np.mean(np.concatenate(rr) ** 2)))
    kept = int(sum(k.sum() for k in inliers))
    return p, cov, resid, kept, int(sum((~k).sum() for k in inliers)), shift


def simulate(plant: PlantParams, state0, torques, period: float, max_dt: float = 0.001,
             effects: PlantEffects = PlantEffects()):
    """
    States (n, 4) at t_0 + k T, the torque torques[k] held over (t_k, t_k+1].

    The plant with the rig's `effects`, in steps short enough for its dry friction.
    """
    n_sub = max(1, int(math.ceil(period / max_dt - 1e-9)),
                int(math.ceil(period / friction_step_limit(plant, effects))))
    h = period / n_sub
    model = (*plant.as_tuple(), *effects.as_tuple())
    q1, q2, w1, w2 = (float(v) for v in state0)
    out = np.empty((len(torques), 4))
    for k, u in enumerate(torques):
        out[k] = q1, q2, w1, w2
        for _ in range(n_sub):
            q1, q2, w1, w2 = plant_rk4_kernel(*model, q1, q2, w1, w2, float(u), 0.0, h)
    return out


def initial_state(plant: PlantParams, guess, torques, recorded: np.ndarray, period: float,
                  seconds: float = STATE_FIT_S, iterations: int = 3,
                  effects: PlantEffects = PlantEffects()) -> tuple:
    """
    Return the twin's initial state.

    The smoothed state refined by Gauss-Newton so that the simulation matches the recorded
    angles over the first `seconds`. The arm is nearly an integrator, so a velocity error of a
    few hundredths of a rad/s (the noise of a smoothed 100 Hz encoder velocity) would otherwise
    grow into a drift of tenths of a radian.
    """
    n = min(len(torques), max(3, int(round(seconds / period))))
    x = np.array(guess, dtype=float)
    if n >= len(torques):
        return tuple(x)
    target = recorded[:n].ravel()
    steps = np.array([1e-4, 1e-4, 1e-3, 1e-3])
    for _ in range(iterations):
        base = simulate(plant, x, torques[:n], period, effects=effects)[:, :2].ravel()
        jac = np.empty((len(base), 4))
        for i in range(4):
            dx = np.zeros(4)
            dx[i] = steps[i]
            moved = simulate(plant, x + dx, torques[:n], period, effects=effects)[:, :2].ravel()
            jac[:, i] = (moved - base) / steps[i]
        try:
            delta = linalg.lstsq(jac, target - base)
        except linalg.SingularMatrixError:
            break   # the angles cannot tell the state's components apart: keep the estimate
        x = x + delta
    return tuple(x)


def validate(plant: PlantParams, rec: Recording, cutoff_hz: float = smoothing.DEFAULT_CUTOFF_HZ,
             seconds: float = VALIDATION_S, effects: PlantEffects = PlantEffects(),
             pendulum_offset: float = 0.0) -> Validation:
    """
    Simulate `plant` over the held-out part of `rec` with the recorded torque.

    The twin has the rig's dry friction (`effects`) and reads its pendulum angle
    `pendulum_offset` [rad] off, as the rig's encoder does.
    """
    period = _period(rec)
    idx = np.flatnonzero(held_out_mask(rec))
    _, _, _, (q1, q2, dq1, dq2, *_), _, valid = _smoothed(rec, period, cutoff_hz)
    idx = idx[valid[idx]]
    if len(idx):   # let the switch-over from the previous phase settle
        idx = idx[rec.t[idx] >= rec.t[idx[0]] + VALIDATION_SKIP_S]
    if len(idx) < 2:
        raise RecordingError(f'{rec.source}: no held-out part to validate on')
    # Each stretch without lost samples (at least MIN_STRETCH_S long) is simulated from the
    # smoothed state at its start, until `seconds` of held-out time are covered.
    breaks = np.flatnonzero((np.diff(idx) != 1) | (np.diff(rec.t[idx]) > GAP_FACTOR * period))
    n_left = int(round(seconds / period))
    parts = []
    for run in np.split(idx, breaks + 1):
        if len(run) * period < MIN_STRETCH_S or n_left <= 0:
            continue
        run = run[:n_left]
        n_left -= len(run)
        k0 = run[0]
        applied = rec.effort[np.minimum(run + 1, len(rec) - 1)]
        recorded = np.column_stack([rec.q1[run], np.unwrap(rec.q2)[run] - pendulum_offset])
        x0 = initial_state(plant, (q1[k0], q2[k0] - pendulum_offset, dq1[k0], dq2[k0]),
                           applied, recorded, period, effects=effects)
        parts.append((run, simulate(plant, x0, applied, period, effects=effects)
                      + np.array([0.0, pendulum_offset, 0.0, 0.0])))
    covered = sum(len(r) for r, _ in parts) * period
    if covered < 0.5 * seconds:
        raise RecordingError(f'{rec.source}: the held-out part has {covered:.1f} s without lost '
                             f'samples, need about {seconds:g} s to validate')
    idx = np.concatenate([r for r, _ in parts])
    sim = np.vstack([x for _, x in parts])
    recorded = np.column_stack([rec.q1[idx], np.unwrap(rec.q2)[idx]])
    err = sim[:, :2] - recorded
    rms = {'arm': float(np.sqrt(np.mean(err[:, 0] ** 2))),
           'pendulum': float(np.sqrt(np.mean(err[:, 1] ** 2)))}
    return Validation(rec.t[idx], recorded, sim[:, :2], rec.effort[idx], rms, rec.source)


def identify(recordings: list[Recording], cutoff_hz: float = smoothing.DEFAULT_CUTOFF_HZ,
             validate_model: bool = True) -> FitResult:
    """
    Fit P1..P7 and the effects to all recordings together.

    FitError / ExcitationError / RecordingError on failure (nothing is half-returned).
    """
    if not recordings:
        raise RecordingError('no recordings given')
    prepared = [_Recording(rec, cutoff_hz) for rec in recordings]
    offset = 0.0
    for round_ in range(OFFSET_ITERATIONS):
        blocks = [r.rows(offset) for r in prepared]
        p = least_squares(blocks, uncertainty=False)[0]
        if not p[4] > 0.0:
            raise FitError(f'the identified P5 {p[4]:.3g} is not positive: the recordings '
                           'are too poor or the model does not fit the rig')
        correction = float(p[9] / p[4])   # delta_r = (P5 delta_r) / P5
        if abs(correction) < OFFSET_TOLERANCE or round_ == OFFSET_ITERATIONS - 1:
            break
        offset += correction
    p, cov, resid, kept, outliers, shift = least_squares(blocks)
    offset += correction
    half = np.hypot(CI_Z * np.sqrt(np.maximum(np.diag(cov), 0.0)), CORRECTION_DOUBT * shift)
    half[9] /= p[4]
    effects = {'coulomb_arm': max(float(p[7]), 0.0), 'coulomb_pendulum': max(float(p[8]), 0.0),
               'pendulum_zero_offset': offset, 'deadzone': max(float(p[10]), 0.0)}
    values = {n: float(v) for n, v in zip(NAMES, p)}
    try:
        plant = PlantParams(**{n: max(v, 0.0) if n in ('P6', 'P7') else v
                               for n, v in values.items()})
    except ParameterError as exc:
        raise FitError(f'the identified P is not a valid plant ({exc}); '
                       'the recordings are too poor or the model does not fit the rig') from exc
    values = plant.as_dict()
    result = FitResult(values, {n: float(h) for n, h in zip((*NAMES, *EFFECT_NAMES), half)},
                       resid, kept, outliers, [r.source for r in recordings], effects=effects)
    if validate_model:
        twin = PlantEffects(coulomb_arm=effects['coulomb_arm'],
                            coulomb_pendulum=effects['coulomb_pendulum'],
                            deadzone=effects['deadzone'])
        result.validation = [validate(plant, rec, cutoff_hz, effects=twin,
                                      pendulum_offset=offset)
                             for rec in recordings if held_out_mask(rec).any()]
    return result
