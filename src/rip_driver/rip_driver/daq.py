# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The DAQ backend interface: two encoder counters in, one motor voltage out, at a sample rate.

Life cycle (a backend is a context manager: `with backend:` opens and always closes it):

    open()                 configure the counters and the analog output, write 0 V
    per sample:
      wait_for_next_sample()   block until the sample instant -> SampleTick
      read_counts()            (arm_counts, pendulum_counts), X4 counts since open()
      write_voltage(v)         hold v [V] on the analog output until the next write
    close()                write 0 V, then release the hardware; runs on every exit path

Timing (`DaqConfig.timing`, rip_driver.sample_clock): 'hardware' (the default) lets the
card's sample clock pace the loop - the encoders are latched on its edges and the loop waits
for each edge (NI-DAQmx hardware-timed single point, rip_driver.nidaqmx_daq; the sim backend
emulates it); 'software' paces the loop on absolute instants of the host's monotonic clock
with on-demand reads. A backend that cannot time in hardware refuses to open with the reason
under 'hardware', and under 'auto' falls back to software timing and says why in
`timing_note`; `clock.timing` is the timing in force and `sample_rate` the rate the clock
runs at (the card's timebase may coerce it). Either way the voltage is written on demand
(at once), and late cycles are counted by the clock.

The amplifier enable line (`enable_line`, a digital output; '' = none) is low from open() to
`enable_amplifier(True)`, and low again after `enable_amplifier(False)` and at close(): the
driver raises it only while it is active.

Voltages are DAQ output volts before the amplifier (rip_model.motor). `write_voltage`
refuses values outside +-output_range (the channel's configured range): clamping is the
safety layer's job, a value outside the range here is a bug. After close() nothing is
written any more.
"""

from __future__ import annotations

import abc
import math
from dataclasses import dataclass

from rip_driver.errors import DaqIOError, DriverParameterError
from rip_driver.sample_clock import HardwareSampleClock, SampleClock, SampleTick

TIMINGS = ('hardware', 'auto', 'software')
# hardware_wait_mode: how the card's clock is waited on -> its nidaqmx.constants.WaitMode
WAIT_MODES = {'interrupt': 'WAIT_FOR_INTERRUPT', 'poll': 'POLL', 'yield': 'YIELD',
              'sleep': 'SLEEP'}


@dataclass(frozen=True)
class DaqConfig:
    """Channels and timing, common to every backend (device names are NI-DAQmx's)."""

    arm_counter: str = 'Dev1/ctr0'       # counter input of the arm encoder
    pendulum_counter: str = 'Dev1/ctr1'  # counter input of the pendulum encoder
    motor_output: str = 'Dev1/ao0'       # analog output to the motor amplifier
    arm_pulses_per_rev: int = 1000       # arm encoder pulses per revolution (X4: 4x counts)
    pendulum_pulses_per_rev: int = 1000  # pendulum encoder pulses per revolution
    output_range: float = 10.0           # analog output range +-                     [V]
    sample_rate: float = 100.0           # sample (and control) rate                  [Hz]
    timing: str = 'hardware'             # 'hardware' (the card's sample clock), 'auto' or
    #                                      'software' (module docstring)
    hardware_wait_mode: str = 'interrupt'  # how the card's clock is waited on (WAIT_MODES)
    enable_line: str = ''                # digital output enabling the amplifier; '' = none
    loopback_input: str = ''             # analog input wired to the motor output (rig check)

    def __post_init__(self) -> None:
        if self.timing not in TIMINGS:
            raise DriverParameterError(
                f"timing must be one of {', '.join(TIMINGS)}, got {self.timing!r}")
        if self.hardware_wait_mode not in WAIT_MODES:
            raise DriverParameterError(f"hardware_wait_mode must be one of "
                                       f"{', '.join(WAIT_MODES)}, got {self.hardware_wait_mode!r}")
        for name in ('arm_counter', 'pendulum_counter', 'motor_output'):
            if not getattr(self, name).strip():
                raise DriverParameterError(f'{name} must name a channel, e.g. Dev1/ctr0')
        for name in ('arm_pulses_per_rev', 'pendulum_pulses_per_rev'):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
                raise DriverParameterError(f'{name} must be a positive integer, got {value!r}')
        if not (math.isfinite(self.output_range) and self.output_range > 0.0):
            raise DriverParameterError(f'output_range must be > 0 V, got {self.output_range!r}')
        if not (math.isfinite(self.sample_rate) and self.sample_rate > 0.0):
            raise DriverParameterError(f'sample_rate must be > 0 Hz, got {self.sample_rate!r}')

    @property
    def sample_period(self) -> float:
        return 1.0 / self.sample_rate


class DaqBackend(abc.ABC):
    """Common life cycle; subclasses implement the hardware (or model) behind it."""

    def __init__(self, config: DaqConfig) -> None:
        self.config = config
        self.clock: SampleClock | HardwareSampleClock = SampleClock(config.sample_period)
        self.timing_note = ''  # why the timing in force is not the one asked for
        self.sample_rate = config.sample_rate  # the rate the clock runs at  [Hz]
        self.amplifier_enabled = False
        # with loopback_input (an AI wired to the motor output), the (first, newest) value
        # its reads gave after the latest edge [V] (hardware timing; rip_driver.rig_check)
        self.loopback_reads: tuple[float | None, float] | None = None
        self.last_voltage: float | None = None
        self._is_open = False

    def __enter__(self) -> 'DaqBackend':
        self.open()
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()

    @property
    def is_open(self) -> bool:
        return self._is_open

    def open(self) -> None:
        self._configure()
        self._is_open = True
        self.write_voltage(0.0)

    def wait_for_next_sample(self) -> SampleTick:
        return self.clock.wait()

    @abc.abstractmethod
    def read_counts(self) -> tuple[int, int]:
        """(arm, pendulum) counter readings, X4 counts since open()."""

    def write_voltage(self, volts: float) -> None:
        if not self._is_open:
            raise DaqIOError('the DAQ is closed: no voltage is written after close()')
        if not (math.isfinite(volts) and abs(volts) <= self.config.output_range):
            raise DaqIOError(f'voltage {volts!r} V is outside the output range '
                             f'+-{self.config.output_range} V')
        self._write(float(volts))
        self.last_voltage = float(volts)

    @property
    def left_safe(self) -> bool:
        """Tell whether it is closed, 0 V its last write (or none) and the enable line low."""
        return (not self._is_open and self.last_voltage in (None, 0.0)
                and not self.amplifier_enabled)

    def enable_amplifier(self, on: bool) -> None:
        """Raise (True) or lower the amplifier enable line, if there is one."""
        if not self._is_open:
            raise DaqIOError('the DAQ is closed: the enable line stays low after close()')
        self._write_enable(on)
        self.amplifier_enabled = bool(on)

    def close(self) -> None:
        """Lower the enable line, write 0 V, release; safe twice and after a failed open()."""
        if not self._is_open:
            return
        self._is_open = False
        try:
            try:
                self._write_enable(False)
                self.amplifier_enabled = False
            finally:
                self._write(0.0)
                self.last_voltage = 0.0
        finally:
            self._release()

    @abc.abstractmethod
    def describe_devices(self) -> list[str]:
        """One line per DAQ device this backend can see (for `rip rig check`)."""

    @abc.abstractmethod
    def _configure(self) -> None:
        """Create and start the channels; clean up after itself if it fails half-way."""

    @abc.abstractmethod
    def _write(self, volts: float) -> None:
        """Put `volts` on the analog output."""

    def _write_enable(self, on: bool) -> None:
        """Drive the amplifier enable line (backends without one: nothing to do)."""

    @abc.abstractmethod
    def _release(self) -> None:
        """Release the channels (after 0 V has been written)."""
