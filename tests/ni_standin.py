# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
A stand-in for the nidaqmx API and the NI-DAQmx C library on a PCI-6221, on virtual time.

A model of NI's documents, not of a measured card: what the documents state is modelled
as stated, what they leave open is a switch, so a test can run the driver both ways.

- Tasks (StandInTask) record every call in one log shared by all tasks; `read` and `write`
  go to the card when there is one, else `read` returns queued values.
- The card's clock (StandInCard) ticks on a virtual time base the test advances: edges at
  t_0 + k T, k >= 1, from the moment the clock task (the one with an AI channel) starts.
  Each HWTSP task latches one sample per edge: arm counter 10 ticks per edge, pendulum
  -5, the AI 0 V, or with `loopback` (an AI channel wired to the motor output) the last
  voltage written to ao0 before the edge.
- Reads (documented): a sample not yet read is returned at once; with none, a read waits for
  the next edge up to its timeout, and with timeout 0 fails with -200284 (samples not yet
  available). Unread samples beyond `fifo_depth` (4095, the M Series AI FIFO) overflow: the
  next wait or read fails with -200361 and the clock stops. With Report Missed Samples on, a
  read that finds more than one unread sample reports it: warning 209800 once late errors are
  converted to warnings, else error -209800.
- Reads (open): `semantics` 'newest' returns the newest sample and drops the rest; 'oldest'
  returns the oldest unread one. `read_reports_three_missed` makes a read that finds three or
  more unread samples fail with -201027 and keep only the newest for the next read.
- Wait For Next Sample Clock (documented): returns on the first edge after now; late when an
  edge passed since the previous wait returned, with warning 209802 once late errors are
  converted to warnings, else error -209802; three or more missed edges give error -201027
  either way. DAQmx's default of 100 warm-up iterations reports no lateness over a task's
  first 100 waits unless the task's warm-up iterations were set. `stalls` {wait number: ns}
  holds the host up after a wait returns (a late wake-up).
- Refusals: `fail_on` names a task call that raises NI-DAQmx error -200077 (configuration)
  or `refuse_start` -201025 at start, as DAQmx refuses a HWTSP task at start; the extended
  error text (DAQmxGetExtendedErrorInfo) is the last error's.
"""

import warnings

import nidaqmx
import nidaqmx.constants as c
import nidaqmx.errors

from rip_driver.daq import DaqConfig
from rip_driver.nidaqmx_daq import NidaqmxDaq

HWTSP = c.AcquisitionType.HW_TIMED_SINGLE_POINT
TIMEBASE_HZ = 80e6            # the M Series sample clock timebase
FIFO_DEPTH = 4095             # M Series AI FIFO, samples
DEFAULT_WARMUP = 100          # DAQmx's default real-time warm-up iterations
ARM_TICKS_PER_EDGE, PENDULUM_TICKS_PER_EDGE = 10, -5

# statuses
MISSED = -209802
MISSED_WARNING = 209802
THREE_OR_MORE = -201027
NOT_YET_AVAILABLE = -200284
FIFO_OVERFLOW = -200361
READ_LATE, READ_LATE_WARNING = -209800, 209800
REFUSED_CONFIG, REFUSED_START = -200077, -201025


class Channels:
    def __init__(self, task):
        self._task = task

    def _add(self, call, channel, **kwargs):
        self._task.channel = channel
        self._task.record(call, channel, **kwargs)

    def add_ci_ang_encoder_chan(self, counter, **kwargs):
        self._add('add_ci_ang_encoder_chan', counter, **kwargs)

    def add_ao_voltage_chan(self, physical_channel, **kwargs):
        self._add('add_ao_voltage_chan', physical_channel, **kwargs)

    def add_ai_voltage_chan(self, physical_channel, **kwargs):
        self._add('add_ai_voltage_chan', physical_channel, **kwargs)

    def add_do_chan(self, lines, **kwargs):
        self._add('add_do_chan', lines, **kwargs)


class Timing:
    def __init__(self, task):
        self._task = task
        self.samp_clk_rate = None

    def cfg_samp_clk_timing(self, rate, **kwargs):
        self._task.record('cfg_samp_clk_timing', rate, **kwargs)
        self._task.hwtsp = kwargs.get('sample_mode') == HWTSP
        self.samp_clk_rate = TIMEBASE_HZ / round(TIMEBASE_HZ / rate)


class StandInTask:
    """A task: records its calls; reads and writes go to the card if there is one."""

    def __init__(self, log, fail_on=None, card=None):
        self.log, self.fail_on, self.card = log, fail_on, card
        self.number = sum(1 for entry in log if entry[1] == 'created')
        self._handle = 1000 + self.number      # what nidaqmx.Task keeps the C handle in
        self.channel = ''
        self.hwtsp = False
        self.record('created')
        self.ci_channels = self.ao_channels = self.ai_channels = self.do_channels = Channels(self)
        self.timing = Timing(self)
        self.readings = []

    def record(self, call, *args, **kwargs):
        self.log.append((self.number, call, args, kwargs))
        if call == self.fail_on:
            if self.card:
                self.card.last_error = 'Device cannot be configured for input.'
            raise nidaqmx.errors.DaqError('Device cannot be configured for input.\nTask Name: x',
                                          REFUSED_CONFIG)

    def start(self):
        self.record('start')
        if self.card:
            self.card.started(self)

    def read(self, timeout=10.0):
        self.record('read', timeout=timeout)
        return self.card.read(self, timeout) if self.card else self.readings.pop(0)

    def write(self, value):
        self.record('write', value)
        if self.card:
            self.card.writes.append((self.card.now_ns, self.channel, value))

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
    """The card's clock, its HWTSP tasks and the C library's real-time functions (module doc)."""

    def __init__(self, period_ns, now_ns=5_000_000_000, semantics='newest',
                 read_reports_three_missed=False, refuse_start=False, loopback=''):
        assert semantics in ('newest', 'oldest')
        self.period_ns, self.now_ns = period_ns, now_ns
        self.semantics, self.read_reports_three_missed = semantics, read_reports_three_missed
        self.refuse_start, self.loopback = refuse_start, loopback
        self.t0_ns = None
        self.last_edge = 0             # the edge the latest wait returned on
        self.waits = 0
        self.stalls = {}               # wait number -> ns the host is held up after it
        self.writes = []               # (card time, channel, value) of every write
        self.fail_with = 0             # the status of the next wait (error injection)
        self.last_error = ''
        self.stopped = ''              # why the clock stopped
        self.properties = {}           # handle -> {property: value}
        self.read_pointer = {}         # task number -> the last edge read
        self.tasks = {}                # handle -> HWTSP task
        for name, key in (('DAQmxSetRealTimeConvLateErrorsToWarnings', 'late_as_warning'),
                          ('DAQmxSetRealTimeReportMissedSamp', 'report_missed'),
                          ('DAQmxSetRealTimeNumOfWarmupIters', 'warmup'),
                          ('DAQmxSetRealTimeWaitForNextSampClkWaitMode', 'wait_mode')):
            setattr(self, name, CFunction(self._setter(key)))
        self.DAQmxWaitForNextSampleClock = CFunction(self.wait_for_next_sample_clock)
        self.DAQmxGetExtendedErrorInfo = CFunction(self.extended_error_info)

    def _setter(self, key):
        def set_property(handle, value):
            self.properties.setdefault(handle, {})[key] = value
            return 0
        return set_property

    def prop(self, handle, key, default):
        return self.properties.get(handle, {}).get(key, default)

    def extended_error_info(self, buffer, size):
        buffer.value = self.last_error.encode()[:size - 1]
        return 0

    def started(self, task):
        if task.hwtsp:
            if self.refuse_start:
                self.last_error = 'Non-buffered hardware-timed operations are not supported.'
                raise nidaqmx.errors.DaqError(self.last_error + '\nTask Name: x', REFUSED_START)
            self.tasks[task._handle] = task
        if '/ai' in task.channel:
            self.t0_ns = self.now_ns       # the clock task starts the clock
        self.read_pointer[task.number] = 0

    def edge(self):
        return (self.now_ns - self.t0_ns) // self.period_ns if self.t0_ns is not None else 0

    def value(self, task, edge):
        if task.channel.endswith('ctr0'):
            return float(ARM_TICKS_PER_EDGE * edge)
        if task.channel.endswith('ctr1'):
            return float(PENDULUM_TICKS_PER_EDGE * edge)
        if self.loopback and task.channel == self.loopback:
            at = self.t0_ns + edge * self.period_ns
            held = [v for t, channel, v in self.writes if channel.endswith('ao0') and t < at]
            return held[-1] if held else 0.0
        return 0.0

    def _error(self, code, text, reader=nidaqmx.errors.DaqReadError):
        self.last_error = text
        return reader(text + '\nTask Name: x', code, 0)

    def _overflowed(self):
        for task in self.tasks.values():
            if self.edge() - self.read_pointer[task.number] > FIFO_DEPTH:
                self.stopped = f'task {task.number} overflowed its FIFO'
        return self.stopped

    def read(self, task, timeout):
        if not task.hwtsp:   # on demand: the count now, the voltage held now
            if self.loopback and task.channel == self.loopback:
                held = [v for _, channel, v in self.writes if channel.endswith('ao0')]
                return held[-1] if held else 0.0
            return self.value(task, self.edge())
        if self._overflowed():
            raise self._error(FIFO_OVERFLOW, 'Onboard device memory overflow.')
        pointer = self.read_pointer[task.number]
        unread = self.edge() - pointer
        if unread == 0:
            to_next_edge_ns = self.period_ns - (self.now_ns - self.t0_ns) % self.period_ns
            if timeout * 1e9 < to_next_edge_ns:
                raise self._error(NOT_YET_AVAILABLE, 'Some or all of the samples requested have '
                                                     'not yet been acquired.')
            self.now_ns = self.t0_ns + (self.edge() + 1) * self.period_ns
            unread = 1
        handle = task._handle
        if unread >= 3 and self.read_reports_three_missed:
            self.read_pointer[task.number] = self.edge() - 1
            raise self._error(THREE_OR_MORE, 'Wait For Next Sample Clock or Read detected 3 '
                                             'or more missed sample clocks.')
        if unread > 1 and self.prop(handle, 'report_missed', False):
            if not self.prop(handle, 'late_as_warning', False):
                raise self._error(READ_LATE, 'Read did not complete before the arrival of the '
                                             'next sample clock.')
            warnings.warn(nidaqmx.errors.DaqWarning('Read did not complete before the next '
                                                    'sample clock.', READ_LATE_WARNING))
        edge = self.edge() if self.semantics == 'newest' else pointer + 1
        self.read_pointer[task.number] = edge
        return self.value(task, edge)

    def wait_for_next_sample_clock(self, handle, timeout_s, is_late):
        if self.fail_with:                 # once
            status, self.fail_with = self.fail_with, 0
            self.last_error = 'Onboard device memory overflow.'
            return status
        if self._overflowed():
            self.last_error = 'Onboard device memory overflow.'
            return FIFO_OVERFLOW
        number, self.waits = self.waits, self.waits + 1
        missed = self.edge() - self.last_edge
        self.last_edge = self.edge() + 1
        self.now_ns = self.t0_ns + self.last_edge * self.period_ns + self.stalls.get(number, 0)
        in_warmup = number < self.prop(handle, 'warmup', DEFAULT_WARMUP)
        late = missed > 0 and not in_warmup
        is_late._obj.value = late
        if not late:
            return 0
        if missed >= 3:
            self.last_error = 'Wait For Next Sample Clock detected 3 or more missed sample clocks.'
            return THREE_OR_MORE
        return MISSED_WARNING if self.prop(handle, 'late_as_warning', False) else MISSED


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


def backend(log, config=DaqConfig(timing='software'), devices=(PCI_6221,), fail_on=None,
            card=None):
    """A NidaqmxDaq on stand-ins, and the list its tasks are appended to."""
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
