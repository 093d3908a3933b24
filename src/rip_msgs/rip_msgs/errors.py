# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The root of every error of the stack, and the errors of rip_msgs.

Every package's own root derives from RipError (rip_core.errors.RipCoreError,
rip_bag.errors.BagError, ...), each with specific subclasses, and every message is one line
a user can act on: the `rip` command prints it as `rip VERB: error: MESSAGE` with exit code
2 (rip_bringup.exit_codes), a node logs it and exits 2.
"""


class RipError(Exception):
    """Root of every error the stack raises for a user to read."""


class ConversionError(RipError, ValueError):
    """A message does not carry what the contract says it must."""


class CdrError(ConversionError):
    """Serialized bytes that are not the message they should be (rip_msgs.cdr)."""
