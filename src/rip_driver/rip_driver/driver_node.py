# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
ROS 2 node `driver` (executable `daq_driver`): the rig, drop-in for the simulated plant.

    ros2 run rip_driver daq_driver                              # the NI card (backend nidaqmx)
    ros2 run rip_driver daq_driver --ros-args -p backend:=sim   # the plant model behind it

Topics and services (namespace /rip, names from rip_msgs.names):
    sub  torque_cmd     std_msgs/Float64       arm torque [N m], applied on arrival
    pub  joint_states   sensor_msgs/JointState [q1, q2] rad, [q1', q2'] rad/s, effort [arm
                                               torque applied over the period that ended at
                                               the sample N m, 0], stamp = sample time
    pub  _display/joint_states                 the same message for the first sample of each
                                               period of 1 / display_copy_rate, for the live
                                               view (rip_core.display)
    pub  driver/voltage std_msgs/Float64       mean DAQ output voltage over the period that
                                               ended at the sample [V], after each joint_states
    pub  driver/fault   std_msgs/String        latched; '' when driving, else why output is 0 V
    pub  driver/timing  std_msgs/String        latched; timing in force, cycles, late cycles,
                                               missed samples, stale commands, late writes (at
                                               start, then at most once a second when a count
                                               changes)
    srv  driver/reset   std_srvs/Trigger       clear a latched fault (arm soft limit)
    and the lifecycle's services and transition_event (driver/change_state, get_state, ...)

Lifecycle (a managed node, as ROS hardware drivers are; `ros2 lifecycle set /rip/driver X`):
    unconfigured  nothing open, nothing published
    configure     opens the DAQ and starts the cycle: encoders read and published, 0 V
    inactive      the cycle runs; torque_cmd is ignored, output 0 V
    activate      torque_cmd drives the motor (only commands that arrive from now on)
    deactivate    brakes the arm to rest (-brake_damping q1', at most brake_timeout), then
                  holds 0 V (rip_driver.safety)
    cleanup       stops the cycle and closes the DAQ (0 V); shutdown also ends the process
A transition that fails (no card, a refused channel) goes through ErrorProcessing, which
closes the DAQ (0 V), logs the reason and returns the node to unconfigured. With
`autostart` (the default) the node walks itself to active at start, so `ros2 run` and `ros2
launch` drive the rig at once, and a failed configure refuses the start (exit 2).

Each cycle (rip_driver.driver_loop): wait for the sample instant, read both encoders, estimate
the velocities, let the safety layer (rip_driver.safety) turn the latest torque_cmd into a
voltage, write it, publish joint_states. A torque_cmd is also written the moment it arrives
(no extra sample of delay). The effort is the torque actually applied (as the simulated
plant reports it: over the period that ended at the sample): after the torque and voltage
limits, and 0 while the output is held at 0 V by the watchdog, a non-finite command or the
latched arm soft limit. Faults are published on driver/fault (and logged) when they change.

Timing (`timing`): hardware (default) - the card's sample clock paces the cycle
(rip_driver.nidaqmx_daq; emulated by the sim backend), and where the card cannot, configure
fails with the reason - auto (hardware, else software-timed with a warning that says why) or
software (the host's clock). Late cycles, stale commands and late writes
(rip_driver.driver_loop) are logged, published on driver/timing and in the summary at exit.

Threads: the node runs in rip_core.runtime like every node (its start() and finish()
hooks). configure opens the DAQ and starts the cycle in its own thread on the sample clock, at
SCHED_FIFO `realtime_priority` where the OS permits it (rip_driver.realtime); the main
thread spins the runtime's executor for torque_cmd, the reset service and the parameter
services, one priority below (a GIL holder at normal priority could be preempted while the
cycle waits for it). The GIL switch interval is 0.2 ms instead of 5 ms, so a waiting cycle
gets the GIL within a fraction of a period. A failed cycle, or the shutdown transition,
completes the node's `done` future, which ends the process.

Zero output on every exit path: the cycle thread closes the DAQ (0 V) when it ends for any
reason - stop request, cleanup, exception inside the cycle - and finish() (after Ctrl-C,
SIGTERM, a failed cycle, a refused start, any error) stops the thread and closes the DAQ
again, which is a no-op when it is already closed; it then logs a timing summary. When the
process dies without any of this (SIGKILL, a segfault), the output guard started at
configure writes 0 V (rip_driver.output_guard; `output_guard`, default true). The amplifier
enable line (`amplifier_enable_line`), if wired, is high only while the node is active.
Exit codes: 0 stopped by Ctrl-C or SIGTERM; 1 the cycle failed (one FATAL line with the
reason, output at 0 V); 2 refused to start (one line `driver: configuration refused: ...`,
e.g. no NI-DAQmx driver, a bad parameter).

Parameters: SPECS below, from the fields of DriverParams, MotorParams and SafetyLimits
(rip_core.params; units in each description). The channel, timing, encoder and motor-model
parameters are read-only (changing them under a running loop is unsafe); torque_limit,
voltage_limit, arm_soft_limit and watchdog_timeout can be changed at run time: the on-set
callback validates them and rejects bad values with a reason (e.g. a watchdog shorter than
one sample period), the post-set callback applies them; so can display_copy_rate
(rip_core.display: the rate of the live view's copy of joint_states).
"""

from __future__ import annotations

import math
import sys
import threading
import time
from dataclasses import dataclass, replace

import rclpy
from rcl_interfaces.msg import SetParametersResult
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.task import Future
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, String
from std_srvs.srv import Trigger

from rip_core.display import PARAMETER as DISPLAY_PARAMETER, DisplayCopy, DisplayCopyParams
from rip_core.params import ParamSpec, accept, declare, names_of, param, reject, specs, values
from rip_core.runtime import spin_node
from rip_core.velocity import VelocityEstimator
from rip_driver.backends import BACKENDS, make_daq
from rip_driver.daq import WAIT_MODES, DaqConfig
from rip_driver.driver_loop import DriverLoop
from rip_driver.encoders import EncoderChannel
from rip_driver.errors import (DaqDriverMissingError, DriverParameterError, DriverStartError,
                               RipDriverError)
from rip_driver.output_guard import OutputGuard
from rip_driver.realtime import make_current_thread_realtime
from rip_driver.safety import MAX_WATCHDOG_TIMEOUT, SafetyLayer, SafetyLimits
from rip_model.effects import PlantEffects
from rip_model.errors import ModelError
from rip_model.motor import MotorParams
from rip_msgs import names, qos
from rip_msgs.convert import make_float, make_joint_state, make_string

# The cycle thread waits at most this long for the GIL when another thread holds it
# (Python's default is 5 ms, half a sample period at 100 Hz).
SWITCH_INTERVAL_S = 0.0002
SIM_HINT = ('to run without the card, use the simulated DAQ: '
            'ros2 run rip_driver daq_driver --ros-args -p backend:=sim')


@dataclass(frozen=True)
class DriverParams:
    """The driver's channels, timing, encoders and cycle thread (beside motor and limits)."""

    sample_rate: float = param(100.0, 'sample and control rate', 'Hz', 20.0, 2000.0,
                               read_only=True)
    backend: str = param('nidaqmx', 'DAQ backend, one of: nidaqmx (the NI card), sim (plant '
                         'model)', read_only=True)
    arm_counter: str = param('Dev1/ctr0', 'NI-DAQmx counter of the arm encoder', read_only=True)
    pendulum_counter: str = param('Dev1/ctr1', 'NI-DAQmx counter of the pendulum encoder',
                                  read_only=True)
    motor_output: str = param('Dev1/ao0', 'NI-DAQmx analog output to the motor amplifier',
                              read_only=True)
    timing: str = param('hardware', "loop timing: hardware (the card's sample clock, or refuse "
                        'to start), auto (hardware, else software with a warning) or software',
                        read_only=True)
    hardware_wait_mode: str = param('interrupt', "how the card's clock is waited on: "
                                    f"{', '.join(WAIT_MODES)} (NI-DAQmx real-time wait modes)",
                                    read_only=True)
    amplifier_enable_line: str = param('', 'NI-DAQmx digital output line enabling the '
                                       "amplifier, high only while active; '' = none",
                                       read_only=True)
    output_guard: bool = param(True, 'start the output guard, a process that writes 0 V when '
                               'the driver dies without its safe stop (rip_driver.output_guard)',
                               read_only=True)
    output_range: float = param(10.0, 'analog output channel range +-', 'V', 0.1, 10.0,
                                read_only=True)
    arm_encoder_pulses_per_rev: int = param(1000, 'arm encoder pulses per revolution (X4: 4x '
                                            'counts)', '1', 1, 1_000_000, read_only=True)
    pendulum_encoder_pulses_per_rev: int = param(1000, 'pendulum encoder pulses per revolution '
                                                 '(X4: 4x counts)', '1', 1, 1_000_000,
                                                 read_only=True)
    arm_initial_angle: float = param(0.0, 'arm angle q1 at start-up', 'rad', -10.0, 10.0,
                                     read_only=True)
    pendulum_initial_angle: float = param(math.pi, 'pendulum angle q2 at start-up, hanging = pi',
                                          'rad', -10.0, 10.0, read_only=True)
    arm_encoder_direction: int = param(1, 'arm encoder counting direction, +1 or -1 (see rip '
                                       'rig check)', '1', -1, 1, read_only=True)
    pendulum_encoder_direction: int = param(1, 'pendulum encoder counting direction, +1 or -1',
                                            '1', -1, 1, read_only=True)
    motor_polarity: int = param(1, 'motor wiring, +1 or -1: -1 if positive voltage turns the '
                                'arm negative', '1', -1, 1, read_only=True)
    velocity_cutoff_hz: float = param(0.0, 'velocity estimator low-pass cut-off, 0 = none',
                                      'Hz', 0.0, 1000.0, read_only=True)
    realtime_priority: int = param(50, 'SCHED_FIFO priority of the cycle thread, 0 = normal '
                                   'scheduler', '1', 0, 99, read_only=True)
    autostart: bool = param(True, 'walk the lifecycle to active at start (configure, '
                            'activate); false: wait unconfigured for `ros2 lifecycle set`',
                            read_only=True)
    sim_voltage_log: str = param('', "sim backend: file rewritten with each voltage written, "
                                 "'' = none (lets tests see the output after exit)",
                                 read_only=True)
    sim_raise_in_cycle: bool = param(False, 'sim backend fault injection: true makes the next '
                                     'cycle raise, to check the zero-output exit path')


# the sim backend's rig: the plant's effects (rip_model.effects) as sim_<name>, fixed at start
SIM_EFFECTS = {f'sim_{name}': replace(spec, description=f'sim backend: {spec.description}',
                                      read_only=True)
               for name, spec in specs(PlantEffects).items()}
SIM_EFFECTS['sim_pendulum_zero_offset'] = ParamSpec(
    0.0, 'sim backend: what the pendulum counter reads with the pendulum truly hanging (an '
    'encoder zeroed off hanging)', -0.5, 0.5, read_only=True, unit='rad')
SPECS = {**specs(DriverParams), **specs(MotorParams), **specs(SafetyLimits),
         **specs(DisplayCopyParams), **SIM_EFFECTS}
LIMIT_PARAMETERS = names_of(SafetyLimits)


class DriverNode(LifecycleNode):
    """Wires the DAQ, the encoders, the estimator and the safety layer to the topics."""

    def __init__(self) -> None:
        super().__init__(names.DRIVER_NODE, namespace=names.NAMESPACE)
        rate = declare(self, {'sample_rate': SPECS['sample_rate']})['sample_rate']
        p = declare(self, {**{k: s for k, s in SPECS.items() if k != 'sample_rate'},
                           'watchdog_timeout': replace(SPECS['watchdog_timeout'], default=min(
                               2.0 / rate, MAX_WATCHDOG_TIMEOUT))})
        p['sample_rate'] = rate

        if p['backend'] not in BACKENDS:
            raise DriverParameterError(
                f"backend must be one of {', '.join(BACKENDS)}, got {p['backend']!r}")
        self.backend = p['backend']
        self.config = DaqConfig(arm_counter=p['arm_counter'],
                                pendulum_counter=p['pendulum_counter'],
                                motor_output=p['motor_output'],
                                arm_pulses_per_rev=p['arm_encoder_pulses_per_rev'],
                                pendulum_pulses_per_rev=p['pendulum_encoder_pulses_per_rev'],
                                output_range=p['output_range'], sample_rate=p['sample_rate'],
                                timing=p['timing'], hardware_wait_mode=p['hardware_wait_mode'],
                                enable_line=p['amplifier_enable_line'])
        self.motor = MotorParams(torque_constant=p['torque_constant'],
                                 back_emf_constant=p['back_emf_constant'],
                                 armature_resistance=p['armature_resistance'],
                                 gear_ratio=p['gear_ratio'], amplifier_gain=p['amplifier_gain'])
        self.safety = SafetyLayer(self._limits(p), self.motor, p['motor_polarity'])
        self._values = p
        self._make_loop()
        self.realtime_priority = p['realtime_priority']
        self.autostart = p['autostart']

        self.joint_states = self.create_publisher(JointState, names.JOINT_STATES,
                                                  qos.CONTROL_PUB_QOS)
        self.display = DisplayCopy(self, p[DISPLAY_PARAMETER])
        self.voltage = self.create_publisher(Float64, names.DRIVER_VOLTAGE, qos.CONTROL_PUB_QOS)
        self.fault = self.create_publisher(String, names.DRIVER_FAULT, qos.LATCHED_QOS)
        self.timing_status = self.create_publisher(String, names.DRIVER_TIMING, qos.LATCHED_QOS)
        self.create_subscription(Float64, names.TORQUE_CMD, self._on_torque_cmd,
                                 qos.CONTROL_SUB_QOS)
        self.create_service(Trigger, names.DRIVER_RESET, self._on_reset)
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

        self._published_fault: str | None = None
        self._reported_counts = (0, 0, 0)  # (late cycles, stale commands, late writes) published
        self._reported_at = 0.0            # monotonic time of that publication [s]
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._loop_error: BaseException | None = None
        self._transition_error = ''        # why the last transition failed, for the log
        self._starting = False             # inside start(): failures are raised, not logged
        self.done = Future()   # completed by a failed cycle or the shutdown (rip_core.runtime)
        self.guard: OutputGuard | None = None   # from configure to the DAQ's close

    def _make_loop(self) -> None:
        """Build the DAQ (not opened) and the cycle: fresh encoders, estimator and counts."""
        p, config = self._values, self.config
        sim_options = ({'motor': self.motor, 'voltage_log': p['sim_voltage_log'],
                        'effects': PlantEffects(**{n: p[f'sim_{n}']
                                                   for n in names_of(PlantEffects)}),
                        'pendulum_zero_offset': p['sim_pendulum_zero_offset']}
                       if self.backend == 'sim' else {})
        self.daq = make_daq(self.backend, config, **sim_options)
        self.loop = DriverLoop(
            self.daq,
            EncoderChannel(config.arm_pulses_per_rev, p['arm_initial_angle'],
                           p['arm_encoder_direction']),
            EncoderChannel(config.pendulum_pulses_per_rev, p['pendulum_initial_angle'],
                           p['pendulum_encoder_direction']),
            VelocityEstimator(config.sample_period, p['velocity_cutoff_hz']),
            self.safety,
            stamp_ns=lambda: self.get_clock().now().nanoseconds)

    # -- parameters ------------------------------------------------------------------------

    def _limits(self, values: dict) -> SafetyLimits:
        """Return SafetyLimits from parameter values, checked against period and AO range."""
        limits = SafetyLimits(**{name: values[name] for name in LIMIT_PARAMETERS})
        if limits.watchdog_timeout < self.config.sample_period:
            raise DriverParameterError(
                f'watchdog_timeout {limits.watchdog_timeout:g} s is shorter than one sample '
                f'period ({self.config.sample_period:g} s): the output would never be driven')
        if limits.voltage_limit > self.config.output_range:
            raise DriverParameterError(
                f'voltage_limit {limits.voltage_limit:g} V exceeds the output range '
                f'+-{self.config.output_range:g} V')
        return limits

    def _validate_parameters(self, parameters) -> SetParametersResult:
        changed = values(parameters)
        if changed.get('sim_raise_in_cycle') and self.backend != 'sim':
            return reject('sim_raise_in_cycle needs backend sim')
        if _touches_limits(changed):
            try:
                self._limits({**values(self.get_parameters(LIMIT_PARAMETERS)), **changed})
            except DriverParameterError as exc:
                return reject(exc)
        return accept()

    def _apply_parameters(self, parameters) -> None:
        changed = values(parameters)
        if _touches_limits(changed):
            limits = self._limits(values(self.get_parameters(LIMIT_PARAMETERS)))
            self.safety.set_limits(limits)
            self.get_logger().info(f'limits now {limits}')
        if changed.get('sim_raise_in_cycle'):
            self.daq.raise_in_next_cycle()

    # -- callbacks -------------------------------------------------------------------------

    def _on_torque_cmd(self, msg: Float64) -> None:
        fault = self.loop.command(msg.data)
        if fault:
            self.get_logger().error(f'torque_cmd rejected: {fault}', throttle_duration_sec=1.0)

    def _on_reset(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        state = self.loop.last_state
        response.success, response.message = self.safety.reset(state[0] if state else 0.0)
        if response.success:
            self.get_logger().info(f'reset: {response.message}')
        else:
            self.get_logger().warning(f'reset refused: {response.message}')
        return response

    # -- the lifecycle (module doc) ---------------------------------------------------------

    def start(self) -> None:
        """
        With autostart, walk the lifecycle to active; else wait, unconfigured.

        Runs in the executor's thread (rip_core.runtime). A configure that fails is raised
        as DriverStartError with its reason: the process refuses its configuration (exit 2).
        """
        if not self.autostart:
            self.get_logger().info('unconfigured, output 0 V: ros2 lifecycle set '
                                   f'{self.get_fully_qualified_name()} configure, then activate')
            return
        self._starting = True
        try:
            for transition in (self.trigger_configure, self.trigger_activate):
                if transition() != TransitionCallbackReturn.SUCCESS:
                    raise DriverStartError(self._transition_error or 'refused by the lifecycle')
        finally:
            self._starting = False

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """
        Open the DAQ and start the cycle thread: encoders read and published, output 0 V.

        The executor's thread then goes to SCHED_FIFO one below the cycle thread: the
        executor's callbacks hold the GIL the cycle thread needs, and a holder at normal
        priority can be preempted by any other process while it holds it (priority
        inversion, stalls of tens of ms on a loaded machine).
        """
        try:
            if self._values['output_guard']:
                self.guard = OutputGuard(self.backend, self.config,
                                         self._values['sim_voltage_log'])
                self.guard.start()
            self.daq.open()
        except DaqDriverMissingError as exc:
            return self._failed(f'{exc}; {SIM_HINT}')
        except Exception as exc:   # rclpy would turn it into ERROR without a word
            return self._failed(str(exc) or type(exc).__name__)
        if self.daq.timing_note:
            self.get_logger().warning(self.daq.timing_note)
        self.timing_status.publish(make_string(self.loop.timing_counts()))
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name='driver_cycle', daemon=True)
        self._thread.start()
        if self.realtime_priority > 1:
            make_current_thread_realtime(self.realtime_priority - 1)
        self.get_logger().info('configured: encoders read, output 0 V until activate')
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Raise the amplifier enable line (if any); let torque commands through to the motor."""
        try:
            self.loop.enable_amplifier(True)
        except RipDriverError as exc:
            return self._failed(str(exc))
        self.safety.enable()
        self.get_logger().info('active: torque_cmd drives the motor')
        return TransitionCallbackReturn.SUCCESS

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Brake the arm to rest (at most brake_timeout), then hold 0 V; commands ignored."""
        self.safety.disable(time.monotonic())
        deadline = time.monotonic() + self.safety.limits.brake_timeout + 0.5
        while self.safety.braking and time.monotonic() < deadline and self._running():
            time.sleep(0.01)
        try:
            self.loop.enable_amplifier(False)
        except RipDriverError as exc:
            return self._failed(str(exc))
        self.get_logger().info('inactive: arm braked, output 0 V until activate')
        return TransitionCallbackReturn.SUCCESS

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop the cycle and close the DAQ (0 V); the next configure opens it afresh."""
        self._halt()
        self.get_logger().info('unconfigured: DAQ closed, output 0 V')
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop the cycle, close the DAQ (0 V) and end the process."""
        self._halt()
        self.get_logger().info('finalized: DAQ closed, output 0 V; the process ends')
        if not self.done.done():
            self.done.set_result(None)
        return TransitionCallbackReturn.SUCCESS

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        """ErrorProcessing: stop the cycle, close the DAQ (0 V), back to unconfigured."""
        self._halt()
        if not self._starting:   # at start the process refuses it in one line instead
            self.get_logger().error(f'{self._transition_error}; output 0 V, unconfigured')
        return TransitionCallbackReturn.SUCCESS

    def _failed(self, reason: str) -> TransitionCallbackReturn:
        """Keep why the transition failed; ErrorProcessing follows (on_error), which logs it."""
        self._transition_error = reason
        return TransitionCallbackReturn.ERROR

    def _running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def _halt(self) -> None:
        """Stop the cycle and close the DAQ (0 V); the next configure starts afresh."""
        self._stop_cycle()
        self._make_loop()

    def _stop_cycle(self) -> None:
        """Take the torque away, stop the cycle thread, close the DAQ (0 V), log the timing."""
        self.safety.disable(time.monotonic(), brake=False)
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        try:
            self.loop.close()
        finally:   # safe: the DAQ closed, its last write 0 V, the enable line low
            if self.guard is not None:
                self.guard.stop(safe=self.daq.left_safe)
                self.guard = None
        if self._thread is not None:
            self.get_logger().info(self.loop.timing_summary())
        self._thread = None

    def _run(self) -> None:
        try:
            warning = make_current_thread_realtime(self.realtime_priority)
            if warning:
                self.get_logger().warning(warning)
            clock = self.daq.clock
            wait = (f', wait mode {self.config.hardware_wait_mode}'
                    if clock.timing == 'hardware' and self.backend == 'nidaqmx' else '')
            self.get_logger().info(
                f'driving the rig through the {self.backend} backend at '
                f'{self.daq.sample_rate:.9g} Hz, {clock.timing} timing{wait}')
            while not self._stop.is_set():
                self._publish(self.loop.cycle())
        except BaseException as exc:
            self._loop_error = exc
        finally:
            self.loop.close()
            if self._loop_error is not None and not self.done.done():
                self.done.set_exception(self._loop_error)

    def _publish(self, result) -> None:
        state = make_joint_state(result.stamp_ns, result.state, result.applied_torque)
        self.joint_states.publish(state)
        self.voltage.publish(make_float(result.mean_volts))
        self.display.offer(result.stamp_ns, state)
        fault = result.output.fault
        if fault != self._published_fault:
            self._report_fault(fault)
        counts = (self.daq.clock.late_cycles, self.loop.stale_commands, self.loop.late_writes)
        now = time.monotonic()
        if counts != self._reported_counts and now - self._reported_at >= 1.0:
            self._reported_counts, self._reported_at = counts, now
            status = self.loop.timing_counts()
            self.timing_status.publish(make_string(status))
            self.get_logger().warning(status)

    def _report_fault(self, fault: str) -> None:
        self._published_fault = fault
        self.fault.publish(make_string(fault))
        if not fault:
            self.get_logger().info('driving: no fault')
        elif fault == self.safety.latched_fault:
            self.get_logger().error(fault)
        else:
            self.get_logger().warning(fault)

    def finish(self) -> None:
        """Stop the cycle thread, make sure the output is at 0 V, log the timing summary."""
        self._stop_cycle()
        if self._loop_error is not None:
            self.fault.publish(make_string(f'driver stopped: {self._loop_error}'))


def _touches_limits(changed: dict) -> bool:
    return any(name in changed for name in LIMIT_PARAMETERS)


def main(args=None) -> int:
    """Exit codes: 0 stopped (Ctrl-C, SIGTERM), 1 the cycle failed, 2 refused to start."""
    sys.setswitchinterval(SWITCH_INTERVAL_S)
    try:
        return spin_node(names.DRIVER_NODE, DriverNode, (RipDriverError, ModelError), args)
    except RipDriverError as exc:   # the cycle failed; finish() has zeroed the output
        rclpy.logging.get_logger(f'{names.NAMESPACE[1:]}.{names.DRIVER_NODE}').fatal(
            f'stopped, output at 0 V: {exc}')
        return 1


if __name__ == '__main__':
    sys.exit(main())
