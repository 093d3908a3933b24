# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Exceptions of rip_bringup: one root, specific subclasses. The CLI prints them as one line."""

from rip_msgs.errors import RipError


class RipToolError(RipError):
    """Root of every error the `rip` command reports to the user (exit code 2)."""


class UsageError(RipToolError):
    """A command-line value is malformed (e.g. --set without NAME=VALUE)."""


class InputFileError(RipToolError):
    """An input file is missing or malformed."""
