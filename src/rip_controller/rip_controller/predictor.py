# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Delay compensation: the state at the time the command acts, from the nominal model.

A sample that reaches the controller `delay_samples` periods after it was taken describes
the plant as it was then; the commands the controller sent in the meantime are already
acting. The predictor replays them on the nominal model (RK4, the plant's own integrator)
from the measured state,

    x_hat(t_k) = Phi(x_meas(t_k - d T); u[k-d], ..., u[k-1]),

so every law and every supervisor test sees the state at t_k. With delay_samples = 0 it
returns the measurement unchanged. The prediction error is the model error over d T
(tens of milliseconds), not over the whole run.
"""

from __future__ import annotations

import math

import numpy as np

from rip_core.jit import njit
from rip_model.dynamics import rk4_kernel
from rip_model.params import PlantParams

MAX_PREDICTION_STEP = 0.002   # s, RK4 step of the prediction


class StatePredictor:
    """
    Delay compensation over the last `delay_samples` commands.

    Keeps those commands (`commands`, oldest first) and predicts over them.
    """

    def __init__(self, delay_samples: int) -> None:
        self.delay_samples = delay_samples
        self.commands = np.zeros(delay_samples)
        self.reset()

    def reset(self) -> None:
        """Forget the commands sent (zeros: what the plant's watchdog applies after a stall)."""
        self.commands[:] = 0.0

    def record(self, torque: float) -> None:
        """Record the command sent this period [N m] (0 when none was)."""
        record_command(self.commands, torque)

    def predict(self, model: PlantParams, measured, period: float):
        """Return the state d periods after `measured` under the recorded commands."""
        return predict_state(np.array(model.as_tuple()), self.commands, period,
                             *(float(v) for v in measured))


@njit
def record_command(commands, torque):
    """Shift the command history by one and append `torque` (non-finite: 0)."""
    n = commands.shape[0]
    if n:
        for i in range(n - 1):
            commands[i] = commands[i + 1]
        commands[n - 1] = torque if math.isfinite(torque) else 0.0


@njit
def predict_state(model, commands, period, q1, q2, w1, w2):
    """StatePredictor.predict with `model` = (P1, ..., P7)."""
    if commands.shape[0] == 0 or not period > 0.0:
        return q1, q2, w1, w2
    substeps = max(1, math.ceil(period / MAX_PREDICTION_STEP - 1e-9))
    h = period / substeps
    P1, P2, P3, P4, P5, P6, P7 = (model[0], model[1], model[2], model[3], model[4], model[5],
                                  model[6])
    for u in commands:
        for _ in range(substeps):
            q1, q2, w1, w2 = rk4_kernel(P1, P2, P3, P4, P5, P6, P7, q1, q2, w1, w2, u, 0.0, h)
    return q1, q2, w1, w2
