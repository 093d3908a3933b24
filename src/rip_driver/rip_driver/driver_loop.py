"""The rig driver's loop without ROS: sample, convert, decide, write; and commands between.

Each cycle:

    tick    = daq.wait_for_next_sample()             sample instant t_k (software clock)
    counts  = daq.read_counts()                      both encoders, right after t_k
    q       = encoder angles                         [rad]; arm 0 and pendulum pi at start
    q'      = VelocityEstimator(q)                   [rad/s]; the plant sensor model's estimator
    output  = safety.output(now, q1, q1')            voltage, applied torque, fault
    daq.write_voltage(output.volts)                  held until the next write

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
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from typing import Callable

from rip_driver.daq import DaqBackend
from rip_driver.encoders import EncoderChannel
from rip_driver.safety import Output, SafetyLayer
from rip_driver.sample_clock import PeriodStatistics, SampleTick
from rip_sim.sensors import VelocityEstimator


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
        self._held_torque = 0.0  # applied torque of the output written last [N m]
        self._volts = (0.0, None, 0.0)  # (volts written last, when [s], integral since cycle [V s])
        self._period_start: float | None = None   # time of the last cycle's write [s]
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
            applied = self._held_torque
            start, held = self._period_start, self._volts[0]
            output = self._write(angles[0], velocities[0])
            _, end, integral = self._volts
            mean = integral / (end - start) if start is not None and end > start else held
            self._period_start, self._volts = end, (output.volts, end, 0.0)
        self.statistics.record(tick)
        return CycleResult(tick, stamp, self.last_state, applied, mean, output)

    def command(self, torque: float) -> str:
        """A torque_cmd [N m] arrived: register it and apply it now; '' or the fault it raises.

        Before the first sample there is no arm state yet: the first cycle applies it; after
        the DAQ was closed nothing is written.
        """
        fault = self.safety.command(torque, self._monotonic_s())
        with self._lock:
            if self.last_state is not None and self.daq.is_open:
                self._write(self.last_state[0], self.last_state[2])
        return fault

    def close(self) -> None:
        """Close the DAQ (0 V), never in the middle of a command's write."""
        with self._lock:
            self.daq.close()

    def _write(self, arm_angle: float, arm_velocity: float) -> Output:
        """Write the safety layer's output now; the voltage integral takes the one replaced."""
        now = self._monotonic_s()
        output = self.safety.output(now, arm_angle, arm_velocity)
        self.daq.write_voltage(output.volts)
        self._held_torque = output.torque
        volts, since, integral = self._volts
        self._volts = (output.volts, now, integral + (volts * (now - since) if since is not None else 0.0))
        return output

    def timing_summary(self) -> str:
        """One line: cycles, late cycles, missed samples and period error percentiles."""
        clock, stats = self.daq.clock, self.statistics
        p = stats.percentiles_ms()
        return (f'timing: {stats.cycles} cycles at {1e9 / clock.period_ns:g} Hz, '
                f'{clock.late_cycles} late, {clock.missed_samples} missed; period error '
                f'p50 {p["p50"]:.3f} ms, p99 {p["p99"]:.3f} ms, max {p["max"]:.3f} ms '
                f'(last {stats.samples} periods)')
