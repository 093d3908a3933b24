# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Exceptions of rip_core: one root, specific subclasses."""

from rip_msgs.errors import RipError


class RipCoreError(RipError):
    """Root of every error raised by rip_core."""


class GuardParameterError(RipCoreError, ValueError):
    """A command guard's or velocity estimator's setting is out of its valid range."""


class RosArgsError(RipCoreError):
    """A params file named on the command line cannot be read as rcl would read it."""


class SchedulingError(RipCoreError, ValueError):
    """A LoopScheduling parameter has a value it cannot take."""
