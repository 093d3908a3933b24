"""Non-causal smoothing and differentiation of recorded, uniformly sampled signals.

The whole recording is available, so the angles are low-passed with a symmetric FIR filter
(a Blackman-windowed sinc: linear phase centred on the sample, i.e. zero phase, no lag) and
then differentiated by fourth-order central differences:

    x_f  = h * x                                   (h symmetric, sum h = 1)
    x'   = (x_f[k-2] - 8 x_f[k-1] + 8 x_f[k+1] - x_f[k+2]) / (12 T)
    x''  = (-x_f[k-2] + 16 x_f[k-1] - 30 x_f[k] + 16 x_f[k+1] - x_f[k+2]) / (12 T^2)

The same h is applied to the torque, so that every term of the regressor identity
Y(q, q', q'') P = u sees (to first order) the same filter: the filter's gain in the
passband cancels out of the least squares. The first and last `margin` samples, where the
filter runs off the record, are dropped.
"""

from __future__ import annotations

import math

import numpy as np

from rip_ident.errors import IdentParameterError

DEFAULT_CUTOFF_HZ = 6.0    # the fit's low-pass: above the excitation (chirp <= 3 Hz, pendulum ~1 Hz)
DEFAULT_SPAN_S = 0.5       # filter length in time: transition band ~ 5.5 / span = 11 Hz


def lowpass_taps(sample_period: float, cutoff_hz: float = DEFAULT_CUTOFF_HZ,
                 span_s: float = DEFAULT_SPAN_S) -> np.ndarray:
    """Symmetric FIR low-pass (odd length, unit DC gain) for sampling period T [s]."""
    nyquist = 0.5 / sample_period
    if not 0.0 < cutoff_hz < nyquist:
        raise IdentParameterError(f'smoothing cut-off must be in (0, {nyquist:g}) Hz at this '
                                  f'sampling rate, got {cutoff_hz:g}')
    half = max(2, int(round(0.5 * span_s / sample_period)))
    k = np.arange(-half, half + 1)
    wc = 2.0 * cutoff_hz * sample_period          # cut-off as a fraction of Nyquist
    taps = wc * np.sinc(wc * k) * np.blackman(2 * half + 1)
    return taps / taps.sum()


def lowpass(x, taps: np.ndarray) -> np.ndarray:
    """Zero-phase filtered copy of x (same length; the ends are not trustworthy)."""
    return np.convolve(np.asarray(x, dtype=float), taps, mode='same')


D1 = np.array([-1.0, 8.0, 0.0, -8.0, 1.0]) / 12.0          # x' T, convolution order
D2 = np.array([-1.0, 16.0, -30.0, 16.0, -1.0]) / 12.0       # x'' T^2


def derivatives(x, sample_period: float, taps: np.ndarray) -> tuple[np.ndarray, ...]:
    """(x_f, x', x'') of a uniformly sampled signal: x_f = h * x, then fourth-order central
    differences (error (w T)^4 / 30 and / 90 instead of (w T)^2 / 6 and / 12 of the 3-point
    stencils: at 100 Hz a 10 Hz component is differentiated to 0.5 % rather than 7 %).
    Entries within margin(taps) of the ends are unreliable."""
    xf = lowpass(x, taps)
    d1 = np.zeros_like(xf)
    d2 = np.zeros_like(xf)
    d1[2:-2] = np.convolve(xf, D1, mode='valid') / sample_period
    d2[2:-2] = np.convolve(xf, D2, mode='valid') / sample_period ** 2
    return xf, d1, d2


def margin(taps: np.ndarray) -> int:
    """Samples to drop at each end: half the filter plus two for the differences."""
    return len(taps) // 2 + 2


def torque_at_samples(effort) -> np.ndarray:
    """The torque about each sample instant t_k from the recorded efforts.

    effort[k] is the torque held over (t_{k-1}, t_k] (what the plant and the driver put in
    joint_states); the value at the instant t_k is taken as the mean of the periods before
    and after it, so that a torque step at t_k is centred like the angles' smoothing.
    """
    e = np.asarray(effort, dtype=float)
    out = e.copy()
    out[:-1] = 0.5 * (e[:-1] + e[1:])
    return out


def is_uniform(stamps_s, tolerance: float = 1e-3) -> bool:
    """Whether the sample times are evenly spaced to `tolerance` of a period."""
    t = np.asarray(stamps_s, dtype=float)
    if len(t) < 3:
        return False
    dt = np.diff(t)
    period = float(np.median(dt))
    return period > 0.0 and math.isfinite(period) and bool(
        np.all(np.abs(dt - period) <= tolerance * period))


SIGNAL_OVER_NOISE = 1e3    # PSD ratio that counts as motion rather than noise (30 dB)
CUTOFF_RANGE_HZ = (6.0, 40.0)


def choose_cutoff(signals, sample_period: float, segment_s: float = 4.0) -> float:
    """A cut-off [Hz] from the recording itself: 1.3 x the highest frequency where the
    angles' averaged periodogram stands SIGNAL_OVER_NOISE above the noise floor (its median
    above 0.6 x Nyquist, where no motion is), within CUTOFF_RANGE_HZ and 0.4 x the sampling
    rate. A plant with fast modes (a nearly singular mass matrix) gets a wider band, a slow
    one keeps the noise out."""
    fs = 1.0 / sample_period
    n = max(64, int(segment_s * fs))
    best = CUTOFF_RANGE_HZ[0] / 1.3
    for x in signals:
        x = np.asarray(x, dtype=float)
        if len(x) < 2 * n:
            continue
        window = np.hanning(n)
        starts = range(0, len(x) - n + 1, n // 2)
        psd = np.mean([np.abs(np.fft.rfft((x[s:s + n] - x[s:s + n].mean()) * window)) ** 2
                       for s in starts], axis=0)
        f = np.fft.rfftfreq(n, sample_period)
        kernel = np.ones(9) / 9.0
        psd = np.convolve(psd, kernel, mode='same')
        floor = float(np.median(psd[f > 0.3 * fs]))
        above = np.flatnonzero((psd > SIGNAL_OVER_NOISE * floor) & (f > 0.5))
        if len(above) and floor > 0.0:
            best = max(best, float(f[above[-1]]))
    return float(min(max(1.3 * best, CUTOFF_RANGE_HZ[0]), CUTOFF_RANGE_HZ[1], 0.4 * fs))
