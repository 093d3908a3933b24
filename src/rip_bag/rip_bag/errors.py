# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Exceptions of rip_bag: one root, specific subclasses.

Every message is one line a user can act on; the `rip bag` commands print it as is.
"""

from rip_msgs.errors import RipError


class BagError(RipError):
    """Root of every error raised by rip_bag."""


class BagNotFoundError(BagError):
    """The bag path does not exist, or a bag directory holds no .mcap file."""


class BagExistsError(BagError):
    """The output of a recording already exists; rip never overwrites a bag."""


class EmptyBagError(BagError):
    """The .mcap file has zero bytes."""


class NotMcapError(BagError):
    """The file does not start with the MCAP magic bytes."""


class BagWriteError(BagError):
    """
    Writing a bag failed (disk full, file size limit, I/O error).

    A recording keeps what it had flushed (rip bag recover); a replacement leaves the original
    as it was.
    """


class CorruptBagError(BagError):
    """The file is MCAP but a record in it cannot be read (bad length, CRC, compression)."""


class MessageContentError(BagError):
    """
    A message decodes but does not carry what the graph's contract says (rip_msgs.convert).

    e.g. a JointState without the two joint names.
    """


class TruncatedBagError(CorruptBagError):
    """
    The file ends before its summary and footer: a recording that was cut off.

    `rip bag recover` rewrites the file around the complete records it holds.
    """


class SchemaNotFoundError(BagError):
    """No installed .msg file defines a message type (or one of its dependencies)."""


class UnknownTypeError(BagError):
    """A message type recorded in a bag has no importable Python class here."""
