# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Exceptions of rip_msgs: one root, every message one line."""


class ConversionError(ValueError):
    """A message does not carry what the contract says it must."""


class CdrError(ConversionError):
    """Serialized bytes that are not the message they should be (rip_msgs.cdr)."""
