# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Non-causal smoothing and differentiation of recorded, uniformly sampled signals.

The whole recording is available, so the angles are low-passed with a symmetric FIR filter
(a Blackman-windowed sinc: linear phase centred on the sample, i.e. zero phase, no lag) and
then differentiated by fourth-order central differences:

    x_f  = h * x                                   (h symmetric, sum h = 1)
    x'   = (x_f[k-2] - 8 x_f[k-1] + 8 x_f[k+1] - x_f[k+2]) / (12 T)
    x''  = (-x_f[k-2] + 16 x_f[k-1] - 30 x_f[k] + 16 x_f[k+1] - x_f[k+2]) / (12 T^2)

rip_ident.fit uses two such filters: a light one (wide band) before differentiating, and
the fit's low-pass (DEFAULT_CUTOFF_HZ) applied afterwards to every column of the regressor
and to the torque alike - the identity Y(q, q', q'') P = u is linear in P, so it survives
that second filter exactly. The first and last `margin` samples, where a filter runs off
the record, are dropped.
"""

from __future__ import annotations

import numpy as np

from rip_core import libm, linalg
from rip_ident.errors import IdentParameterError

# The fit's low-pass. It passes the excitation (chirp <= 3 Hz at gain 0.79, pendulum ~1-2 Hz
# at 0.92-0.98) and rolls off above it, where the differentiated angles carry little but
# noise (its spectrum in an acceleration grows as f^4): at 100 Hz, 4.5 instead of 6 Hz
# halves the spread of P1, P3..P5 and narrows P2's, the least excited P, by a quarter.
DEFAULT_CUTOFF_HZ = 4.5
DEFAULT_SPAN_S = 0.5       # filter length in time: transition band ~ 5.5 / span = 11 Hz


def lowpass_taps(sample_period: float, cutoff_hz: float = DEFAULT_CUTOFF_HZ,
                 span_s: float = DEFAULT_SPAN_S) -> np.ndarray:
    """Symmetric FIR low-pass (odd length, unit DC gain) for sampling period T [s]."""
    nyquist = 0.5 / sample_period
    if not 0.0 < cutoff_hz < nyquist:
        raise IdentParameterError(f'smoothing cut-off must be in (0, {nyquist:g}) Hz at this '
                                  f'sampling rate, got {cutoff_hz:g}')
    half = max(2, int(round(0.5 * span_s / sample_period)))
    k = np.arange(-half, half + 1, dtype=float)
    wc = 2.0 * cutoff_hz * sample_period          # cut-off as a fraction of Nyquist
    x = np.pi * wc * k
    sinc = np.ones_like(x)                         # sin(x) / x, 1 at x = 0
    off_centre = x != 0.0
    sinc[off_centre] = libm.sin(x[off_centre]) / x[off_centre]
    blackman = 0.42 + 0.5 * libm.cos(np.pi * k / half) + 0.08 * libm.cos(2.0 * np.pi * k / half)
    taps = wc * sinc * blackman
    return taps / taps.sum()


def lowpass(x, taps: np.ndarray) -> np.ndarray:
    """Zero-phase filtered copy of x (same length; the ends are not trustworthy)."""
    return linalg.convolve(x, taps, mode='same')


D1 = np.array([-1.0, 8.0, 0.0, -8.0, 1.0]) / 12.0          # x' T, convolution order
D2 = np.array([-1.0, 16.0, -30.0, 16.0, -1.0]) / 12.0       # x'' T^2


def derivatives(x, sample_period: float, taps: np.ndarray) -> tuple[np.ndarray, ...]:
    """
    (x_f, x', x'') of a uniformly sampled signal.

    x_f = h * x, then fourth-order central differences (error (w T)^4 / 30 and / 90 instead of
    (w T)^2 / 6 and / 12 of the 3-point stencils: at 100 Hz a 10 Hz component is differentiated
    to 0.5 % rather than 7 %). Entries within margin(taps) of the ends are unreliable.
    """
    xf = lowpass(x, taps)
    d1 = np.zeros_like(xf)
    d2 = np.zeros_like(xf)
    d1[2:-2] = linalg.convolve(xf, D1, mode='valid') / sample_period
    d2[2:-2] = linalg.convolve(xf, D2, mode='valid') / sample_period ** 2
    return xf, d1, d2


def margin(taps: np.ndarray) -> int:
    """Return the samples to drop at each end: half the filter plus two for the differences."""
    return len(taps) // 2 + 2


def torque_at_samples(effort) -> np.ndarray:
    """
    Return the torque about each sample instant t_k from the recorded efforts.

    effort[k] is the torque held over (t_{k-1}, t_k] (what the plant and the driver put in
    joint_states); the value at the instant t_k is taken as the mean of the periods before
    and after it, so that a torque step at t_k is centred like the angles' smoothing.
    """
    e = np.asarray(effort, dtype=float)
    out = e.copy()
    out[:-1] = 0.5 * (e[:-1] + e[1:])
    return out
