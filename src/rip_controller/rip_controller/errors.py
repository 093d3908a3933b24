# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Exceptions of rip_controller: one root, specific subclasses."""

from rip_msgs.errors import RipError


class RipControllerError(RipError):
    """Root of every error raised by rip_controller."""


class TrajectoryError(RipControllerError, ValueError):
    """A reference trajectory parameter is invalid."""


class GainError(RipControllerError, ValueError):
    """A controller gain or limit is invalid (out of range, non-finite, violates eq. 18)."""
