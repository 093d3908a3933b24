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
from collections import deque

from rip_sim.dynamics import rk4_kernel
from rip_sim.params import PlantParams

MAX_PREDICTION_STEP = 0.002   # s, RK4 step of the prediction


class StatePredictor:
    """Keeps the last `delay_samples` commands and predicts over them."""

    def __init__(self, delay_samples: int) -> None:
        self.delay_samples = delay_samples
        self.reset()

    def reset(self) -> None:
        """Forget the commands sent (zeros: what the plant's watchdog applies after a stall)."""
        self._commands: deque[float] = deque([0.0] * self.delay_samples,
                                             maxlen=max(1, self.delay_samples))

    def record(self, torque: float) -> None:
        """Record the command sent this period [N m] (0 when none was)."""
        if self.delay_samples:
            self._commands.append(torque if math.isfinite(torque) else 0.0)

    def predict(self, model: PlantParams, measured, period: float):
        """Return the state d periods after `measured` under the recorded commands."""
        if not self.delay_samples or not period > 0.0:
            return tuple(measured)
        substeps = max(1, math.ceil(period / MAX_PREDICTION_STEP - 1e-9))
        h = period / substeps
        q1, q2, w1, w2 = (float(v) for v in measured)
        for u in self._commands:
            for _ in range(substeps):
                q1, q2, w1, w2 = rk4_kernel(model.P1, model.P2, model.P3, model.P4, model.P5,
                                            model.P6, model.P7, q1, q2, w1, w2, u, 0.0, h)
        return q1, q2, w1, w2
