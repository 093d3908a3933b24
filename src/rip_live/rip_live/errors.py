# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Exceptions of rip_live: one root, specific subclasses; every message is one line."""

from rip_msgs.errors import RipError


class LiveViewError(RipError):
    """Root of every error raised by rip_live."""


class BindRefused(LiveViewError):
    """The view was asked to listen on an address other than loopback without allow_remote."""


class UnknownParameterName(LiveViewError):
    """A parameter name from the view does not name a tunable node's parameter."""


class ServeError(LiveViewError):
    """The WebSocket server could not start (e.g. the port is taken)."""


class CdrError(LiveViewError):
    """Serialized bytes that are not the message they should be (rip_msgs.cdr, as reported)."""
