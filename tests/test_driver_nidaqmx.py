# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The nidaqmx backend against stand-ins for nidaqmx Task and System that record the calls.

The constants and error classes are the real nidaqmx package's; without the NI-DAQmx driver
(as here) the real package raises DaqNotFoundError, which the last tests check. Hardware
timing runs against StandInCard: a stand-in of the NI-DAQmx C library's Wait For Next Sample
Clock on a card whose clock ticks on a virtual time base that the test advances (the loop
body's duration, the controller's answer), with the counters latching on its edges.
"""

import math

import nidaqmx
import nidaqmx.constants as c
import nidaqmx.errors
import pytest

from rip_core.velocity import VelocityEstimator
from rip_driver.backends import make_daq
from rip_driver.daq import DaqConfig
from rip_driver.driver_loop import DriverLoop
from rip_driver.encoders import EncoderChannel
from rip_driver.errors import DaqConfigurationError, DaqDriverMissingError, DaqIOError
from rip_driver.nidaqmx_daq import NidaqmxDaq
from rip_driver.safety import SafetyLayer, SafetyLimits
from rip_driver.sample_clock import WARMUP_EDGES
from rip_model.motor import MotorParams, voltage_for_torque

HWTSP = c.AcquisitionType.HW_TIMED_SINGLE_POINT
SOFTWARE = DaqConfig(timing='software')


class Channels:
    def __init__(self, task, kind):
        self._task, self._kind = task, kind

    def add_ci_ang_encoder_chan(self, counter, **kwargs):
        self._task.channel = counter
        self._task.record('add_ci_ang_encoder_chan', counter, **kwargs)

    def add_ao_voltage_chan(self, physical_channel, **kwargs):
        self._task.channel = physical_channel
        self._task.record('add_ao_voltage_chan', physical_channel, **kwargs)

    def add_ai_voltage_chan(self, physical_channel, **kwargs):
        self._task.channel = physical_channel
        self._task.record('add_ai_voltage_chan', physical_channel, **kwargs)


class Timing:
    def __init__(self, task):
        self._task = task

    def cfg_samp_clk_timing(self, rate, **kwargs):
        self._task.record('cfg_samp_clk_timing', rate, **kwargs)


class StandInTask:
    """Records every call (in one log shared by all tasks); `read` returns queued values.

    On a card, `read` returns what the card latched on its latest edge and `write` is
    logged with the card's time.
    """

    def __init__(self, log, fail_on=None, card=None):
        self.log, self.fail_on, self.card = log, fail_on, card
        self.number = sum(1 for entry in log if entry[1] == 'created')
        self._handle = 1000 + self.number      # what nidaqmx.Task keeps the C handle in
        self.record('created')
        self.ci_channels = Channels(self, 'ci')
        self.ao_channels = Channels(self, 'ao')
        self.ai_channels = Channels(self, 'ai')
        self.timing = Timing(self)
        self.readings = []

    def record(self, call, *args, **kwargs):
        self.log.append((getattr(self, 'number', None), call, args, kwargs))
        if call == self.fail_on:
            raise nidaqmx.errors.DaqError('Device cannot be configured for input.\nTask Name: x',
                                          -200077)

    def start(self):
        self.record('start')
        if self.card and '/ai' in self.channel:
            self.card.t0_ns = self.card.now_ns       # the clock task starts the clock

    def read(self):
        self.record('read')
        return self.card.latched(self) if self.card else self.readings.pop(0)

    def write(self, value):
        self.record('write', value)
        if self.card:
            self.card.writes.append((self.card.now_ns, value))

    def close(self):
        self.record('close')


class CFunction:
    """A function of the C library as ctypes gives it: callable, with settable argtypes."""

    def __init__(self, function):
        self.function, self.argtypes = function, None

    def __call__(self, *args):
        assert self.argtypes is not None and len(args) == len(self.argtypes)
        return self.function(*args)


class StandInCard:
    """The card's clock and the C library's Wait For Next Sample Clock, on virtual time.

    Edges at t_0 + k T from the moment the clock task (the one with an AI channel) starts;
    a wait returns on the first edge after now and is late when an edge passed since the
    previous wait returned, with the status NI-DAQmx gives: warning 209802 once Convert Late
    Errors To Warnings is set, else error -209802. Counter reads return 10 counts per edge
    (arm) and -5 (pendulum) at the latest edge.
    """

    def __init__(self, period_ns, now_ns=5_000_000_000):
        self.period_ns, self.now_ns = period_ns, now_ns
        self.t0_ns = None
        self.last_edge = -1
        self.late_as_warning = set()
        self.writes = []          # (card time, volts) of every AO write
        self.fail_with = 0        # a status for the next wait (error injection)
        self.DAQmxSetRealTimeConvLateErrorsToWarnings = CFunction(self.set_late_as_warning)
        self.DAQmxWaitForNextSampleClock = CFunction(self.wait_for_next_sample_clock)

    def edge(self):
        return (self.now_ns - self.t0_ns) // self.period_ns

    def latched(self, task):
        per_edge = 10 if task.channel == 'Dev1/ctr0' else -5
        return float(per_edge * self.edge())

    def set_late_as_warning(self, handle, value):
        self.late_as_warning.add(handle)
        return 0

    def wait_for_next_sample_clock(self, handle, timeout_s, is_late):
        if self.fail_with:
            return self.fail_with
        late = self.edge() > self.last_edge
        self.last_edge = self.edge() + 1
        self.now_ns = self.t0_ns + self.last_edge * self.period_ns
        is_late._obj.value = late
        if not late:
            return 0
        return 209802 if handle in self.late_as_warning else -209802


class PhysicalChannels:
    def __init__(self, names):
        self.channel_names = names


class Device:
    def __init__(self, name, counters, outputs, product_type='PCI-6221', inputs=('ai0', 'ai1'),
                 modes=(c.AcquisitionType.FINITE, c.AcquisitionType.CONTINUOUS, HWTSP)):
        self.name, self.product_type = name, product_type
        self.ci_physical_chans = PhysicalChannels([f'{name}/{ch}' for ch in counters])
        self.ao_physical_chans = PhysicalChannels([f'{name}/{ch}' for ch in outputs])
        self.ai_physical_chans = PhysicalChannels([f'{name}/{ch}' for ch in inputs])
        self.ci_samp_modes = self.ai_samp_modes = list(modes)


class StandInSystem:
    def __init__(self, devices):
        self.devices = devices
        self.driver_version = nidaqmx.system.System.DriverVersion(23, 5, 0)


PCI_6221 = Device('Dev1', ['ctr0', 'ctr1'], ['ao0', 'ao1'])


def backend(log, config=SOFTWARE, devices=(PCI_6221,), fail_on=None, card=None):
    tasks = []

    def task_factory():
        tasks.append(StandInTask(log, fail_on, card))
        return tasks[-1]
    clock = dict(library=card, now_ns=lambda: card.now_ns) if card else {}
    daq = NidaqmxDaq(config, task_factory=task_factory,
                     system_factory=lambda: StandInSystem(list(devices)), **clock)
    return daq, tasks


def calls(log, task_number):
    return [(call, args, kwargs) for number, call, args, kwargs in log if number == task_number]


def test_channel_configuration_and_software_timing():
    log = []
    config = DaqConfig(arm_counter='Dev1/ctr1', pendulum_counter='Dev1/ctr0',
                       motor_output='Dev1/ao1', arm_pulses_per_rev=240,
                       pendulum_pulses_per_rev=1000, output_range=5.0, timing='software')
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
    for task, counter, pulses in ((arm, 'Dev1/ctr1', 240), (pendulum, 'Dev1/ctr0', 1000)):
        assert calls(log, task) == [
            ('created', (), {}),
            ('add_ci_ang_encoder_chan', (counter,),
             dict(decoding_type=c.EncoderType.X_4, zidx_enable=False, units=c.AngleUnits.TICKS,
                  pulses_per_rev=pulses, initial_angle=0.0)),
            ('start', (), {}),
        ]
    assert not [entry for entry in log if entry[1] == 'cfg_samp_clk_timing']
    assert (daq.clock.timing, daq.timing_note) == ('software', '')


# --- hardware timing ----------------------------------------------------------------------

RATE = 250.0
PERIOD_NS = 4_000_000
MOTOR = MotorParams()


def hardware_backend(log, **kwargs):
    card = StandInCard(PERIOD_NS)
    daq, tasks = backend(log, DaqConfig(sample_rate=RATE), card=card, **kwargs)
    return daq, tasks, card


def test_hardware_timed_single_point_on_the_ai_sample_clock():
    log = []
    daq, tasks, card = hardware_backend(log)
    daq.open()
    output, clock, arm, pendulum = (t.number for t in tasks)
    assert calls(log, clock)[1:3] == [
        ('add_ai_voltage_chan', ('Dev1/ai0',), {}),
        ('cfg_samp_clk_timing', (RATE,), dict(sample_mode=HWTSP))]
    for task, counter in ((arm, 'Dev1/ctr0'), (pendulum, 'Dev1/ctr1')):
        assert [call for call, _, _ in calls(log, task)] == [
            'created', 'add_ci_ang_encoder_chan', 'cfg_samp_clk_timing', 'start']
        assert calls(log, task)[1][2]['pulses_per_rev'] == 1000
        assert calls(log, task)[2] == (
            'cfg_samp_clk_timing', (RATE,), dict(source='/Dev1/ai/SampleClock', sample_mode=HWTSP))
    starts = [number for number, call, _, _ in log if call == 'start']
    assert starts == [output, arm, pendulum, clock]     # counters armed before the clock runs
    assert card.late_as_warning == {tasks[2]._handle}   # the task the loop waits on
    assert (daq.clock.timing, daq.timing_note) == ('hardware', '')
    daq.close()
    assert sorted(number for number, call, _, _ in log if call == 'close') == [0, 1, 2, 3]


def run_loop(daq, card, cycles, overrun=(), slow_answer=(), latency_ns=1_000_000):
    """The driver loop against the card; a controller answers sample k with u_k = 0.01 (k + 1).

    Cycles in `overrun` take 1.5 periods (the loop body overran); in `slow_answer` the
    answer comes 1.2 periods after the sample. Returns [(tick, u, card time of the answer)].
    """
    safety = SafetyLayer(SafetyLimits(watchdog_timeout=0.05), MOTOR)
    safety.enable()
    loop = DriverLoop(daq, EncoderChannel(), EncoderChannel(initial_angle=math.pi),
                      VelocityEstimator(1.0 / RATE), safety, stamp_ns=lambda: card.now_ns,
                      monotonic_s=lambda: card.now_ns * 1e-9)
    answers = []
    for k in range(cycles):
        result = loop.cycle()
        card.now_ns += (latency_ns if k not in slow_answer else PERIOD_NS * 6 // 5)
        u = 0.01 * (result.tick.index + 1)
        loop.command(u)
        answers.append((result, u, card.now_ns))
        if k in overrun:
            card.now_ns += PERIOD_NS * 3 // 2
    return loop, answers


def first_edge(card, tick):
    """
    Card time of the edge of `tick`.

    The clock's first wait returns on the card's edge 1, sample 0 is the edge of its last
    warm-up wait.
    """
    return card.t0_ns + (tick.index + 1 + WARMUP_EDGES) * PERIOD_NS


def test_every_command_is_written_within_the_cycle_it_answers():
    daq, _, card = hardware_backend([])
    with daq:
        loop, answers = run_loop(daq, card, 50)
    assert daq.clock.late_cycles == 0 and loop.stale_commands == 0
    assert [r.tick.index for r, _, _ in answers] == list(range(50))
    for result, u, answered in answers:
        edge = first_edge(card, result.tick)
        # the tick at the edge (the host's estimate), the encoders as latched on it
        assert result.tick.deadline_ns == edge
        counts = 10 * (edge - card.t0_ns) // PERIOD_NS
        assert result.state[0] == pytest.approx(2 * math.pi * counts / 4000)
        fresh = voltage_for_torque(MOTOR, u, result.state[2])
        assert [t for t, v in card.writes if v == pytest.approx(fresh)
                and edge <= t < edge + PERIOD_NS] == [answered]


def test_late_cycles_are_counted_and_never_write_a_stale_command():
    daq, _, card = hardware_backend([])
    with daq:
        loop, answers = run_loop(daq, card, 40, overrun={9, 19, 20}, slow_answer={30})
        writes = list(card.writes)            # not the 0 V of close()
    ticks = [r.tick for r, _, _ in answers]
    late = [t.index for t in ticks if t.late]
    # an overrun of 1.5 periods misses one edge; the slow answer makes the next cycle late too
    assert late == [11, 22, 24, 35] and all(t.missed == 1 for t in ticks if t.late)
    assert (daq.clock.late_cycles, daq.clock.missed_samples) == (4, 4)
    assert (loop.held_cycles, loop.stale_commands) == (4, 1)
    assert 'hardware timing: 40 cycles at 250 Hz, 4 late (4 held the output), 4 missed, ' \
           '1 stale commands not written, 0 written late' in loop.timing_summary()
    for result, u, answered in answers:
        edge = first_edge(card, result.tick)
        in_cycle = [v for t, v in writes if edge <= t < edge + PERIOD_NS]
        fresh = voltage_for_torque(MOTOR, u, result.state[2])
        if answered >= edge + PERIOD_NS:          # the slow answer: after its cycle, not written
            assert fresh not in in_cycle and in_cycle[:-1] == in_cycle[1:]
        elif result.tick.late:                    # held: nothing but the fresh answer
            assert in_cycle == [pytest.approx(fresh)]
        else:                                     # refresh of the held command, then the answer
            assert in_cycle[-1] == pytest.approx(fresh) and len(in_cycle) == 2


def test_a_command_too_close_to_the_next_edge_is_stale():
    daq, _, card = hardware_backend([])
    with daq:       # answers 50 us before the next edge: inside the 100 us write guard
        loop, answers = run_loop(daq, card, 10, latency_ns=PERIOD_NS - 50_000)
        writes = list(card.writes)
    assert (loop.stale_commands, daq.clock.late_cycles) == (10, 0)
    # only the cycles' own writes, each right on its edge
    assert [t for t, _ in writes[2:]] == [first_edge(card, r.tick) for r, _, _ in answers]


def test_no_hardware_timed_single_point_falls_back_to_software_timing():
    usb = Device('Dev1', ['ctr0', 'ctr1'], ['ao0'], 'USB-6009',
                 modes=(c.AcquisitionType.FINITE, c.AcquisitionType.CONTINUOUS))
    log = []
    daq, tasks, _ = hardware_backend(log, devices=(usb,))
    daq.open()
    assert daq.clock.timing == 'software' and len(tasks) == 3
    assert daq.timing_note == ('hardware timing unavailable: Dev1 (USB-6009) has no '
                               'hardware-timed single point for counter input; running with '
                               'software timing')
    assert not [entry for entry in log if entry[1] == 'cfg_samp_clk_timing']
    daq.close()


def test_a_refused_hardware_configuration_falls_back_and_closes_its_tasks():
    log = []
    daq, tasks, _ = hardware_backend(log, fail_on='cfg_samp_clk_timing')
    daq.open()
    assert daq.clock.timing == 'software'
    assert daq.timing_note.startswith('hardware timing unavailable: NI-DAQmx error while '
                                      'configuring hardware timing: Device cannot be configured '
                                      'for input. (NI-DAQmx error -200077)')
    closed = {number for number, call, _, _ in log if call == 'close'}
    assert closed == {1}                      # the clock task; then on-demand counters 2, 3
    assert [call for call, _, _ in calls(log, 2)] == ['created', 'add_ci_ang_encoder_chan',
                                                       'start']
    daq.close()


def test_a_failing_wait_is_an_io_error_and_late_errors_count_as_late():
    daq, tasks, card = hardware_backend([])
    with daq:
        daq.wait_for_next_sample()
        card.late_as_warning.clear()          # late as an error (-209802): still only late
        card.now_ns += PERIOD_NS * 3
        assert daq.wait_for_next_sample().late
        card.fail_with = -200279
        with pytest.raises(DaqIOError, match='waiting for the sample clock: '
                                             'DAQmxWaitForNextSampleClock failed '
                                             '.NI-DAQmx error -200279.'):
            daq.wait_for_next_sample()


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
    daq = make_daq('nidaqmx', DaqConfig())    # hardware timing asked for: the driver first
    for action in (daq.describe_devices, daq.open):
        with pytest.raises(DaqDriverMissingError, match='NI-DAQmx driver not found'):
            action()
    daq.close()                          # nothing was opened: nothing to do


def test_missing_driver_raised_by_a_task():
    def no_driver():
        raise nidaqmx.errors.DaqNotFoundError('Could not find an installation of NI-DAQmx.')
    daq = NidaqmxDaq(SOFTWARE, task_factory=no_driver,
                     system_factory=lambda: StandInSystem([PCI_6221]))
    with pytest.raises(DaqDriverMissingError, match='install NI-DAQmx from ni.com'):
        daq.open()
