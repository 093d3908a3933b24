# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The command side of the safety layer, shared by the simulated plant and the rig driver.

A `CommandGuard` holds the latest torque command and decides what is actually applied:
zero when no command arrived within `timeout_s` (the watchdog), zero for a non-finite
command, and otherwise the command clamped to +-torque_limit. Time is whatever monotonic
clock the caller uses, in seconds.
"""

from __future__ import annotations

import math

from rip_core.errors import GuardParameterError


class CommandGuard:
    """Watchdog, finiteness check and saturation for the arm torque command [N m]."""

    def __init__(self, timeout_s: float, torque_limit: float) -> None:
        self.set_limits(timeout_s, torque_limit)
        self._command = 0.0
        self._received_at: float | None = None
        self.last_fault = ''

    def set_limits(self, timeout_s: float, torque_limit: float) -> None:
        if not (math.isfinite(timeout_s) and timeout_s > 0.0):
            raise GuardParameterError(f'command timeout must be > 0 s, got {timeout_s!r}')
        if not (math.isfinite(torque_limit) and torque_limit > 0.0):
            raise GuardParameterError(f'torque limit must be > 0 N m, got {torque_limit!r}')
        self.timeout_s = timeout_s
        self.torque_limit = torque_limit

    def command(self, torque: float, now_s: float) -> bool:
        """Register a command; returns False (and keeps zero) when it is not finite."""
        if not math.isfinite(torque):
            self._command = 0.0
            self._received_at = now_s
            self.last_fault = f'non-finite torque command {torque!r}'
            return False
        self._command = float(torque)
        self._received_at = now_s
        return True

    def clear(self) -> None:
        """Forget the command (e.g. after a reset): output zero until the next one."""
        self._command = 0.0
        self._received_at = None

    def is_stale(self, now_s: float) -> bool:
        return self._received_at is None or now_s - self._received_at > self.timeout_s

    def output(self, now_s: float) -> float:
        """Return the torque to apply now [N m]."""
        if self.is_stale(now_s):
            return 0.0
        return max(-self.torque_limit, min(self.torque_limit, self._command))
