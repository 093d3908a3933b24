"""The `nidaqmx` backend: the rig's NI card (PCI-6221) through the `nidaqmx` package.

Channels (names are parameters; defaults are the card's first two counters and first AO):

    arm encoder       Dev1/ctr0   angular encoder, X4 decoding, units TICKS, initial 0
    pendulum encoder  Dev1/ctr1   angular encoder, X4 decoding, units TICKS, initial 0
    motor amplifier   Dev1/ao0    voltage output, range +-output_range V

Each counter is its own task (an M Series card holds one counter input channel per task).
The counters report raw X4 ticks and the conversion to radians, with the initial angles that
make the arm read 0 and the hanging pendulum pi, is the driver's own (rip_driver.encoders),
the same code the sim backend goes through. The Z index is not used: the angles are relative
to the pose at start-up.

Timing: software loop with on-demand reads and writes (no sample clock is configured on any
task); rip_driver.sample_clock paces the loop on absolute instants and counts late cycles.
Hardware-timed single point was considered and not used: the nidaqmx 1.7 Task API exposes no
Wait For Next Sample Clock, the card's counters have no sample clock of their own (they would
have to borrow the AO or AI clock), and at the rig's 100 Hz a software loop keeps its period
error far below a millisecond (benchmarks/driver_timing.py).

The analog output of the card keeps its last value when a task is cleared, so close() always
writes 0 V first (rip_driver.daq.DaqBackend.close).

Without the NI-DAQmx driver the `nidaqmx` package still imports, but every task or device
query raises nidaqmx.errors.DaqNotFoundError; this backend turns that into
DaqDriverMissingError, and any other NI-DAQmx error into DaqConfigurationError (while opening)
or DaqIOError (while running), each with a one-line message.
"""

from __future__ import annotations

import contextlib
from typing import Callable

from rip_driver.daq import DaqBackend, DaqConfig
from rip_driver.errors import DaqConfigurationError, DaqDriverMissingError, DaqIOError

DRIVER_MISSING = ('NI-DAQmx driver not found: the nidaqmx Python package is installed, but the '
                  'NI-DAQmx driver it talks to is not (install NI-DAQmx from ni.com on the rig PC)')


def import_nidaqmx():
    """The nidaqmx package with its submodules, or DaqDriverMissingError."""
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


class NidaqmxDaq(DaqBackend):
    """Two counter-input tasks and one analog-output task on an NI-DAQmx device.

    `task_factory` (default nidaqmx.Task) and `system_factory` (default
    nidaqmx.system.System.local) are injectable so tests can record the configuration calls
    on stand-ins; the constants always come from the real nidaqmx package.
    """

    def __init__(self, config: DaqConfig, task_factory: Callable | None = None,
                 system_factory: Callable | None = None) -> None:
        super().__init__(config)
        self._task_factory = task_factory
        self._system_factory = system_factory
        self._arm_task = self._pendulum_task = self._output_task = None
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

    def _check_channels(self, nidaqmx, system_factory) -> None:
        c = self.config
        with translated_errors(nidaqmx, 'looking for the device'):
            devices = {device.name: device for device in system_factory().devices}
            for role, channel, kind in (('arm encoder', c.arm_counter, 'a counter input'),
                                        ('pendulum encoder', c.pendulum_counter, 'a counter input'),
                                        ('motor output', c.motor_output, 'an analog output')):
                device_name = channel.lstrip('/').split('/')[0]
                if device_name not in devices:
                    raise DaqConfigurationError(
                        f'{role} {channel}: no device {device_name!r} '
                        f'(devices found: {", ".join(devices) or "none"})')
                device = devices[device_name]
                chans = (device.ci_physical_chans if kind == 'a counter input'
                         else device.ao_physical_chans).channel_names
                if channel.lstrip('/') not in chans:
                    raise DaqConfigurationError(
                        f'{role} {channel} is not {kind} of {device_name} '
                        f'({device.product_type}: {", ".join(chans) or "none"})')

    def _configure(self) -> None:
        nidaqmx, task_factory, system_factory = self._nidaqmx()
        self._module = nidaqmx
        self._check_channels(nidaqmx, system_factory)
        constants = nidaqmx.constants
        c = self.config
        try:
            with translated_errors(nidaqmx, 'configuring the channels'):
                self._output_task = task_factory()
                self._output_task.ao_channels.add_ao_voltage_chan(
                    c.motor_output, min_val=-c.output_range, max_val=c.output_range,
                    units=constants.VoltageUnits.VOLTS)
                self._output_task.start()
                self._output_task.write(0.0)
                self._arm_task = self._encoder_task(task_factory, constants, c.arm_counter)
                self._pendulum_task = self._encoder_task(task_factory, constants,
                                                         c.pendulum_counter)
        except BaseException:
            self._release_after_failed_open()
            raise

    def _encoder_task(self, task_factory, constants, counter: str):
        task = task_factory()
        try:
            task.ci_channels.add_ci_ang_encoder_chan(
                counter, decoding_type=constants.EncoderType.X_4, zidx_enable=False,
                units=constants.AngleUnits.TICKS, pulses_per_rev=self.config.pulses_per_rev,
                initial_angle=0.0)
            task.start()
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
        tasks = [t for t in (self._arm_task, self._pendulum_task, self._output_task) if t]
        self._arm_task = self._pendulum_task = self._output_task = None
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
