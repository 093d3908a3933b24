# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The nidaqmx backend against the stand-ins of nidaqmx and the C library (tests/ni_standin.py).

The constants and error classes are the real nidaqmx package's; without the NI-DAQmx driver
(as here) the real package raises DaqNotFoundError, which the last tests check. Hardware
timing runs against StandInCard, whose clock ticks on a virtual time base that the test
advances (the loop body's duration, the controller's answer): a model of what NI's documents
say HWTSP does, with what they leave open modelled both ways.
"""

import math
import re

import nidaqmx
import nidaqmx.constants as c
import nidaqmx.errors
import pytest
from ni_standin import (CFunction, Device, FIFO_DEPTH, HWTSP, PCI_6221, StandInCard,
                        StandInSystem, StandInTask, TIMEBASE_HZ, backend, calls)

from rip_core.velocity import VelocityEstimator
from rip_driver.backends import make_daq
from rip_driver.daq import DaqConfig
from rip_driver.driver_loop import DriverLoop
from rip_driver.encoders import EncoderChannel
from rip_driver.errors import DaqConfigurationError, DaqDriverMissingError, DaqIOError
from rip_driver.nidaqmx_daq import NidaqmxDaq, zero_output
from rip_driver.safety import SafetyLayer, SafetyLimits
from rip_driver.sample_clock import WARMUP_EDGES
from rip_model.motor import MotorParams, voltage_for_torque

SOFTWARE = DaqConfig(timing='software')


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


def hardware_backend(log, config=DaqConfig(sample_rate=RATE), card_options=None, **kwargs):
    card = StandInCard(round(1e9 / config.sample_rate), **(card_options or {}))
    daq, tasks = backend(log, config, card=card, **kwargs)
    return daq, tasks, card


def motor_writes(card):
    return [(t, v) for t, channel, v in card.writes if channel.endswith('ao0')]


@pytest.mark.parametrize('wait_mode, value', [('interrupt', c.WaitMode.WAIT_FOR_INTERRUPT),
                                              ('poll', c.WaitMode.POLL)])
def test_hardware_timed_single_point_on_the_ai_sample_clock(wait_mode, value):
    log = []
    daq, tasks, card = hardware_backend(
        log, DaqConfig(sample_rate=RATE, hardware_wait_mode=wait_mode))
    daq.open()
    output, clock, arm, pendulum = (t.number for t in tasks)
    assert calls(log, clock)[1:3] == [
        ('add_ai_voltage_chan', ('Dev1/ai0',), dict(min_val=-10.0, max_val=10.0)),
        ('cfg_samp_clk_timing', (RATE,), dict(sample_mode=HWTSP))]
    for task, counter in ((arm, 'Dev1/ctr0'), (pendulum, 'Dev1/ctr1')):
        assert [call for call, _, _ in calls(log, task)] == [
            'created', 'add_ci_ang_encoder_chan', 'cfg_samp_clk_timing', 'start']
        assert calls(log, task)[1][2]['pulses_per_rev'] == 1000
        assert calls(log, task)[2] == (
            'cfg_samp_clk_timing', (RATE,), dict(source='/Dev1/ai/SampleClock', sample_mode=HWTSP))
    starts = [number for number, call, _, _ in log if call == 'start']
    assert starts == [output, arm, pendulum, clock]     # counters armed before the clock runs
    # the real-time properties of every HWTSP task, none left at DAQmx's defaults
    expected = dict(late_as_warning=True, report_missed=True, warmup=0, wait_mode=value.value)
    assert card.properties == {t._handle: expected for t in tasks[1:]}
    assert (daq.clock.timing, daq.timing_note, daq.sample_rate) == ('hardware', '', RATE)
    daq.close()
    assert sorted(number for number, call, _, _ in log if call == 'close') == [0, 1, 2, 3]


def test_the_coerced_sample_rate_is_the_clocks():
    log = []
    daq, tasks, card = hardware_backend(log, DaqConfig(sample_rate=300.0))
    with daq:
        coerced = TIMEBASE_HZ / 266_667
        assert daq.sample_rate == coerced != 300.0
        assert daq.clock.period_ns == round(1.0 / coerced * 1e9)   # 3333337.5 ns
        for task in tasks[2:]:
            assert calls(log, task.number)[2][1] == (coerced,)


def run_loop(daq, card, cycles, overrun=None, slow_answer=(), latency_ns=1_000_000):
    """The driver loop against the card; a controller answers sample k with u_k = 0.01 (k + 1).

    Cycles in `overrun` {cycle: periods} take that many periods more (the loop body overran);
    in `slow_answer` the answer comes 1.2 periods after the sample. Returns
    [(result, u, card time of the answer)].
    """
    period = card.period_ns
    safety = SafetyLayer(SafetyLimits(watchdog_timeout=0.05), MOTOR)
    safety.enable()
    loop = DriverLoop(daq, EncoderChannel(), EncoderChannel(initial_angle=math.pi),
                      VelocityEstimator(period * 1e-9), safety, stamp_ns=lambda: card.now_ns,
                      monotonic_s=lambda: card.now_ns * 1e-9)
    answers = []
    for k in range(cycles):
        result = loop.cycle()
        card.now_ns += (latency_ns if k not in slow_answer else period * 6 // 5)
        u = 0.01 * (result.tick.index + 1)
        loop.command(u)
        answers.append((result, u, card.now_ns))
        card.now_ns += round((overrun or {}).get(k, 0.0) * period)
    return loop, answers


def edge_of(card, tick):
    """
    Card edge number of `tick`.

    The clock's first wait returns on the card's edge 1, sample 0 is the edge of its last
    warm-up wait.
    """
    return tick.index + 1 + WARMUP_EDGES


def assert_fresh_samples(card, answers, first_edge=1 + WARMUP_EDGES):
    """Each cycle's encoders are the ones latched on its own edge (sample 0's: `first_edge`)."""
    for result, _, _ in answers:
        edge = result.tick.index + first_edge
        assert result.tick.deadline_ns == card.t0_ns + edge * card.period_ns
        assert result.state[0] == pytest.approx(2 * math.pi * 10 * edge / 4000)
        assert result.state[1] == pytest.approx(math.pi - 2 * math.pi * 5 * edge / 4000)


def test_every_command_is_written_within_the_cycle_it_answers():
    daq, _, card = hardware_backend([])
    with daq:
        loop, answers = run_loop(daq, card, 50)
    assert daq.clock.late_cycles == 0 and loop.stale_commands == 0
    assert [r.tick.index for r, _, _ in answers] == list(range(50))
    assert_fresh_samples(card, answers)
    for result, u, answered in answers:
        edge = card.t0_ns + edge_of(card, result.tick) * PERIOD_NS
        fresh = voltage_for_torque(MOTOR, u, result.state[2])
        assert [t for t, v in motor_writes(card) if v == pytest.approx(fresh)
                and edge <= t < edge + PERIOD_NS] == [answered]


def test_late_cycles_are_counted_and_never_write_a_stale_command():
    daq, _, card = hardware_backend([])
    with daq:
        loop, answers = run_loop(daq, card, 40, overrun={9: 1.5, 19: 1.5, 20: 1.5},
                                 slow_answer={30})
        writes = motor_writes(card)            # not the 0 V of close()
    ticks = [r.tick for r, _, _ in answers]
    late = [t.index for t in ticks if t.late]
    # an overrun of 1.5 periods misses one edge; the slow answer makes the next cycle late too
    assert late == [11, 22, 24, 35] and all(t.missed == 1 for t in ticks if t.late)
    assert (daq.clock.late_cycles, daq.clock.missed_samples) == (4, 4)
    assert (loop.held_cycles, loop.stale_commands) == (4, 1)
    assert 'hardware timing: 40 cycles at 250 Hz, 4 late (4 held the output), 4 missed, ' \
           '1 stale commands not written, 0 written late' in loop.timing_summary()
    for result, u, answered in answers:
        edge = card.t0_ns + edge_of(card, result.tick) * PERIOD_NS
        in_cycle = [v for t, v in writes if edge <= t < edge + PERIOD_NS]
        fresh = voltage_for_torque(MOTOR, u, result.state[2])
        if answered >= edge + PERIOD_NS:          # the slow answer: after its cycle, not written
            assert fresh not in in_cycle and in_cycle[:-1] == in_cycle[1:]
        elif result.tick.late:                    # held: nothing but the fresh answer
            assert in_cycle == [pytest.approx(fresh)]
        else:                                     # refresh of the held command, then the answer
            assert in_cycle[-1] == pytest.approx(fresh) and len(in_cycle) == 2


@pytest.mark.parametrize('card_options', [
    dict(semantics='newest'), dict(semantics='oldest'),
    dict(semantics='oldest', read_reports_three_missed=True)])
def test_late_cycles_read_the_newest_sample_whatever_a_late_read_returns(card_options):
    """Overruns of 1.5 and 3.5 periods (-201027 from the wait): fresh samples either way."""
    daq, tasks, card = hardware_backend([], card_options=card_options)
    with daq:
        loop, answers = run_loop(daq, card, 40, overrun={9: 1.5, 19: 3.5, 29: 1.5})
        assert daq.is_open
    ticks = [r.tick for r, _, _ in answers]
    assert [(t.index, t.missed) for t in ticks if t.late] == [(11, 1), (24, 3), (35, 1)]
    assert_fresh_samples(card, answers)
    assert card.stopped == ''


def test_a_late_read_that_never_runs_dry_is_an_error_not_a_hang():
    daq, tasks, card = hardware_backend([])
    with daq:
        daq.wait_for_next_sample()
        tasks[2].read = lambda timeout: 10.0      # a timeout-0 read that always has a sample
        card.now_ns += PERIOD_NS * 3 // 2
        with pytest.raises(DaqIOError, match='the arm encoder: a late HWTSP read still gave '
                                             'samples after 4096 reads'):
            daq.wait_for_next_sample()


def test_the_clock_task_is_read_every_edge_so_its_fifo_never_fills():
    """1 kHz for longer than the AI FIFO's 4095 samples; then the model's overflow."""
    log = []
    daq, tasks, card = hardware_backend(log, DaqConfig(sample_rate=1000.0))
    with daq:
        loop, answers = run_loop(daq, card, FIFO_DEPTH + 500, latency_ns=200_000)
        clock_task = tasks[1]
        assert card.read_pointer[clock_task.number] == card.edge() == card.last_edge
        reads = [kw['timeout'] for number, call, _, kw in log
                 if call == 'read' and number == clock_task.number]
        assert len(reads) == card.last_edge and max(reads) <= 0.002
        # every read of every task has its timeout: two periods at most, never DAQmx's 10 s
        assert max(kw['timeout'] for _, call, _, kw in log if call == 'read') == 0.002
        card.read_pointer[clock_task.number] -= FIFO_DEPTH   # as if it had not been read
        with pytest.raises(DaqIOError, match='Onboard device memory overflow. .NI-DAQmx '
                                             'error -200361.'):
            daq.wait_for_next_sample()


@pytest.mark.parametrize('warmup_set', [True, False])
def test_an_edge_missed_in_warm_up_is_reported(warmup_set):
    """A wake-up 1.5 periods late in the clock's warm-up, with DAQmx's warm-up set to 0 or not."""
    daq, _, card = hardware_backend([])
    card.stalls = {1: PERIOD_NS * 3 // 2}
    if not warmup_set:       # a card that kept DAQmx's default of 100 warm-up iterations
        card.DAQmxSetRealTimeNumOfWarmupIters = CFunction(lambda handle, value: 0)
    with daq:
        loop, answers = run_loop(daq, card, 30)
    if warmup_set:           # sample 0 is the edge after the warm-up's, one edge missed
        assert_fresh_samples(card, answers, first_edge=2 + WARMUP_EDGES)
        assert loop.stale_commands == 0
    else:                    # the edge estimate a period early: every command judged stale
        assert loop.stale_commands == 30


def test_a_command_too_close_to_the_next_edge_is_stale():
    daq, _, card = hardware_backend([])
    with daq:       # answers 50 us before the next edge: inside the 150 us write guard
        loop, answers = run_loop(daq, card, 10, latency_ns=PERIOD_NS - 50_000)
        writes = motor_writes(card)
    assert (loop.stale_commands, daq.clock.late_cycles) == (10, 0)
    # only the cycles' own writes, each right on its edge
    assert [t for t, _ in writes[2:]] == [card.t0_ns + edge_of(card, r.tick) * PERIOD_NS
                                          for r, _, _ in answers]


USB_6009 = Device('Dev1', ['ctr0', 'ctr1'], ['ao0'], 'USB-6009',
                  modes=(c.AcquisitionType.FINITE, c.AcquisitionType.CONTINUOUS))
NO_HWTSP = ('hardware timing unavailable: Dev1 (USB-6009) has no hardware-timed single point '
            'for counter input')


def test_without_hardware_timed_single_point_hardware_timing_refuses_and_auto_falls_back():
    log = []
    daq, tasks, _ = hardware_backend(log, devices=(USB_6009,))
    with pytest.raises(DaqConfigurationError, match=re.escape(NO_HWTSP + ' (timing:=auto runs')):
        daq.open()
    assert sorted(number for number, call, _, _ in log if call == 'close') == [0]
    log = []
    daq, tasks, _ = hardware_backend(log, DaqConfig(sample_rate=RATE, timing='auto'),
                                     devices=(USB_6009,))
    daq.open()
    assert daq.clock.timing == 'software' and len(tasks) == 3
    assert daq.timing_note == NO_HWTSP + '; running with software timing'
    assert not [entry for entry in log if entry[1] == 'cfg_samp_clk_timing']
    daq.close()


@pytest.mark.parametrize('refusal, text', [
    (dict(fail_on='cfg_samp_clk_timing'), 'Device cannot be configured for input. '
                                          '.NI-DAQmx error -200077.'),
    (dict(card_options=dict(refuse_start=True)), 'Non-buffered hardware-timed operations are '
                                                 'not supported. .NI-DAQmx error -201025.')])
def test_a_refused_hardware_configuration_or_start_is_said(refusal, text):
    log = []
    daq, tasks, card = hardware_backend(log, **refusal)
    with pytest.raises(DaqConfigurationError, match='hardware timing unavailable: NI-DAQmx '
                                                    'error while configuring hardware timing: '
                                                    + text):
        daq.open()
    assert motor_writes(card)[-1][1] == 0.0
    assert {number for number, call, _, _ in log if call == 'close'} == {t.number for t in tasks}
    log = []
    daq, tasks, card = hardware_backend(log, DaqConfig(sample_rate=RATE, timing='auto'),
                                        **refusal)
    daq.open()
    assert daq.clock.timing == 'software' and text.split(' .')[0] in daq.timing_note
    closed = {number for number, call, _, _ in log if call == 'close'}
    assert closed == {t.number for t in tasks[1:-2]}   # what the hardware attempt created
    assert not any(t.hwtsp for t in tasks[-2:])        # the on-demand counters
    daq.close()


def test_a_failing_wait_is_an_io_error_with_nis_text_and_late_errors_count_as_late():
    daq, tasks, card = hardware_backend([])
    with daq:
        daq.wait_for_next_sample()
        card.now_ns += PERIOD_NS * 3 // 2
        card.fail_with = -209802                 # late as an error: still only late
        assert daq.wait_for_next_sample().late
        card.fail_with = -200279
        with pytest.raises(DaqIOError, match='waiting for the sample clock: Onboard device '
                                             'memory overflow. .NI-DAQmx error -200279.'):
            daq.wait_for_next_sample()


def test_the_enable_line_is_high_only_while_enabled_and_low_before_zero_volts():
    log = []
    daq, tasks, card = hardware_backend(log, DaqConfig(sample_rate=RATE,
                                                       enable_line='Dev1/port0/line0'))
    daq.open()
    enable = tasks[1].number
    assert calls(log, enable)[1] == ('add_do_chan', ('Dev1/port0/line0',), {})
    daq.enable_amplifier(True)
    daq.write_voltage(1.0)
    daq.close()
    assert [(channel[-5:], v) for _, channel, v in card.writes] == [
        ('1/ao0', 0.0), ('line0', False), ('1/ao0', 0.0), ('line0', True), ('1/ao0', 1.0),
        ('line0', False), ('1/ao0', 0.0)]


def test_zero_output_opens_the_output_alone_and_retries_while_it_is_reserved():
    log, made = [], []

    def task_factory():
        made.append(StandInTask(log, fail_on='add_ao_voltage_chan' if not made else None))
        return made[-1]
    with pytest.raises(DaqIOError, match='-200077'):   # not a reservation: at once
        zero_output(DaqConfig(), task_factory, sleep_s=lambda s: None)

    reserved = [nidaqmx.errors.DaqError('The specified resource is reserved.', -50103)] * 2
    log, made = [], []

    def busy_then_free():
        made.append(StandInTask(log))
        if reserved:
            raise reserved.pop()
        return made[-1]
    zero_output(DaqConfig(enable_line='Dev1/port0/line0'), busy_then_free,
                sleep_s=lambda s: None)
    assert [(call, args) for _, call, args, _ in log if call in ('write', 'add_do_chan')] == [
        ('write', (0.0,)), ('add_do_chan', ('Dev1/port0/line0',)), ('write', (False,))]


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

    def failing_read(timeout):
        raise nidaqmx.errors.DaqReadError('Onboard device memory overflow.\nmore', -200361, 0)
    tasks[1].read = failing_read
    with pytest.raises(DaqIOError, match='while reading the encoders: Onboard device memory '
                                         'overflow. .NI-DAQmx error -200361.'):
        daq.read_counts()
    daq.close()


def test_channel_names_are_matched_without_regard_to_case():
    daq, tasks = backend([], DaqConfig(arm_counter='dev1/CTR0', pendulum_counter='DEV1/ctr1',
                                       motor_output='Dev1/AO0', timing='software'))
    with daq:
        assert len(tasks) == 3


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
