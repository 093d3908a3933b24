# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The rig driver's loop without ROS: sample, convert, decide, write; and commands between.

Each cycle:

    tick    = daq.wait_for_next_sample()             sample instant t_k (the daq's clock)
    counts  = daq.read_counts()                      both encoders: latched at t_k by the
                                                     card (timing hardware), or read right
                                                     after t_k (timing software)
    q       = encoder angles                         [rad]; arm 0 and pendulum pi at start
    q'      = VelocityEstimator(q)                   [rad/s]; the plant sensor model's estimator
    output  = safety.output(now, q1, q1')            voltage, applied torque, fault
    daq.write_voltage(output.volts)                  held until the next write (not in
                                                     a late cycle, see below)

and every torque_cmd is applied the moment it arrives (`command`), through the same safety
layer with the latest q1, q1': the controller answers sample k about a millisecond later,
and waiting for t_{k+1} would add a whole sample period of delay to the loop (10 ms at
100 Hz, enough to lose the balance). The cycle's own write keeps the back-EMF compensation
up to date with q1' and enforces the watchdog at every sample.

The sample at t_k reports as applied torque the one written last before t_k, i.e. the one
held over (most of) the period that ended at t_k - the convention of the simulated plant
node: the state at t_k is what that torque did. It also reports the mean DAQ output voltage
over that period (from the previous cycle's write to this one's, each voltage weighted by how
long it was held): the period begins with the cycle's own write, and the command's write
follows only when the controller answers, so the last voltage alone would be early by that
latency - which, for an identification of the motor (rip_ident.motor), reads as a phase lag.
A late cycle that holds the output ends its period at the cycle, without a write.

Cycle k lasts from t_k to t_{k+1}. torque_cmd carries no stamp, so a command answers the
latest sample published when it arrives; it is written if it arrives within that sample's
cycle, i.e. before t_{k+1} on the daq's clock (for the card's clock, the host's estimate of
its edge, rip_driver.sample_clock.HardwareSampleClock) less WRITE_GUARD_NS: the estimate
lags the edge by the smallest wake-up latency (tens of microseconds) and the write takes
tens of microseconds more. In time, the controller's answer to sample k acts from about 1 ms
after t_k until its answer to k+1: the `delay_samples: 0` the rig parameters assume. Only a
preemption of the driver between the check and the write can still put a write past the
edge; the time is checked again after the write, and a write that ended after the
(estimated) edge is counted in `late_writes`. (A hardware-timed output would rule this out,
at the price of a period of delay: rip_driver.nidaqmx_daq. benchmarks/driver_timing.py
counts such writes against the card's own edges.)

Late cycles: a cycle is late when the loop came back after a sample instant had passed (the
previous cycle overran: a stall of the process, the GIL, the scheduler); the clock counts
them, and the instants without a cycle as missed. The sample of a late cycle is fresh, but
the command held is the controller's answer to a sample at least two periods old, and its
answer to this one comes about a millisecond later. A late cycle never writes a stale
command: the cycle's own write (the latest command with the back-EMF of the new speed) is
skipped, and the output holds the voltage already on it until the fresh answer is written.
Holding rather than writing 0 V, because:
  - holding changes nothing the plant sees: it already had that voltage over the overrun;
    the controller's torque changes little over a few periods, while 0 V for that
    millisecond is a step of the whole command - a torque pulse on a balanced pendulum, an
    effort of 0 reported where the controller sent u (its adaptation would stop for it);
  - the hold is bounded: the safety layer still decides every late cycle, and its 0 V
    (watchdog, arm soft limit, a non-finite command) is written - zero is never stale - so a
    stall longer than watchdog_timeout ends at 0 V exactly as in an on-time cycle.
A command that arrives after the cycle it answers has ended, or within WRITE_GUARD_NS of its
end (the next sample is not out yet: the loop is, or is about to be, late) is stale:
registered with the safety layer (it feeds the watchdog and becomes the latest command) but
not written, and counted in `stale_commands`. The next
on-time cycle's own write then applies it as the held command, as it does any command.
The counts are reported by `timing_summary` and the node's driver/timing status.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from typing import Callable

from rip_core.velocity import VelocityEstimator
from rip_driver.daq import DaqBackend
from rip_driver.encoders import EncoderChannel
from rip_driver.safety import Output, SafetyLayer
from rip_driver.sample_clock import PeriodStatistics, SampleTick

WRITE_GUARD_NS = 150_000  # a command is stale this close to the end of its cycle [ns]


@dataclass(frozen=True)
class CycleResult:
    tick: SampleTick
    stamp_ns: int                                # when the encoders were read (stamp clock)
    state: tuple[float, float, float, float]     # (q1, q2, q1', q2')  [rad, rad/s]
    applied_torque: float                        # held over the period that ended now [N m]
    mean_volts: float                            # DAQ output averaged over that period [V]
    output: Output                               # written now, held until the next sample


class DriverLoop:
    """Runs cycles on an opened DaqBackend; the node publishes what each cycle returns."""

    def __init__(self, daq: DaqBackend, arm: EncoderChannel, pendulum: EncoderChannel,
                 estimator: VelocityEstimator, safety: SafetyLayer,
                 stamp_ns: Callable[[], int] = time.time_ns,
                 monotonic_s: Callable[[], float] = time.monotonic) -> None:
        self.daq = daq
        self.arm = arm
        self.pendulum = pendulum
        self.estimator = estimator
        self.safety = safety
        self.statistics = PeriodStatistics(daq.clock.period_ns)
        self.last_state: tuple[float, float, float, float] | None = None
        self.held_cycles = 0     # late cycles that held the output instead of writing
        self.stale_commands = 0  # commands that arrived after their cycle: not written
        self.late_writes = 0     # commands whose write ended after their cycle (preempted)
        self._tick: SampleTick | None = None  # the cycle of the latest sample
        self._written = Output(0.0, 0.0, '')  # the output written last (open() wrote 0 V)
        # (volts written last, when [s], integral since the cycle began [V s])
        self._volts = (0.0, None, 0.0)
        self._period_start: float | None = None   # when the last cycle's period ended [s]
        self._stamp_ns = stamp_ns
        self._monotonic_s = monotonic_s
        self._lock = threading.Lock()  # one writer at a time: the cycle or a command

    def cycle(self) -> CycleResult:
        tick = self.daq.wait_for_next_sample()
        with self._lock:
            arm_counts, pendulum_counts = self.daq.read_counts()
            stamp = self._stamp_ns()
            angles = (self.arm.angle(arm_counts), self.pendulum.angle(pendulum_counts))
            velocities = self.estimator.update(angles)
            self.last_state = (angles[0], angles[1], velocities[0], velocities[1])
            self._tick = tick
            applied = self._written.torque
            now = self._monotonic_s()
            output = self.safety.output(now, angles[0], velocities[0])
            if tick.late and output.volts != 0.0:
                self.held_cycles += 1
                output = self._written
            else:
                self._apply(output, now)
            mean = self._end_period(now)
        self.statistics.record(tick)
        return CycleResult(tick, stamp, self.last_state, applied, mean, output)

    def command(self, torque: float) -> str:
        """
        Take a torque_cmd [N m]: register it and apply it now; '' or the fault it raises.

        Before the first sample there is no arm state yet: the first cycle applies it; after
        the DAQ was closed nothing is written; after the end of the cycle it answers it is
        stale and not written (module docstring).
        """
        fault = self.safety.command(torque, self._monotonic_s())
        with self._lock:
            if self._tick is None or not self.daq.is_open:
                return fault
            now = self._monotonic_s()
            output = self.safety.output(now, self.last_state[0], self.last_state[2])
            if self.daq.clock.cycle_over(self._tick, WRITE_GUARD_NS):   # just before the write
                self.stale_commands += 1
                return fault
            self._apply(output, now)
            if self.daq.clock.cycle_over(self._tick):
                self.late_writes += 1
        return fault

    def enable_amplifier(self, on: bool) -> None:
        """Raise or lower the DAQ's amplifier enable line, never in the middle of a close."""
        with self._lock:
            self.daq.enable_amplifier(on)

    def close(self) -> None:
        """Close the DAQ (0 V), never in the middle of a command's write."""
        with self._lock:
            self.daq.close()

    def _apply(self, output: Output, now: float) -> None:
        """Write `output` at `now` [s]; the voltage integral takes the one it replaces."""
        self.daq.write_voltage(output.volts)
        self._written = output
        volts, since, integral = self._volts
        if since is not None:
            integral += volts * (now - since)
        self._volts = (output.volts, now, integral)

    def _end_period(self, now: float) -> float:
        """Close the period at `now` [s]: its mean output voltage [V]."""
        volts, since, integral = self._volts
        if since is not None:
            integral += volts * (now - since)
        start = self._period_start
        mean = integral / (now - start) if start is not None and now > start else volts
        self._period_start, self._volts = now, (volts, now, 0.0)
        return mean

    def timing_counts(self) -> str:
        """Return timing, cycles, late cycles, missed samples, stale commands, late writes."""
        clock = self.daq.clock
        return (f'{clock.timing} timing: {self.statistics.cycles} cycles at '
                f'{1e9 / clock.period_ns:g} Hz, {clock.late_cycles} late ({self.held_cycles} '
                f'held the output), {clock.missed_samples} missed, {self.stale_commands} stale '
                f'commands not written, {self.late_writes} written late')

    def timing_summary(self) -> str:
        """One line: timing_counts() and the period error percentiles (wake-up to wake-up)."""
        stats = self.statistics
        p = stats.percentiles_ms()
        return (f'timing: {self.timing_counts()}; period error p50 {p["p50"]:.3f} ms, '
                f'p99 {p["p99"]:.3f} ms, max {p["max"]:.3f} ms (last {stats.samples} periods)')
