# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Exceptions of rip_ident: one root, specific subclasses; the CLI prints them as one line."""

from rip_msgs.errors import RipError


class IdentError(RipError):
    """Root of every error of the identification."""


class IdentParameterError(IdentError):
    """A configuration value of the experiment or the fit is out of its range."""


class RecordingError(IdentError):
    """A bag or recording lacks what the fit needs (topics, samples, a regular clock)."""


class ExcitationError(RecordingError):
    """The recording does not excite the parameters (e.g. the pendulum never swung)."""


class FitError(IdentError):
    """The least-squares problem has no trustworthy solution (rank, invalid P)."""
