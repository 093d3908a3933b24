# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Compiled inner loop of the adaptive neural law (eq. 31 with update laws 41, 42).

Written as plain numeric Python over arrays and compiled with numba when it is installed
(rip_core.jit); without numba the very same function runs interpreted, only slower.
`laws.AdaptiveNeuralLaw` is the documented interface; this module is its hot path: one call
per control step does the features, the law, the Euler update of the weights,
the e-modification and the projection of Remark 2.

Saturation-aware adaptation (no windup): the update laws assume that the torque the law
computed is the torque the plant got. The weights therefore move only in a period where
that holds: `adapt` is true (the caller knows of no blending, clipping or fault downstream)
and the command is inside +-u_max. In any other period the estimator holds its weights, so
a long saturation cannot drive W_f deeper into it nor W_g towards the clipped torque.

Layout: x is the network input (rip_controller.neural.network_inputs), v is len(x) x 2m
with columns [V_f | V_g], w and w0 are [W_f, W_g], phi is a scratch
buffer that holds [phi_f, phi_g] after the call.
"""

import math

from rip_core.jit import njit


@njit
def adaptive_step(x, v, w, w0, phi, m, k1, k2, k3, K_f, K_g, k_wf, k_wg, G_min, eta,
                  robust_width, u_max, e1, e2, de1, de2, qdd_ref, dt, adapt):
    """
    One control step; returns (u [N m], y [rad/s], F_hat, G_hat, |W_f|, |W_g|, u_raw).

    u is saturated to +-u_max, u_raw is the law's unsaturated torque. Updates w (when it
    adapts, see the module docstring) and phi in place; the norms are those of the weights
    after the step.
    """
    for j in range(2 * m):
        z = 0.0
        for i in range(x.shape[0]):
            z += x[i] * v[i, j]
        phi[j] = math.tanh(z) if j < m else 1.0 / (1.0 + math.exp(-z))
    f_hat = 0.0
    g_raw = 0.0
    for j in range(m):
        f_hat += w[j] * phi[j]
        g_raw += w[m + j] * phi[m + j]
    g_hat = min(g_raw, -G_min)                                       # Remark 2
    y = k1 * e1 + k2 * e2 + de1 + de2                                # eq. (17)
    u_s = eta * math.tanh(y / robust_width)                          # bounded robust term
    u = (k1 * de1 + k2 * de2 + qdd_ref - f_hat + k3 * y + u_s) / g_hat   # eq. (31)
    if not math.isfinite(u):
        return u, y, f_hat, g_hat, math.nan, math.nan, u
    u_raw = u
    u = max(-u_max, min(u_max, u))
    if not adapt or u != u_raw:
        dt = 0.0
    abs_y = abs(y)
    a_f = dt * K_f * y
    a_g = dt * K_g * y * u
    l_f = dt * K_f * k_wf * abs_y
    l_g = dt * K_g * k_wg * abs_y
    g_new = 0.0
    phi_g_sq = 0.0
    for j in range(m):
        w[j] += a_f * phi[j] + l_f * (w[j] - w0[j])                  # (41) + e-modification
        jg = m + j
        w[jg] += a_g * phi[jg] + l_g * (w[jg] - w0[jg])              # (42) + e-modification
        g_new += w[jg] * phi[jg]
        phi_g_sq += phi[jg] * phi[jg]
    excess = g_new + G_min
    if excess > 0.0:                                                 # projection, Remark 2
        scale = excess / phi_g_sq
        for j in range(m):
            w[m + j] -= scale * phi[m + j]
    wf_sq = 0.0
    wg_sq = 0.0
    for j in range(m):
        wf_sq += w[j] * w[j]
        wg_sq += w[m + j] * w[m + j]
    return u, y, f_hat, g_hat, math.sqrt(wf_sq), math.sqrt(wg_sq), u_raw
