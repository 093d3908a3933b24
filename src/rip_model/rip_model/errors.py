# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Exceptions of rip_model: one root, specific subclasses."""

from rip_msgs.errors import RipError


class ModelError(RipError):
    """Root of every error raised by the plant model, its sensors and its motor."""


class ParameterError(ModelError, ValueError):
    """A plant, sensor or motor parameter is out of its valid range."""


class IntegrationDivergedError(ModelError):
    """
    The integrator could not follow the dynamics: a step failed its check, or went non-finite.

    `sample` is the index of the first state it cannot vouch for, `what` says what failed
    ('non-finite state' or 'RK4 step error above tolerance'), `detail` by how much.
    """

    def __init__(self, message: str, *, sample: int, what: str, detail: str) -> None:
        super().__init__(message)
        self.sample, self.what, self.detail = sample, what, detail
