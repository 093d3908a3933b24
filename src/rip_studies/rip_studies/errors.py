# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Exceptions of rip_studies: one root, specific subclasses."""

from rip_msgs.errors import RipError


class StudyError(RipError):
    """Root of every error raised by rip_studies."""


class OverrideError(StudyError, ValueError):
    """A KEY=VALUE override names no parameter of a set-up, or its value is refused."""


class SweepError(StudyError, ValueError):
    """A sweep cannot be set up, e.g. no plant of a draw satisfies the method's premises."""


class ClusterError(StudyError):
    """The Dask cluster stopped a sweep or cannot run it: no scheduler, lost, no worker."""


class StudyInputError(StudyError):
    """A study's input file is not what it needs (e.g. not a file of `rip ident fit`)."""
