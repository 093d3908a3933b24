# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Exceptions of rip_analysis: one root, specific subclasses."""

from rip_msgs.errors import RipError


class RipAnalysisError(RipError):
    """Root of every error raised by rip_analysis."""


class SweepError(RipAnalysisError, ValueError):
    """A sweep cannot be set up, e.g. no plant of a draw satisfies the method's premises."""
