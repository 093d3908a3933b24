# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Exceptions of rip_sim: one root, specific subclasses."""

from rip_msgs.errors import RipError


class RipSimError(RipError):
    """Root of every error raised by rip_sim."""


class ParameterError(RipSimError, ValueError):
    """A plant or sensor parameter is out of its valid range."""


class IntegrationDivergedError(RipSimError):
    """
    The integrator could not follow the dynamics: a step failed its check, or went non-finite.

    `sample` is the index of the first state it cannot vouch for, `what` says what failed
    ('non-finite state' or 'RK4 step error above tolerance'), `detail` by how much.
    """

    def __init__(self, message: str, *, sample: int, what: str, detail: str) -> None:
        super().__init__(message)
        self.sample, self.what, self.detail = sample, what, detail
