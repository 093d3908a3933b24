# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Exceptions of rip_scenarios: one root, specific subclasses."""

from rip_msgs.errors import RipError


class RipScenarioError(RipError):
    """Root of every error raised by rip_scenarios."""


class OverrideError(RipScenarioError, ValueError):
    """A KEY=VALUE override names no parameter of a set-up, or its value is refused."""
