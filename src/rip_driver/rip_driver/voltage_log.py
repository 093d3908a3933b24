# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The sim backend's voltage log: the simulated card's output register, in a file.

One line, `repr` of the voltage padded to a fixed width and rewritten in place, so a reader
never sees a half-written value. It outlives the driver, as a card's output does: after
the driver exits it holds the last voltage written, and the output guard zeroes it when the
driver dies (rip_driver.output_guard). No heavy imports: the guard writes it at once.
"""

from __future__ import annotations

import os

from rip_driver.errors import DaqConfigurationError, DaqIOError

RECORD_BYTES = 32  # per record, newline included


def open_voltage_log(path: str, truncate: bool = True) -> int:
    """Open (create) the log at `path` for writing; its file descriptor."""
    flags = os.O_WRONLY | os.O_CREAT | (os.O_TRUNC if truncate else 0)
    try:
        return os.open(path, flags, 0o644)
    except OSError as exc:
        error = DaqConfigurationError if truncate else DaqIOError
        raise error(f'cannot open the sim voltage log {path}: {exc.strerror}') from None


def write_voltage_record(fd: int, volts: float) -> None:
    """Rewrite the log open on `fd` with `volts`."""
    os.pwrite(fd, (repr(volts).ljust(RECORD_BYTES - 1) + '\n').encode(), 0)


def zero_voltage_log(path: str) -> None:
    """Write 0 V into the log at `path`; DaqIOError if it cannot be opened."""
    fd = open_voltage_log(path, truncate=False)
    try:
        write_voltage_record(fd, 0.0)
    finally:
        os.close(fd)


def read_voltage_log(path: str) -> float:
    """Return the voltage the log at `path` holds [V]; DaqIOError if there is none."""
    try:
        with open(path, encoding='ascii') as log:
            return float(log.read())
    except (OSError, ValueError) as exc:
        raise DaqIOError(f'cannot read the sim voltage log {path}: {exc}') from None
