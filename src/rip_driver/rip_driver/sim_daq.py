# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The `sim` backend: the plant model behind the DAQ interface, paced in real time.

What the card would see on a correctly wired rig: the counters report the simulated joint
angles as X4 counts since open() (rip_model.encoder.angle_to_counts: quantized like the real
encoders), and the voltage written is turned into arm torque by the motor model
(rip_model.motor.torque_for_voltage, back-EMF from the true arm speed) and held until the
next write.

Plant time runs with the sample clock: sample instant k is plant time k T. With timing
'hardware' the clock is the card's (rip_driver.sample_clock.HardwareSampleClock) on an
emulated card (EmulatedCardClock: edges at t_0 + k T of the monotonic clock, NI-DAQmx's
Wait For Next Sample Clock semantics), so `rip launch rig --backend sim` runs the loop the
rig runs; the encoders are latched on the card's edge, plant time (edge - edge of sample 0)
T, whatever the host's count of the edges says; with 'software' it is the software
SampleClock, plant time (index) T. A voltage takes
effect at the moment it is written - the driver writes once per sample and again whenever a
torque_cmd arrives between samples - so the plant is first integrated up to that moment
with the voltage held before. Integration is rip_model.integrate.plant_rk4_step in equal
steps of at most `max_step` (shorter where the dry friction needs it,
rip_model.effects.friction_step_limit), the motor torque re-evaluated at each step. The
rig's effects (`effects`: dry friction, dead-zone, cable) act on the true plant, and the
pendulum counter reads `pendulum_zero_offset` off, as an encoder zeroed a little away from
hanging does. A late cycle advances the
plant by all the time that passed, as real time would. Like the NI driver, the backend is
thread-safe: writes may come from another thread than the sample loop.

For tests in other processes, `voltage_log` names a file the backend rewrites in place
with every voltage written (one line, `repr` of the float padded to a fixed width, so a
reader never sees a half-written value): the card's output register, which outlives the
driver. After the driver exits it holds the last voltage the "card" was left at, and the
output guard (rip_driver.output_guard) zeroes it when the driver dies (rip_driver.voltage_log).

Test-only fault injection: `raise_in_next_cycle()` makes the next read_counts() raise
SimulatedDaqFault, to exercise the driver's exit path on an exception inside the cycle.
"""

from __future__ import annotations

import math
import os
import threading
from dataclasses import dataclass, field

from rip_driver.daq import DaqBackend, DaqConfig
from rip_driver.encoders import X4_COUNTS_PER_PULSE
from rip_driver.errors import DriverParameterError, SimulatedDaqFault
from rip_driver.sample_clock import EmulatedCardClock, HardwareSampleClock
from rip_driver.voltage_log import open_voltage_log, write_voltage_record
from rip_model.dynamics import State
from rip_model.effects import PlantEffects, friction_step_limit
from rip_model.encoder import angle_to_counts
from rip_model.integrate import plant_rk4_step
from rip_model.motor import MotorParams, torque_for_voltage
from rip_model.params import PlantParams

HANGING_AT_REST: State = (0.0, math.pi, 0.0, 0.0)


@dataclass(frozen=True)
class SimOptions:
    """The simulated rig behind the sim backend."""

    plant: PlantParams = field(default_factory=PlantParams)
    motor: MotorParams = field(default_factory=MotorParams)
    initial_state: State = HANGING_AT_REST  # true (q1, q2, q1', q2') at open()  [rad, rad/s]
    max_step: float = 0.001                 # longest RK4 step  [s]
    voltage_log: str = ''                   # file rewritten with each voltage; '' = none
    effects: PlantEffects = field(default_factory=PlantEffects)   # the rig's, on the plant
    pendulum_zero_offset: float = 0.0       # what the pendulum counter reads off  [rad]

    def __post_init__(self) -> None:
        if not (math.isfinite(self.max_step) and self.max_step > 0.0):
            raise DriverParameterError(f'sim max_step must be > 0 s, got {self.max_step!r}')
        if not math.isfinite(self.pendulum_zero_offset):
            raise DriverParameterError('sim pendulum_zero_offset must be finite, got '
                                       f'{self.pendulum_zero_offset!r}')
        if len(self.initial_state) != 4 or not all(math.isfinite(v) for v in self.initial_state):
            raise DriverParameterError(
                f'sim initial_state must be four finite numbers, got {self.initial_state!r}')


class SimulatedDaq(DaqBackend):
    """A correctly wired rig, simulated: encoder counts out of the model, voltage into it."""

    def __init__(self, config: DaqConfig, options: SimOptions) -> None:
        super().__init__(config)
        self.options = options
        self.state: State = tuple(float(v) for v in options.initial_state)  # true [rad, rad/s]
        self.time_s = 0.0            # plant time; sample instant k is k T  [s]
        self._counts_per_rev = (X4_COUNTS_PER_PULSE * config.arm_pulses_per_rev,
                                X4_COUNTS_PER_PULSE * config.pendulum_pulses_per_rev)
        self._volts = 0.0
        self._step = min(options.max_step, friction_step_limit(options.plant, options.effects))
        self._lock = threading.Lock()
        self._log_fd: int | None = None
        self._raise_next = False
        self._card: EmulatedCardClock | None = None
        self._first_edge = 0      # the card's edge of sample 0
        if config.timing in ('hardware', 'auto'):   # the emulated card always can
            self._card = EmulatedCardClock(config.sample_period)
            self.clock = HardwareSampleClock(config.sample_period, self._card)

    def describe_devices(self) -> list[str]:
        c = self.config
        return [f'sim: simulated rig (plant model, motor model) with counters {c.arm_counter}, '
                f'{c.pendulum_counter} and analog output {c.motor_output}']

    def raise_in_next_cycle(self) -> None:
        """Test-only: make the next read_counts() raise SimulatedDaqFault."""
        self._raise_next = True

    def _configure(self) -> None:
        self.state = tuple(float(v) for v in self.options.initial_state)
        self.time_s = 0.0
        # Compile (or load from numba's cache) the integrator now, not in the first period.
        plant_rk4_step(self.options.plant, self.options.effects, self.state, 0.0, 0.0,
                       self.options.max_step)
        if self.options.voltage_log:
            self._log_fd = open_voltage_log(self.options.voltage_log)

    def wait_for_next_sample(self):
        tick = super().wait_for_next_sample()
        sample = tick.index
        if self._card is not None and self.clock.timing == 'hardware':   # the card's clock
            if tick.index == 0:
                self._first_edge = self._card.last_edge
            sample = self._card.last_edge - self._first_edge
        with self._lock:
            self._advance_to(sample * self.config.sample_period)
            if self.config.loopback_input:   # the output at the edge; no FIFO to lag
                self.loopback_reads = (self._volts, self._volts)
        return tick

    def read_counts(self) -> tuple[int, int]:
        if self._raise_next:
            self._raise_next = False
            raise SimulatedDaqFault('simulated DAQ fault inside the cycle (test injection)')
        with self._lock:
            q1, q2 = self.state[0], self.state[1]
        q1_0, q2_0 = self.options.initial_state[:2]
        return (angle_to_counts(q1 - q1_0, self._counts_per_rev[0]),
                angle_to_counts(q2 - q2_0 + self.options.pendulum_zero_offset,
                                self._counts_per_rev[1]))

    def _write(self, volts: float) -> None:
        with self._lock:
            elapsed = self.clock.elapsed_ns()
            if elapsed is not None:
                self._advance_to(elapsed * 1e-9)
            self._volts = volts
            if self._log_fd is not None:
                write_voltage_record(self._log_fd, volts)

    def _release(self) -> None:
        if self._log_fd is not None:
            os.close(self._log_fd)
            self._log_fd = None

    def _advance_to(self, time_s: float) -> None:
        """Integrate with the held voltage up to plant time `time_s` (never backwards)."""
        span = time_s - self.time_s
        if span <= 0.0:
            return
        steps = math.ceil(span / self._step - 1e-9)
        h = span / steps
        o = self.options
        plant, effects, motor, volts, x = o.plant, o.effects, o.motor, self._volts, self.state
        for _ in range(steps):
            x = plant_rk4_step(plant, effects, x, torque_for_voltage(motor, volts, x[2]), 0.0,
                               h)
        self.state = x
        self.time_s = time_s
