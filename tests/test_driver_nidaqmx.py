"""The nidaqmx backend against stand-ins for nidaqmx Task and System that record the calls.

The constants and error classes are the real nidaqmx package's; without the NI-DAQmx driver
(as here) the real package raises DaqNotFoundError, which the last tests check.
"""

import nidaqmx
import nidaqmx.constants as c
import nidaqmx.errors
import pytest

from rip_driver.daq import DaqConfig, make_daq
from rip_driver.errors import DaqConfigurationError, DaqDriverMissingError, DaqIOError
from rip_driver.nidaqmx_daq import NidaqmxDaq


class Channels:
    def __init__(self, task, kind):
        self._task, self._kind = task, kind

    def add_ci_ang_encoder_chan(self, counter, **kwargs):
        self._task.record('add_ci_ang_encoder_chan', counter, **kwargs)

    def add_ao_voltage_chan(self, physical_channel, **kwargs):
        self._task.record('add_ao_voltage_chan', physical_channel, **kwargs)


class StandInTask:
    """Records every call (in one log shared by all tasks); `read` returns queued values."""

    def __init__(self, log, fail_on=None):
        self.log, self.fail_on = log, fail_on
        self.number = sum(1 for entry in log if entry[1] == 'created')
        self.record('created')
        self.ci_channels = Channels(self, 'ci')
        self.ao_channels = Channels(self, 'ao')
        self.readings = []

    def record(self, call, *args, **kwargs):
        self.log.append((getattr(self, 'number', None), call, args, kwargs))
        if call == self.fail_on:
            raise nidaqmx.errors.DaqError('Device cannot be configured for input.\nTask Name: x',
                                          -200077)

    @property
    def timing(self):
        self.record('timing')   # a sample clock would be configured through it: must not be
        raise AssertionError('the backend is software-timed: no task.timing use expected')

    def start(self):
        self.record('start')

    def read(self):
        self.record('read')
        return self.readings.pop(0)

    def write(self, value):
        self.record('write', value)

    def close(self):
        self.record('close')


class PhysicalChannels:
    def __init__(self, names):
        self.channel_names = names


class Device:
    def __init__(self, name, counters, outputs, product_type='PCI-6221'):
        self.name, self.product_type = name, product_type
        self.ci_physical_chans = PhysicalChannels([f'{name}/{ch}' for ch in counters])
        self.ao_physical_chans = PhysicalChannels([f'{name}/{ch}' for ch in outputs])


class StandInSystem:
    def __init__(self, devices):
        self.devices = devices
        self.driver_version = nidaqmx.system.System.DriverVersion(23, 5, 0)


PCI_6221 = Device('Dev1', ['ctr0', 'ctr1'], ['ao0', 'ao1'])


def backend(log, config=DaqConfig(), devices=(PCI_6221,), fail_on=None):
    tasks = []

    def task_factory():
        tasks.append(StandInTask(log, fail_on))
        return tasks[-1]
    daq = NidaqmxDaq(config, task_factory=task_factory,
                     system_factory=lambda: StandInSystem(list(devices)))
    return daq, tasks


def calls(log, task_number):
    return [(call, args, kwargs) for number, call, args, kwargs in log if number == task_number]


def test_channel_configuration_and_software_timing():
    log = []
    config = DaqConfig(arm_counter='Dev1/ctr1', pendulum_counter='Dev1/ctr0',
                       motor_output='Dev1/ao1', pulses_per_rev=1000, output_range=5.0)
    daq, tasks = backend(log, config)
    daq.open()
    assert len(tasks) == 3
    output, arm, pendulum = (t.number for t in tasks)
    assert calls(log, output) == [
        ('created', (), {}),
        ('add_ao_voltage_chan', ('Dev1/ao1',),
         dict(min_val=-5.0, max_val=5.0, units=c.VoltageUnits.VOLTS)),
        ('start', (), {}),
        ('write', (0.0,), {}),          # the output is at 0 V before the counters exist
        ('write', (0.0,), {}),          # and again by open() once everything is configured
    ]
    for task, counter in ((arm, 'Dev1/ctr1'), (pendulum, 'Dev1/ctr0')):
        assert calls(log, task) == [
            ('created', (), {}),
            ('add_ci_ang_encoder_chan', (counter,),
             dict(decoding_type=c.EncoderType.X_4, zidx_enable=False, units=c.AngleUnits.TICKS,
                  pulses_per_rev=1000, initial_angle=0.0)),
            ('start', (), {}),
        ]
    assert not [entry for entry in log if entry[1] == 'timing']


def test_reads_ticks_writes_volts_and_closes_at_zero_volts():
    log = []
    daq, tasks = backend(log)
    daq.open()
    tasks[1].readings, tasks[2].readings = [12.0, -3.0], [-4000.0, 1.0]
    assert daq.read_counts() == (12, -4000)
    assert daq.read_counts() == (-3, 1)
    daq.write_voltage(2.5)
    daq.close()
    # output task 0, arm 1, pendulum 2: 0 V is written before any task is closed
    assert [(number, call, args) for number, call, args, _ in log][-5:] == [
        (0, 'write', (2.5,)), (0, 'write', (0.0,)), (1, 'close', ()), (2, 'close', ()),
        (0, 'close', ())]
    daq.close()                          # a second close does nothing
    assert sum(1 for entry in log if entry[1] == 'close') == 3


def test_failed_configuration_zeroes_the_output_and_closes_what_was_created():
    log = []
    daq, tasks = backend(log, fail_on='add_ci_ang_encoder_chan')
    with pytest.raises(DaqConfigurationError,
                       match='Device cannot be configured for input. .NI-DAQmx error -200077.'):
        daq.open()
    writes = [args for number, call, args, _ in log if call == 'write']
    assert writes[-1] == (0.0,)
    assert sorted(number for number, call, _, _ in log if call == 'close') == [0, 1]


def test_daq_error_while_running_is_an_io_error():
    log = []
    daq, tasks = backend(log)
    daq.open()

    def failing_read():
        raise nidaqmx.errors.DaqReadError('Onboard device memory overflow.\nmore', -200361, 0)
    tasks[1].read = failing_read
    with pytest.raises(DaqIOError, match='while reading the encoders: Onboard device memory '
                                         'overflow. .NI-DAQmx error -200361.'):
        daq.read_counts()
    daq.close()


@pytest.mark.parametrize('config, match', [
    (DaqConfig(arm_counter='Dev2/ctr0'),
     "arm encoder Dev2/ctr0: no device 'Dev2' .devices found: Dev1."),
    (DaqConfig(pendulum_counter='Dev1/ctr2'), r'pendulum encoder Dev1/ctr2 is not a counter '
                                              r'input of Dev1 \(PCI-6221: Dev1/ctr0, Dev1/ctr1\)'),
    (DaqConfig(motor_output='Dev1/ctr0'), 'motor output Dev1/ctr0 is not an analog output'),
])
def test_unknown_channels_are_named(config, match):
    log = []
    daq, tasks = backend(log, config)
    with pytest.raises(DaqConfigurationError, match=match):
        daq.open()
    assert not tasks


def test_describe_devices():
    daq, _ = backend([])
    assert daq.describe_devices() == [
        'NI-DAQmx 23.5.0',
        'Dev1: PCI-6221 (counter inputs Dev1/ctr0, Dev1/ctr1; analog outputs Dev1/ao0, Dev1/ao1)']


def test_missing_driver_from_the_real_package():
    # No injection: the real nidaqmx.Task / System, and no NI-DAQmx driver on this machine.
    daq = make_daq('nidaqmx', DaqConfig())
    for action in (daq.describe_devices, daq.open):
        with pytest.raises(DaqDriverMissingError, match='NI-DAQmx driver not found'):
            action()
    daq.close()                          # nothing was opened: nothing to do


def test_missing_driver_raised_by_a_task():
    def no_driver():
        raise nidaqmx.errors.DaqNotFoundError('Could not find an installation of NI-DAQmx.')
    daq = NidaqmxDaq(DaqConfig(), task_factory=no_driver,
                     system_factory=lambda: StandInSystem([PCI_6221]))
    with pytest.raises(DaqDriverMissingError, match='install NI-DAQmx from ni.com'):
        daq.open()
