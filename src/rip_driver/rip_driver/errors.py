# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Exceptions of rip_driver: one root, specific subclasses.

Every error the driver or `rip rig check` can meet on a rig (missing driver, wrong channel
names, a DAQ that fails mid-run, a bad parameter) is a RipDriverError - a refused motor
parameter is rip_model's ParameterError - so the node and the CLI report it as one line
instead of a traceback.
"""

from rip_msgs.errors import RipError


class RipDriverError(RipError):
    """Root of every error raised by rip_driver."""


class DriverParameterError(RipDriverError, ValueError):
    """A driver, motor, encoder or safety parameter is out of its valid range."""


class DaqDriverMissingError(RipDriverError):
    """The NI-DAQmx driver (or the nidaqmx Python package) is not installed on this machine."""


class DriverStartError(RipDriverError):
    """The driver's lifecycle did not reach active at start (autostart): why, in one line."""


class DaqConfigurationError(RipDriverError):
    """The DAQ refused the configuration: unknown device or channel, range not supported."""


class DaqIOError(RipDriverError):
    """A read or write on a configured DAQ failed while running."""


class OutputGuardError(RipDriverError):
    """The output guard (rip_driver.output_guard) did not start: the DAQ is not opened."""


class SimulatedDaqFault(DaqIOError):
    """Raised by the sim backend on request (test-only fault injection, `sim_raise_in_cycle`)."""
