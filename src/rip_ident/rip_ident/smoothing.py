"""Non-causal smoothing and differentiation of recorded, uniformly sampled signals.

The whole recording is available, so the angles are low-passed with a symmetric FIR filter
(a Blackman-windowed sinc: linear phase centred on the sample, i.e. zero phase, no lag) and
then differentiated by central differences:

    x_f  = h * x                                   (h symmetric, sum h = 1)
    x'   = (x_f[k+1] - x_f[k-1]) / (2 T)
    x''  = (x_f[k+1] - 2 x_f[k] + x_f[k-1]) / T^2

The same h is applied to the torque, so that every term of the regressor identity
Y(q, q', q'') P = u sees (to first order) the same filter: the filter's gain in the
passband cancels out of the least squares. The first and last `margin` samples, where the
filter runs off the record, are dropped.
"""

from __future__ import annotations

import math

import numpy as np

from rip_ident.errors import IdentParameterError

DEFAULT_CUTOFF_HZ = 12.0   # above the excitation (chirp <= 3 Hz, pendulum ~1 Hz and harmonics)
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


def derivatives(x, sample_period: float, taps: np.ndarray) -> tuple[np.ndarray, ...]:
    """(x_f, x', x'') of a uniformly sampled signal; entries within margin(taps) of the ends
    are unreliable (see `margin`)."""
    xf = lowpass(x, taps)
    d1 = np.zeros_like(xf)
    d2 = np.zeros_like(xf)
    d1[1:-1] = (xf[2:] - xf[:-2]) / (2.0 * sample_period)
    d2[1:-1] = (xf[2:] - 2.0 * xf[1:-1] + xf[:-2]) / sample_period ** 2
    return xf, d1, d2


def margin(taps: np.ndarray) -> int:
    """Samples to drop at each end: half the filter plus one for the differences."""
    return len(taps) // 2 + 1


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
