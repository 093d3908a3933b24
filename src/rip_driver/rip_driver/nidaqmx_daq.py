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
                                  its timing engine makes /Dev1/ai/SampleClock; the
                                  channel is never read
    both counters     HWTSP at sample_rate, sample clock source /Dev1/ai/SampleClock:
                                  both encoders are latched on the same edge
    motor output      on demand, as with software timing

Each cycle waits on the arm counter task with NI-DAQmx's Wait For Next Sample Clock, which
returns after the next edge with isLate set when an edge passed since the previous call
(the loop body overran); then both counters are read, and return what they latched on that
edge. The sampling instants are the card's crystal's (no read jitter, no drift); the host's
wake-up jitter only shifts when the cycle runs within its period.

Why this clock and an on-demand output: the PCI-6221 has two counters, both taken by the
encoders, so no counter output is free to make a clock, and M Series counters have no
sample clock of their own: they take the AI or AO timing engine's. The AO's would mean a
hardware-timed output, which updates only on the next edge: the controller's answer to
sample k, about 1 ms after t_k, would act from t_{k+1}, a whole period of delay (4 ms at
250 Hz, 10 ms at 100 Hz) where the software-timed driver has about 1 ms and the rig
parameters have `delay_samples: 0`. So the AI engine clocks the counters and the output is
written the moment each command arrives, within the cycle it answers (rip_driver.driver_loop:
late cycles, stale commands).

Wait For Next Sample Clock is a function of the NI-DAQmx C library that nidaqmx-python (1.7,
and its master as of 2026) does not wrap: its code generator leaves it out with the real-time
attributes. `library_sample_clock_waiter` calls it through ctypes in the library nidaqmx has
loaded (nidaqmx._lib.lib_importer), on the task's handle (Task._handle), after setting the
task's real-time attribute Convert Late Errors To Warnings so that a late wait is a warning
(isLate) rather than an error; the missed-sample-clock statuses (-209802, -209803, 209802)
count as late, any other error is an NI-DAQmx error. These are the backend's only uses of
nidaqmx internals.

Hardware timing is unavailable - and the backend falls back to software timing, saying why
in `timing_note` (the driver logs it) - when the counters' device reports no HWTSP sample mode
for counter input or analog input (`ci_samp_modes`, `ai_samp_modes`), has no analog input,
the two counters are on different devices, or NI-DAQmx refuses the hardware-timed
configuration (its message and error code are in the note).

So far this path has run against stand-ins of the nidaqmx API and of the C library's clock
(tests/test_driver_nidaqmx.py, benchmarks/driver_timing.py), not on a PCI-6221: on the rig,
`rip rig check` says which timing the card gave and why not.

Timing 'software': no sample clock is configured on any task; on-demand reads and writes,
paced by rip_driver.sample_clock.SampleClock on absolute instants of the host's clock.

The analog output of the card keeps its last value when a task is cleared, so close() always
writes 0 V first (rip_driver.daq.DaqBackend.close).

Without the NI-DAQmx driver the `nidaqmx` package still imports, but every task or device
query raises nidaqmx.errors.DaqNotFoundError; this backend turns that into
DaqDriverMissingError, and any other NI-DAQmx error into DaqConfigurationError (while opening)
or DaqIOError (while running), each with a one-line message.
"""

from __future__ import annotations

import contextlib
import ctypes
import time
from typing import Callable

from rip_driver.daq import DaqBackend, DaqConfig
from rip_driver.errors import DaqConfigurationError, DaqDriverMissingError, DaqIOError
from rip_driver.sample_clock import HardwareSampleClock

DRIVER_MISSING = ('NI-DAQmx driver not found: the nidaqmx Python package is installed, but the '
                  'NI-DAQmx driver it talks to is not '
                  '(install NI-DAQmx from ni.com on the rig PC)')
# Wait For Next Sample Clock gives up after this many periods without an edge (clock stopped).
WAIT_TIMEOUT_PERIODS = 10


def import_nidaqmx():
    """Return the nidaqmx package with its submodules, or DaqDriverMissingError."""
    try:
        import nidaqmx
        import nidaqmx.constants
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


def library_sample_clock_waiter(task, timeout_s: float, library=None) -> Callable[[], bool]:
    """
    Return a function that waits for the next sample clock edge of `task` and returns isLate.

    NI-DAQmx's DAQmxWaitForNextSampleClock through ctypes (nidaqmx-python does not wrap it,
    see the module docstring) on `library`, the NI-DAQmx C library: by default the one
    nidaqmx has loaded, a stand-in in tests. Sets the task's Convert Late Errors To Warnings
    first. A missed-sample-clock status is a late wait; other errors raise DaqError.
    """
    import nidaqmx.errors
    from nidaqmx._lib import c_bool32, lib_importer
    from nidaqmx.error_codes import DAQmxErrors, DAQmxWarnings

    late_statuses = (DAQmxErrors.WAIT_FOR_NEXT_SAMP_CLK_DETECTED_MISSED_SAMP_CLK,
                     DAQmxErrors.WAIT_FOR_NEXT_SAMP_CLK_DETECTED_3_OR_MORE_SAMP_CLKS,
                     DAQmxWarnings.WAIT_FOR_NEXT_SAMP_CLK_DETECTED_MISSED_SAMP_CLK)
    library = library or lib_importer.windll
    set_late_warnings = library.DAQmxSetRealTimeConvLateErrorsToWarnings
    set_late_warnings.argtypes = [lib_importer.task_handle, c_bool32]
    wait = library.DAQmxWaitForNextSampleClock
    wait.argtypes = [lib_importer.task_handle, ctypes.c_double, ctypes.POINTER(c_bool32)]
    handle = task._handle

    def check(status: int, function: str) -> None:
        if status < 0:
            raise nidaqmx.errors.DaqError(f'{function} failed', status)

    check(set_late_warnings(handle, True), 'DAQmxSetRealTimeConvLateErrorsToWarnings')

    def wait_for_next_sample_clock() -> bool:
        is_late = c_bool32(False)
        status = wait(handle, timeout_s, ctypes.byref(is_late))
        if status in late_statuses:
            return True
        check(status, 'DAQmxWaitForNextSampleClock')
        return bool(is_late.value)
    return wait_for_next_sample_clock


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
        self._wait_for_edge: Callable[[], bool] | None = None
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
            devices = {device.name: device for device in system_factory().devices}
            for role, channel, kind in (
                    ('arm encoder', c.arm_counter, 'a counter input'),
                    ('pendulum encoder', c.pendulum_counter, 'a counter input'),
                    ('motor output', c.motor_output, 'an analog output')):
                name = device_name(channel)
                if name not in devices:
                    raise DaqConfigurationError(
                        f'{role} {channel}: no device {name!r} '
                        f'(devices found: {", ".join(devices) or "none"})')
                device = devices[name]
                chans = (device.ci_physical_chans if kind == 'a counter input'
                         else device.ao_physical_chans).channel_names
                if channel.lstrip('/') not in chans:
                    raise DaqConfigurationError(
                        f'{role} {channel} is not {kind} of {name} '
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
            if c.timing == 'hardware':
                reason = self._open_hardware_timed_counters(task_factory, devices)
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
        if device_name(c.pendulum_counter) != name:
            return (f'the encoder counters are on two devices ({c.arm_counter}, '
                    f'{c.pendulum_counter}): one sample clock cannot latch both')
        device = devices[name]
        hwtsp = self._module.constants.AcquisitionType.HW_TIMED_SINGLE_POINT
        if hwtsp not in device.ci_samp_modes:
            return (f'{name} ({device.product_type}) has no hardware-timed single point for '
                    'counter input')
        if not device.ai_physical_chans.channel_names or hwtsp not in device.ai_samp_modes:
            return (f'{name} ({device.product_type}) has no analog input with hardware-timed '
                    'single point whose sample clock could latch the counters')
        return ''

    def _open_hardware_timed_counters(self, task_factory, devices: dict) -> str:
        """
        Counters latched on the AI sample clock, the loop on its edges; '' or why not.

        On a refusal every task it created is closed again, for the software-timed counters.
        """
        nidaqmx, c = self._module, self.config
        hwtsp = nidaqmx.constants.AcquisitionType.HW_TIMED_SINGLE_POINT
        tasks = []
        try:
            with translated_errors(nidaqmx, 'configuring hardware timing'):
                reason = self._hardware_timing_unavailable(devices)
                if reason:
                    return reason
                device = devices[device_name(c.arm_counter)]
                clock_task = task_factory()
                tasks.append(clock_task)
                clock_task.ai_channels.add_ai_voltage_chan(
                    device.ai_physical_chans.channel_names[0])
                clock_task.timing.cfg_samp_clk_timing(c.sample_rate, sample_mode=hwtsp)
                source = f'/{device.name}/ai/SampleClock'
                for counter, pulses in ((c.arm_counter, c.arm_pulses_per_rev),
                                        (c.pendulum_counter, c.pendulum_pulses_per_rev)):
                    tasks.append(self._encoder_task(task_factory, counter, pulses, source))
                wait = library_sample_clock_waiter(
                    tasks[1], WAIT_TIMEOUT_PERIODS * c.sample_period, self._library)
                for task in tasks[1:] + tasks[:1]:   # the counters wait for the clock's start
                    task.start()
        except DaqConfigurationError as exc:
            for task in tasks:
                with contextlib.suppress(Exception):
                    task.close()
            return str(exc)
        self._clock_task, self._arm_task, self._pendulum_task = tasks
        self._wait_for_edge = wait
        self.clock = HardwareSampleClock(c.sample_period, self._wait_for_next_sample_clock,
                                         self._now_ns)
        return ''

    def _wait_for_next_sample_clock(self) -> bool:
        with translated_errors(self._module, 'waiting for the sample clock', DaqIOError):
            return self._wait_for_edge()

    def _encoder_task(self, task_factory, counter: str, pulses_per_rev: int,
                      clock_source: str = ''):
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
                    self.config.sample_rate, source=clock_source,
                    sample_mode=constants.AcquisitionType.HW_TIMED_SINGLE_POINT)
        except BaseException:
            with contextlib.suppress(Exception):
                task.close()
            raise
        return task

    def read_counts(self) -> tuple[int, int]:
        with translated_errors(self._module, 'reading the encoders', DaqIOError):
            return round(self._arm_task.read()), round(self._pendulum_task.read())

    def _write(self, volts: float) -> None:
        with translated_errors(self._module, 'writing the motor voltage', DaqIOError):
            self._output_task.write(volts)

    def _release(self) -> None:
        tasks = [t for t in (self._arm_task, self._pendulum_task, self._clock_task,
                             self._output_task) if t]
        self._arm_task = self._pendulum_task = self._clock_task = self._output_task = None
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
        if self._output_task is not None:
            with contextlib.suppress(Exception):
                self._output_task.write(0.0)
        with contextlib.suppress(Exception):
            self._release()
