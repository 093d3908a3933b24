# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The `nidaqmx` backend: the rig's NI card (PCI-6221) through the `nidaqmx` package.

Channels (names are parameters; defaults are the card's first two counters and first AO):

    arm encoder       Dev1/ctr0   angular encoder, X4 decoding, units TICKS, initial 0
    pendulum encoder  Dev1/ctr1   angular encoder, X4 decoding, units TICKS, initial 0
    motor amplifier   Dev1/ao0    voltage output, range +-output_range V

Each counter is its own task (an M Series card holds one counter input channel per task).
The counters report raw X4 ticks and the conversion to radians, with the initial angles that
make the arm read 0 and the hanging pendulum pi, is the driver's own (rip_driver.encoders),
the same code the sim backend goes through. The Z index is not used: the angles are relative
to the pose at start-up.

Timing 'hardware' (the default): hardware-timed single point (HWTSP) on the card's clock.

    clock task        Dev1/ai0    analog input, HWTSP at sample_rate on the onboard clock:
                                  its timing engine makes /Dev1/ai/SampleClock
    both counters     HWTSP at sample_rate, sample clock source /Dev1/ai/SampleClock:
                                  both encoders are latched on the same edge
    motor output      on demand, as with software timing

Each cycle waits on the arm counter task with NI-DAQmx's Wait For Next Sample Clock, which
returns after the next edge and says whether an edge passed since the previous call (the
loop body overran: the cycle is late). After every wait - the warm-up waits and late cycles
included - the clock task and both counters are each read, so every task is read once per
edge it latched:

  - the clock task's samples are read and thrown away: non-buffered AI keeps its samples in
    the device's FIFO (4095 on M Series), and a FIFO that fills is an error that stops the
    clock - after 41 s at 100 Hz, 4 s at 1 kHz if the task were never read;
  - what a HWTSP read returns when edges passed unread (a late cycle) NI's documents leave
    open: the newest sample or the oldest unread one. After a late wait each task is read
    again with timeout 0 until NI-DAQmx says no sample is available (-200284), so the last
    value read is the newest sample either way (at most READ_BACKLOG_LIMIT reads);
  - every read has an explicit timeout (READ_TIMEOUT_PERIODS sample periods, 0 s while
    draining), and the reads happen in the wait, outside the loop's lock, so a torque
    command is never held up behind a read that waits.

The real-time properties are set on every task, not left at DAQmx's defaults: Convert Late
Errors To Warnings on (a late wait or read is a warning, counted as lateness), Report Missed
Samples on, warm-up iterations 0 (DAQmx's default of 100 reports no lateness over the first
100 edges: an edge missed at start would leave the host's edge estimate a period early and
commands judged stale for seconds), and the wait mode of `hardware_wait_mode` (interrupt,
the default and the most CPU-efficient; poll, yield or sleep). The statuses of a missed
sample clock (-209802, 209802 as a warning, -209803) and of three or more missed sample clocks
(-201027, an error even with late errors converted) are late cycles: the clock counts the
missed edges from the host's time (rip_driver.sample_clock.HardwareSampleClock). The rate
the card's timebase gives (`samp_clk_rate`, read back: 80 MHz / an integer divisor) is the
clock's period, and `sample_rate` says it.

Wait For Next Sample Clock and the real-time properties are functions of the NI-DAQmx C
library that nidaqmx-python (1.7, and its master as of 2026) does not wrap: its code
generator leaves out the real-time attributes. `RealTimeFunctions` calls them through ctypes
in the library nidaqmx has loaded (nidaqmx._lib.lib_importer), on each task's handle
(Task._handle), with NI's extended error text (DAQmxGetExtendedErrorInfo) in every error.
These are the backend's only uses of nidaqmx internals.

Why this clock and an on-demand output: the PCI-6221 has two counters, both taken by the
encoders, so no counter output is free to make a clock, and M Series counters have no
sample clock of their own: they take the AI or AO timing engine's. The AO's would mean a
hardware-timed output, which updates only on the next edge: the controller's answer to
sample k, about 1 ms after t_k, would act from t_{k+1}, a whole period of delay (4 ms at
250 Hz, 10 ms at 100 Hz) where the software-timed driver has about 1 ms and the rig
parameters have `delay_samples: 0`. So the AI engine clocks the counters and the output is
written the moment each command arrives, within the cycle it answers (rip_driver.driver_loop:
late cycles, stale commands).

Hardware timing is unavailable when the counters' device reports no HWTSP sample mode for
counter input or analog input (`ci_samp_modes`, `ai_samp_modes`), has no analog input, the
two counters are on different devices, or NI-DAQmx refuses the hardware-timed configuration
or its start (NI's message and error code are kept). With timing 'hardware' open() then
fails with the reason (DaqConfigurationError), so that a rig never runs on a clock it was
not meant to; timing 'auto' falls back to software timing and says why in `timing_note`
(the driver logs it).

So far this path has run against a stand-in of the nidaqmx API and of the C library that
models NI's documents (tests/ni_standin.py: FIFO, both read semantics, warm-up, the late
statuses, refusals), not against a PCI-6221: on the rig, `rip rig check` says which timing
the card gave and measures what the documents leave open.

Timing 'software': no sample clock is configured on any task; on-demand reads and writes,
paced by rip_driver.sample_clock.SampleClock on absolute instants of the host's clock.

The analog output of the card keeps its last value when a task is cleared, so close() always
writes 0 V first (rip_driver.daq.DaqBackend.close), and when the driver process dies without
close() the output guard writes it (rip_driver.output_guard, `zero_output` here).

Channel names are compared without regard to case, as NI-DAQmx does.

Without the NI-DAQmx driver the `nidaqmx` package still imports, but every task or device
query raises nidaqmx.errors.DaqNotFoundError; this backend turns that into
DaqDriverMissingError, and any other NI-DAQmx error into DaqConfigurationError (while opening)
or DaqIOError (while running), each with a one-line message.
"""

from __future__ import annotations

import contextlib
import ctypes
import time
import warnings
from typing import Callable

from rip_driver.daq import WAIT_MODES, DaqBackend, DaqConfig
from rip_driver.errors import DaqConfigurationError, DaqDriverMissingError, DaqIOError
from rip_driver.sample_clock import HardwareSampleClock

DRIVER_MISSING = ('NI-DAQmx driver not found: the nidaqmx Python package is installed, but the '
                  'NI-DAQmx driver it talks to is not '
                  '(install NI-DAQmx from ni.com on the rig PC)')
# Wait For Next Sample Clock gives up after this many periods without an edge (clock stopped).
WAIT_TIMEOUT_PERIODS = 10
# A read right after its edge finds the sample latched; this bounds a read that would wait.
READ_TIMEOUT_PERIODS = 2
# Reads of one task after a late wait, at most (the AI FIFO holds 4095 samples).
READ_BACKLOG_LIMIT = 4096


def import_nidaqmx():
    """Return the nidaqmx package with its submodules, or DaqDriverMissingError."""
    try:
        import nidaqmx
        import nidaqmx.constants
        import nidaqmx.error_codes
        import nidaqmx.errors
        import nidaqmx.system
    except ImportError:
        raise DaqDriverMissingError(
            'the nidaqmx Python package is not installed (pip install nidaqmx), and the '
            'NI-DAQmx driver from ni.com is needed as well') from None
    return nidaqmx


@contextlib.contextmanager
def translated_errors(nidaqmx, doing: str, error_type: type = DaqConfigurationError):
    """Re-raise NI-DAQmx errors as rip_driver errors with a one-line message."""
    try:
        yield
    except nidaqmx.errors.DaqNotFoundError:
        raise DaqDriverMissingError(DRIVER_MISSING) from None
    except nidaqmx.errors.Error as exc:
        first_line = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        code = getattr(exc, 'error_code', None)
        suffix = f' (NI-DAQmx error {code})' if code is not None else ''
        raise error_type(f'NI-DAQmx error while {doing}: {first_line}{suffix}') from None


class RealTimeFunctions:
    """
    NI-DAQmx's real-time functions through ctypes, on `library` (default: nidaqmx's).

    `configure(task, wait_mode)` sets a task's real-time properties (module docstring);
    `wait(task, timeout_s)` is Wait For Next Sample Clock: True when the cycle is late (an
    edge was missed), False on time, DaqIOError with NI's text for any other error.
    """

    def __init__(self, library=None) -> None:
        from nidaqmx._lib import c_bool32, lib_importer
        from nidaqmx.error_codes import DAQmxErrors, DAQmxWarnings

        self.late_statuses = frozenset((
            DAQmxErrors.WAIT_FOR_NEXT_SAMP_CLK_DETECTED_MISSED_SAMP_CLK,
            DAQmxErrors.WAIT_FOR_NEXT_SAMP_CLK_DETECTED_3_OR_MORE_SAMP_CLKS,
            DAQmxErrors.WAIT_FOR_NEXT_SAMPLE_CLOCK_OR_READ_DETECTED_3_OR_MORE_MISSED_SAMP_CLKS,
            DAQmxWarnings.WAIT_FOR_NEXT_SAMP_CLK_DETECTED_MISSED_SAMP_CLK))
        self._bool = c_bool32
        lib = library or lib_importer.windll
        handle = lib_importer.task_handle

        def function(name, *argtypes):
            f = getattr(lib, name)
            f.argtypes = list(argtypes)
            return f
        self._setters = (
            ('Convert Late Errors To Warnings',
             function('DAQmxSetRealTimeConvLateErrorsToWarnings', handle, c_bool32), True),
            ('Report Missed Samples',
             function('DAQmxSetRealTimeReportMissedSamp', handle, c_bool32), True),
            ('Number Of Warm-Up Iterations',
             function('DAQmxSetRealTimeNumOfWarmupIters', handle, ctypes.c_uint32), 0))
        self._set_wait_mode = function('DAQmxSetRealTimeWaitForNextSampClkWaitMode', handle,
                                       ctypes.c_int32)
        self._wait = function('DAQmxWaitForNextSampleClock', handle, ctypes.c_double,
                              ctypes.POINTER(c_bool32))
        self._error_info = function('DAQmxGetExtendedErrorInfo', ctypes.c_char_p,
                                    ctypes.c_uint32)

    def error(self, status: int, doing: str) -> str:
        """One line: `doing` failed, NI's extended error text, the status."""
        buffer = ctypes.create_string_buffer(2048)
        text = ''
        if self._error_info(buffer, len(buffer)) >= 0:
            text = buffer.value.decode(errors='replace').strip().splitlines()
            text = text[0] if text else ''
        text = text or 'no description'
        return f'NI-DAQmx error while {doing}: {text} (NI-DAQmx error {status})'

    def configure(self, task, wait_mode: int) -> None:
        """Set the real-time properties of `task`; DaqConfigurationError if one is refused."""
        for name, setter, value in self._setters:
            status = setter(task._handle, value)
            if status < 0:
                raise DaqConfigurationError(self.error(status, f'setting the real-time {name}'))
        status = self._set_wait_mode(task._handle, wait_mode)
        if status < 0:
            raise DaqConfigurationError(self.error(status, 'setting the real-time wait mode'))

    def wait(self, task, timeout_s: float) -> bool:
        is_late = self._bool(False)
        status = self._wait(task._handle, timeout_s, ctypes.byref(is_late))
        if status in self.late_statuses:
            return True
        if status < 0:
            raise DaqIOError(self.error(status, 'waiting for the sample clock'))
        return bool(is_late.value)


def zero_output(config: DaqConfig, task_factory: Callable | None = None,
                retry_s: float = 2.0, sleep_s: Callable[[float], None] = time.sleep) -> None:
    """
    Open the motor output on its own and write 0 V (the output guard, after the driver died).

    NI-DAQmx frees a dead process's tasks shortly after it exits: a channel still reserved
    (-200022, -50103) is tried again for up to `retry_s`. DaqIOError if 0 V cannot be written.
    """
    nidaqmx = import_nidaqmx()
    task_factory = task_factory or nidaqmx.Task
    reserved = (-200022, -50103)
    deadline = time.monotonic() + retry_s
    with translated_errors(nidaqmx, f'writing 0 V to {config.motor_output}', DaqIOError):
        while True:
            try:
                _write_zero(nidaqmx, task_factory, config)
                return
            except nidaqmx.errors.DaqError as exc:
                if exc.error_code not in reserved or time.monotonic() > deadline:
                    raise
            sleep_s(0.05)


def _write_zero(nidaqmx, task_factory: Callable, config: DaqConfig) -> None:
    """One attempt of zero_output: 0 V on the motor output, the enable line low."""
    task = task_factory()
    try:
        task.ao_channels.add_ao_voltage_chan(
            config.motor_output, min_val=-config.output_range, max_val=config.output_range,
            units=nidaqmx.constants.VoltageUnits.VOLTS)
        task.write(0.0)
        if config.enable_line:
            enable = task_factory()
            try:
                enable.do_channels.add_do_chan(config.enable_line)
                enable.write(False)
            finally:
                enable.close()
    finally:
        task.close()


def read_loopback(config: DaqConfig, task_factory: Callable | None = None) -> float:
    """One on-demand read of `config.loopback_input` [V], with no other task open."""
    nidaqmx = import_nidaqmx()
    task_factory = task_factory or nidaqmx.Task
    with translated_errors(nidaqmx, f'reading {config.loopback_input}', DaqIOError):
        task = task_factory()
        try:
            task.ai_channels.add_ai_voltage_chan(config.loopback_input,
                                                 min_val=-config.output_range,
                                                 max_val=config.output_range)
            return float(task.read(timeout=1.0))
        finally:
            task.close()


def device_name(channel: str) -> str:
    """'Dev1' of 'Dev1/ctr0' or '/Dev1/ctr0'."""
    return channel.lstrip('/').split('/')[0]


class NidaqmxDaq(DaqBackend):
    """
    Two counter-input tasks, one analog-output task (and the clock task) on a device.

    `task_factory` (default nidaqmx.Task) and `system_factory` (default
    nidaqmx.system.System.local) are injectable so tests can record the configuration calls
    on stand-ins, and so are `library`, the NI-DAQmx C library Wait For Next Sample Clock is
    called in (default: nidaqmx's), and `now_ns`, the host clock the card's edges are
    estimated on; the constants always come from the real nidaqmx package.
    """

    def __init__(self, config: DaqConfig, task_factory: Callable | None = None,
                 system_factory: Callable | None = None, library=None,
                 now_ns: Callable[[], int] = time.monotonic_ns) -> None:
        super().__init__(config)
        self._now_ns = now_ns    # the host's monotonic clock (the card clock's time base)
        self._task_factory = task_factory
        self._system_factory = system_factory
        self._library = library
        self._arm_task = self._pendulum_task = self._output_task = self._clock_task = None
        self._enable_task = None
        self._realtime: RealTimeFunctions | None = None
        self._latched = (0, 0)   # (arm, pendulum) ticks read after the latest edge
        self._module = None  # the nidaqmx package once open() imported it

    def _nidaqmx(self):
        nidaqmx = import_nidaqmx()
        return (nidaqmx, self._task_factory or nidaqmx.Task,
                self._system_factory or nidaqmx.system.System.local)

    def describe_devices(self) -> list[str]:
        nidaqmx, _, system_factory = self._nidaqmx()
        with translated_errors(nidaqmx, 'listing devices'):
            system = system_factory()
            v = system.driver_version
            lines = [f'NI-DAQmx {v.major_version}.{v.minor_version}.{v.update_version}']
            for device in system.devices:
                counters = ', '.join(device.ci_physical_chans.channel_names) or 'none'
                outputs = ', '.join(device.ao_physical_chans.channel_names) or 'none'
                lines.append(f'{device.name}: {device.product_type} (counter inputs '
                             f'{counters}; analog outputs {outputs})')
        if len(lines) == 1:
            lines.append('no NI-DAQmx device found (is the card installed and seen in NI MAX?)')
        return lines

    def _check_channels(self, nidaqmx, system_factory) -> dict:
        """
        Return the devices by name, once every channel is found on one.

        Else a one-line error.
        """
        c = self.config
        with translated_errors(nidaqmx, 'looking for the device'):
            devices = {device.name.lower(): device for device in system_factory().devices}
            for role, channel, kind in (
                    ('arm encoder', c.arm_counter, 'a counter input'),
                    ('pendulum encoder', c.pendulum_counter, 'a counter input'),
                    ('motor output', c.motor_output, 'an analog output')):
                name = device_name(channel)
                if name.lower() not in devices:
                    found = ', '.join(d.name for d in devices.values()) or 'none'
                    raise DaqConfigurationError(
                        f'{role} {channel}: no device {name!r} (devices found: {found})')
                device = devices[name.lower()]
                chans = (device.ci_physical_chans if kind == 'a counter input'
                         else device.ao_physical_chans).channel_names
                if channel.lstrip('/').lower() not in {ch.lower() for ch in chans}:
                    raise DaqConfigurationError(
                        f'{role} {channel} is not {kind} of {device.name} '
                        f'({device.product_type}: {", ".join(chans) or "none"})')
        return devices

    def _configure(self) -> None:
        nidaqmx, task_factory, system_factory = self._nidaqmx()
        self._module = nidaqmx
        devices = self._check_channels(nidaqmx, system_factory)
        c = self.config
        try:
            with translated_errors(nidaqmx, 'configuring the channels'):
                self._output_task = task_factory()
                self._output_task.ao_channels.add_ao_voltage_chan(
                    c.motor_output, min_val=-c.output_range, max_val=c.output_range,
                    units=nidaqmx.constants.VoltageUnits.VOLTS)
                self._output_task.start()
                self._output_task.write(0.0)
                if c.enable_line:
                    self._enable_task = task_factory()
                    self._enable_task.do_channels.add_do_chan(c.enable_line)
                    self._enable_task.start()
                    self._enable_task.write(False)
            if c.timing in ('hardware', 'auto'):
                reason = self._open_hardware_timed_counters(task_factory, devices)
                if reason and c.timing == 'hardware':
                    raise DaqConfigurationError(
                        f'hardware timing unavailable: {reason} (timing:=auto runs with '
                        'software timing where the card cannot, timing:=software always)')
                self.timing_note = (reason and f'hardware timing unavailable: {reason}; '
                                               'running with software timing')
            if self._arm_task is None:
                with translated_errors(nidaqmx, 'configuring the channels'):
                    self._arm_task = self._encoder_task(task_factory, c.arm_counter,
                                                        c.arm_pulses_per_rev)
                    self._pendulum_task = self._encoder_task(task_factory, c.pendulum_counter,
                                                             c.pendulum_pulses_per_rev)
                    self._arm_task.start()
                    self._pendulum_task.start()
        except BaseException:
            self._release_after_failed_open()
            raise

    def _hardware_timing_unavailable(self, devices: dict) -> str:
        """Why the counters' device cannot clock them in hardware; '' if it can."""
        c = self.config
        name = device_name(c.arm_counter)
        if device_name(c.pendulum_counter).lower() != name.lower():
            return (f'the encoder counters are on two devices ({c.arm_counter}, '
                    f'{c.pendulum_counter}): one sample clock cannot latch both')
        device = devices[name.lower()]
        hwtsp = self._module.constants.AcquisitionType.HW_TIMED_SINGLE_POINT
        if hwtsp not in device.ci_samp_modes:
            return (f'{device.name} ({device.product_type}) has no hardware-timed single point '
                    'for counter input')
        if not device.ai_physical_chans.channel_names or hwtsp not in device.ai_samp_modes:
            return (f'{device.name} ({device.product_type}) has no analog input with '
                    'hardware-timed single point whose sample clock could latch the counters')
        return ''

    def _open_hardware_timed_counters(self, task_factory, devices: dict) -> str:
        """
        Counters latched on the AI sample clock, the loop on its edges; '' or why not.

        On a refusal every task it created is closed again.
        """
        nidaqmx, c = self._module, self.config
        hwtsp = nidaqmx.constants.AcquisitionType.HW_TIMED_SINGLE_POINT
        wait_mode = getattr(nidaqmx.constants.WaitMode, WAIT_MODES[c.hardware_wait_mode])
        tasks = []
        try:
            with translated_errors(nidaqmx, 'configuring hardware timing'):
                reason = self._hardware_timing_unavailable(devices)
                if reason:
                    return reason
                device = devices[device_name(c.arm_counter).lower()]
                clock_task = task_factory()
                tasks.append(clock_task)
                clock_task.ai_channels.add_ai_voltage_chan(
                    c.loopback_input or device.ai_physical_chans.channel_names[0],
                    min_val=-c.output_range, max_val=c.output_range)
                clock_task.timing.cfg_samp_clk_timing(c.sample_rate, sample_mode=hwtsp)
                rate = float(clock_task.timing.samp_clk_rate)   # as the timebase gives it
                source = f'/{device.name}/ai/SampleClock'
                for counter, pulses in ((c.arm_counter, c.arm_pulses_per_rev),
                                        (c.pendulum_counter, c.pendulum_pulses_per_rev)):
                    tasks.append(self._encoder_task(task_factory, counter, pulses, source, rate))
                realtime = RealTimeFunctions(self._library)
                for task in tasks:
                    realtime.configure(task, wait_mode.value)
                for task in tasks[1:] + tasks[:1]:   # the counters wait for the clock's start
                    task.start()
        except BaseException as exc:    # close what was made; a refusal is a reason
            for task in tasks:
                with contextlib.suppress(Exception):
                    task.close()
            if not isinstance(exc, DaqConfigurationError):
                raise
            return str(exc)
        self._clock_task, self._arm_task, self._pendulum_task = tasks
        self._realtime, self.sample_rate = realtime, rate
        self._filter_late_read_warnings()
        self.clock = HardwareSampleClock(
            1.0 / rate, lambda: realtime.wait(self._arm_task, WAIT_TIMEOUT_PERIODS / rate),
            self._now_ns, after_edge=self._read_all)
        return ''

    def _filter_late_read_warnings(self) -> None:
        """Late HWTSP reads warn (209800, 209802): the clock counts lateness, so not shown."""
        warnings.filterwarnings('ignore', message=r'\s*Warning 2098\d\d occurred',
                                category=self._module.errors.DaqWarning)

    def _read_all(self, late: bool) -> None:
        """After each wait for an edge: read every task (module docstring)."""
        with translated_errors(self._module, 'reading the sample clock and the encoders',
                               DaqIOError):
            self.loopback_reads = self._read_newest(self._clock_task, late, 'the clock task')
            self._latched = (
                round(self._read_newest(self._arm_task, late, 'the arm encoder')[1]),
                round(self._read_newest(self._pendulum_task, late, 'the pendulum encoder')[1]))

    def _read_newest(self, task, late: bool, role: str) -> tuple[float | None, float]:
        """
        (first value read, newest sample) of a HWTSP task, whatever a late read returns.

        On time one read; late, reads with timeout 0 until none is available (at most
        READ_BACKLOG_LIMIT). A read that reports three or more missed edges (-201027) makes
        the cycle late; its first value is None. Late-read warnings (209800) are filtered at
        open: the clock counts lateness.
        """
        errors, codes = self._module.errors, self._module.error_codes.DAQmxErrors
        three_or_more = (codes.
                         WAIT_FOR_NEXT_SAMPLE_CLOCK_OR_READ_DETECTED_3_OR_MORE_MISSED_SAMP_CLKS)
        timeout = READ_TIMEOUT_PERIODS / self.sample_rate
        try:
            value = first = task.read(timeout=timeout)
        except errors.DaqError as exc:
            if exc.error_code != three_or_more:
                raise
            value = first = None
            late = True
        if not late:
            return first, value
        for _ in range(READ_BACKLOG_LIMIT):
            try:
                value = task.read(timeout=0.0)
            except errors.DaqError as exc:
                if exc.error_code != codes.SAMPLES_NOT_YET_AVAILABLE:
                    raise
                break
        else:
            raise DaqIOError(f'{role}: a late HWTSP read still gave samples after '
                             f'{READ_BACKLOG_LIMIT} reads with timeout 0 (run with '
                             'timing:=software and report this)')
        if value is None:    # the -201027 read took them all: the next edge's sample
            value = task.read(timeout=timeout)
        return first, value

    def _encoder_task(self, task_factory, counter: str, pulses_per_rev: int,
                      clock_source: str = '', rate: float = 0.0):
        """Return a counter task for `counter` (not started), on `clock_source` if one is given."""
        constants = self._module.constants
        task = task_factory()
        try:
            task.ci_channels.add_ci_ang_encoder_chan(
                counter, decoding_type=constants.EncoderType.X_4, zidx_enable=False,
                units=constants.AngleUnits.TICKS, pulses_per_rev=pulses_per_rev,
                initial_angle=0.0)
            if clock_source:
                task.timing.cfg_samp_clk_timing(
                    rate, source=clock_source,
                    sample_mode=constants.AcquisitionType.HW_TIMED_SINGLE_POINT)
        except BaseException:
            with contextlib.suppress(Exception):
                task.close()
            raise
        return task

    def read_counts(self) -> tuple[int, int]:
        if self._realtime is not None:   # read after the edge, in the wait
            return self._latched
        timeout = READ_TIMEOUT_PERIODS / self.sample_rate
        with translated_errors(self._module, 'reading the encoders', DaqIOError):
            return (round(self._arm_task.read(timeout=timeout)),
                    round(self._pendulum_task.read(timeout=timeout)))

    def _write(self, volts: float) -> None:
        with translated_errors(self._module, 'writing the motor voltage', DaqIOError):
            self._output_task.write(volts)

    def _write_enable(self, on: bool) -> None:
        if self._enable_task is not None:
            with translated_errors(self._module, 'writing the amplifier enable line',
                                   DaqIOError):
                self._enable_task.write(bool(on))

    def _release(self) -> None:
        tasks = [t for t in (self._arm_task, self._pendulum_task, self._clock_task,
                             self._enable_task, self._output_task) if t]
        self._arm_task = self._pendulum_task = self._clock_task = self._output_task = None
        self._enable_task, self._realtime = None, None
        failure = None
        for task in tasks:
            try:
                with translated_errors(self._module, 'closing a task', DaqIOError):
                    task.close()
            except DaqIOError as exc:
                failure = failure or exc
        if failure:
            raise failure

    def _release_after_failed_open(self) -> None:
        """Open failed half-way: leave the output at 0 V if it exists, close what was created."""
        for task, value in ((self._enable_task, False), (self._output_task, 0.0)):
            if task is not None:
                with contextlib.suppress(Exception):
                    task.write(value)
        with contextlib.suppress(Exception):
            self._release()
