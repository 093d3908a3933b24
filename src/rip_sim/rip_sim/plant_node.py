"""
The simulated plant node: the Furuta pendulum model behind the rig driver's topics.

Node `plant` in /rip (executable `plant`, or `python -m rip_sim.plant_node`).

  publishes  joint_states  one sensor sample per period T = 1 / sample_rate; stamp = sample
                           time; effort[0] = the arm torque applied over the period that
                           ended at the sample [N m] (0 when the command watchdog tripped)
             _display/joint_states  the same bytes for the first sample of each period of
                           1 / display_copy_rate, for the live view (rip_msgs.display)
             /clock        lock-step only: the sample time, published before each sample
  subscribes torque_cmd    arm torque [N m] through rip_sim.command_guard.CommandGuard:
                           zero-order hold, clamp to +-torque_limit, zero when no command
                           came for command_timeout (the watchdog the rig driver shares)
             disturbance   torque on the pendulum joint [N m] (positive accelerates q2
                           positively), held from the next period until the next message;
                           publish 0 to end a push

Real time (default): a timer at sample_rate. A tick integrates the model over the periods
that elapsed since the last one (several when a tick came late, so model time stays locked
to the wall clock; a late tick is an "overrun") with the guard's output, then samples and
publishes. The command received during a period acts over the whole of it (the headless
loop's zero-order hold); the few hundred microseconds of transport inside a period are not
modelled. Stamps are the start time plus k T.

Lock-step (lockstep:=true, read-only): sample k goes out with /clock = k T (simulated time
from 0), and the plant integrates to k + 1 only when a torque_cmd arrives after it, which
is then taken as the answer to sample k. The whole graph runs on this clock
(use_sim_time:=true in the other nodes), deterministically and as fast as the loop allows,
in the exact ordering of rip_controller.closed_loop. The first sample goes out once
joint_states has lockstep_subscribers matched readers (the controller, and a recorder that
subscribes to joint_states last, once it has matched every other loop topic:
rip_bag.recorder_node) and our torque_cmd subscription a matched publisher; a sample left
unanswered for RESEND_S seconds (wall time) is published again unchanged - the cure for a
node that joined after the sample had left - and the controller ignores a sample it has
already seen (torque_cmd carries no stamp, so one answer per sample is the protocol).
Because the graph can show the controller's publisher before our subscription has matched
it (the first answer is then lost and the run stalls), the first sample waits until the
condition has held for LOCKSTEP_SETTLE_S. With stop_time > 0 the plant stops after the
command for the last sample before stop_time and the node exits (code 0).
Pacing: when recorder/progress has a publisher at sample 0 (a recorder started for the run,
rip_bag.recorder_node), the plant holds a sample while more than PACE_WINDOW of its
joint_states are not yet taken by the recorder, and publishes it when the recorder's
progress catches up; a recorder silent for PACE_TIMEOUT_S ends the pacing (warning). The
command watchdog runs on simulated time here: the loop waits for the controller.

Messages: joint_states, /clock and torque_cmd travel as serialized bytes (rip_msgs.cdr's
fixed layouts, rip_msgs.convert's readers): the same messages as the message objects, without
rclpy's per-field conversion (profiled at 1 kHz: the object's construction and conversion
were most of the node's Python time besides the middleware's own).

Timing (both modes): per sample, the latency from publication to the first torque_cmd
after it and before the next sample, the misses, and the tick lateness
(rip_sim.loop_timing); logged at shutdown and written as JSON to `timing_report` if set.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import fields

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.task import Future
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Int64

from rip_msgs import names
from rip_msgs.cdr import pack_clock, pack_joint_state
from rip_msgs.convert import ConversionError, float_from_cdr
from rip_msgs.display import DISPLAY_COPY_RATE, PARAMETER as DISPLAY_PARAMETER, DisplayCopy
from rip_msgs.params import ParamSpec, accept, declare, reject, values
from rip_msgs.qos import CONTROL_PUB_QOS, CONTROL_SUB_QOS
from rip_msgs.runtime import spin_node
from rip_sim.command_guard import CommandGuard
from rip_sim.errors import RipSimError
from rip_sim.loop_timing import LoopTiming
from rip_sim.params import PlantParams
from rip_sim.plant import PlantSimulator
from rip_sim.sensors import SensorParams

RESEND_S = 0.2          # lock-step: publish an unanswered sample again after this [s, wall]
PACE_WINDOW = 100       # lock-step: samples the plant may run ahead of a pacing recorder
PACE_TIMEOUT_S = 10.0   # ... held this long without progress: stop pacing [s, wall]
LOCKSTEP_SETTLE_S = 0.5  # lock-step: how long the peers must be in the graph before sample 0 [s]
START_POLL_S = 0.02     # lock-step: how often to look for the controller before starting [s]

_P_UNITS = {'P1': 'kg m^2', 'P2': 'kg m^2', 'P3': 'kg m^2', 'P4': 'kg m^2', 'P5': 'N m',
            'P6': 'N m s/rad', 'P7': 'N m s/rad'}
_P_MEANING = {'P1': 'arm inertia J_a + m l_a^2', 'P2': 'pendulum m l_p^2',
              'P3': 'coupling m l_a l_p', 'P4': 'pendulum inertia J_p + m l_p^2',
              'P5': 'gravity torque m g l_p', 'P6': 'arm viscous friction',
              'P7': 'pendulum viscous friction'}
_SENSOR = SensorParams()

SPECS = {
    **{name: ParamSpec(value, f'{_P_MEANING[name]} [{_P_UNITS[name]}] (eq. 1); live', low=0.0)
       for name, value in PlantParams().as_dict().items()},
    'counts_per_rev': ParamSpec(_SENSOR.counts_per_rev, 'encoder counts per revolution after '
                                'X4 decoding [1]; 0 = continuous angles', 0, 2**31 - 1, True),
    'angle_noise_std': ParamSpec(_SENSOR.angle_noise_std, 'std of Gaussian angle noise [rad]',
                                 0.0, None, True),
    'sample_rate': ParamSpec(_SENSOR.sample_rate, 'sensor sampling and publishing rate [Hz]',
                             1.0, 100000.0, True),
    'velocity_from_angles': ParamSpec(_SENSOR.velocity_from_angles, 'true: velocities '
                                      'differenced from the sampled angles (the rig); false: '
                                      'true velocities', read_only=True),
    'velocity_cutoff_hz': ParamSpec(_SENSOR.velocity_cutoff_hz, 'low-pass cut-off of the '
                                    'velocity estimate [Hz]; 0 = unfiltered', 0.0, None, True),
    'delay_samples': ParamSpec(_SENSOR.delay_samples, 'transport delay of the samples '
                               '[samples]', 0, 10000, True),
    'seed': ParamSpec(_SENSOR.seed, 'seed of the angle noise [1]', 0, 2**31 - 1, True),
    'plant_dt': ParamSpec(0.001, 'RK4 step [s]; 1/sample_rate must be a whole multiple',
                          1e-6, 1.0, True),
    'initial_state': ParamSpec((0.0, math.pi, 0.0, 0.0), 'start state [q1, q2, dq1, dq2] '
                               '[rad, rad, rad/s, rad/s]; q2 = pi hangs', read_only=True),
    'torque_limit': ParamSpec(1.0, 'motor torque limit: commands clamp to +-this [N m]; live',
                              0.0, 100.0),
    'command_timeout': ParamSpec(0.02, 'watchdog: zero torque when no torque_cmd came for '
                                 'this long [s]; live', 0.0, 10.0),
    'lockstep': ParamSpec(False, 'true: advance one sample per command and publish /clock '
                          '(use_sim_time:=true in the other nodes)', read_only=True),
    'lockstep_subscribers': ParamSpec(1, 'lock-step: publish the first sample once joint_states '
                                      'has this many subscribers (the controller, plus e.g. a '
                                      'recorder that must not miss the start)', 1, 1000, True),
    'stop_time': ParamSpec(0.0, 'lock-step: stop and exit at this simulated time [s]; '
                           '0 = run until stopped', 0.0, None, True),
    'timing_warmup': ParamSpec(1.0, 'loop timing counts from this long after the first '
                               'torque_cmd [s]', 0.0, None, True),
    'timing_report': ParamSpec('', 'file to write the loop timing summary to at shutdown '
                               '(JSON); empty = log only', read_only=True),
    DISPLAY_PARAMETER: DISPLAY_COPY_RATE,
}

_LIVE_PLANT = tuple(PlantParams().as_dict())


class PlantNode(Node):
    """Wires PlantSimulator, CommandGuard and LoopTiming to the topics; no physics here."""

    def __init__(self) -> None:
        super().__init__(names.PLANT_NODE, namespace=names.NAMESPACE)
        p = declare(self, SPECS)
        sensors = SensorParams(**{f.name: p[f.name] for f in fields(SensorParams)})
        self.sim = PlantSimulator(PlantParams(**{k: p[k] for k in _LIVE_PLANT}), sensors,
                                  p['initial_state'], p['plant_dt'])
        self.guard = CommandGuard(p['command_timeout'], p['torque_limit'])
        self.timing = LoopTiming(p['timing_warmup'])
        self.lockstep = p['lockstep']
        self._subscribers_needed = p['lockstep_subscribers']
        self._report_path = p['timing_report']
        self._period_ns = self.sim.period_ns
        self._stop_tick = (round(p['stop_time'] / self.sim.period) if p['stop_time'] > 0.0
                           else None)
        self.done = Future()
        self._disturbance = 0.0
        self._applied = 0.0
        self._message: bytes | None = None          # the latest joint_states, serialized
        self._clock_message: bytes | None = None    # ... and its /clock
        self._sent_at = self._first_sent_at = 0.0
        self._waiting = False
        self._ready_since: float | None = None   # monotonic time the lock-step peers appeared
        self._warned_at = 0.0
        self.add_on_set_parameters_callback(self._on_set)

        self._state_pub = self.create_publisher(JointState, names.JOINT_STATES, CONTROL_PUB_QOS)
        self._display = DisplayCopy(self, p[DISPLAY_PARAMETER])
        self._command_sub = self.create_subscription(Float64, names.TORQUE_CMD,
                                                     self._on_command, CONTROL_SUB_QOS, raw=True)
        self.create_subscription(Float64, names.DISTURBANCE, self._on_disturbance,
                                 CONTROL_SUB_QOS)
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        self._published = 0             # joint_states publications (= its sequence number)
        self._recorded = 0              # ... of which the pacing recorder has taken this many
        self._pacing = False
        self._held_stamp: int | None = None
        self._held_since = 0.0
        if self.lockstep:
            self._clock_pub = self.create_publisher(ClockMsg, names.CLOCK, CONTROL_PUB_QOS)
            self._progress_sub = self.create_subscription(
                Int64, names.RECORDER_PROGRESS, self._on_progress, CONTROL_SUB_QOS)
            self.create_timer(START_POLL_S, self._lockstep_watch, clock=wall)
        else:
            self._origin: float | None = None
            self._origin_ns = 0
            self.create_timer(self.sim.period, self._on_tick, clock=wall)
        self.get_logger().info(
            f'{"lock-step" if self.lockstep else "real-time"} at {sensors.sample_rate:g} Hz, '
            f'RK4 {self.sim.substeps} x {self.sim.period / self.sim.substeps:g} s per sample, '
            f'torque limit {self.guard.torque_limit:g} N m, command timeout '
            f'{self.guard.timeout_s:g} s')

    # -- parameters -------------------------------------------------------------------
    def _on_set(self, parameters):
        changes = values(parameters)
        try:
            plant = self.sim.plant.with_values(**{k: v for k, v in changes.items()
                                                  if k in _LIVE_PLANT})
            limits = {k: changes.get(k, v) for k, v in (
                ('command_timeout', self.guard.timeout_s),
                ('torque_limit', self.guard.torque_limit))}
            CommandGuard(limits['command_timeout'], limits['torque_limit'])  # validates them
        except RipSimError as exc:
            return reject(exc)
        self.sim.plant = plant
        self.guard.set_limits(limits['command_timeout'], limits['torque_limit'])
        return accept()

    # -- inputs -----------------------------------------------------------------------
    def _on_disturbance(self, msg: Float64) -> None:
        if math.isfinite(msg.data):
            self._disturbance = msg.data
        else:
            self.get_logger().warning(f'ignored non-finite disturbance {msg.data!r}')

    def _on_command(self, raw: bytes) -> None:
        now = time.monotonic()
        try:
            torque = float_from_cdr(raw)
        except ConversionError as exc:
            self.get_logger().warning(f'ignored torque_cmd: {exc}', throttle_duration_sec=1.0)
            return
        self.timing.command(now)
        if not self.lockstep:
            self.guard.command(torque, now)
            return
        if not self._waiting:
            return
        t = self.sim.ticks * self.sim.period
        self.guard.command(torque, t)
        self._waiting = False
        if self._stop_tick is not None and self.sim.ticks + 1 >= self._stop_tick:
            self.get_logger().info(f'lock-step reached stop_time at t = {t + self.sim.period:g} s')
            self.done.set_result(True)
            return
        self._applied = self.guard.output(t)
        self.sim.advance(self._applied, self._disturbance)
        if self._pacing and self._published - self._recorded >= PACE_WINDOW:
            self._held_stamp, self._held_since = self.sim.ticks * self._period_ns, now
            return
        self._publish_sample(self.sim.ticks * self._period_ns)

    def _on_progress(self, msg: Int64) -> None:
        self._recorded = msg.data
        if self._held_stamp is not None and self._published - self._recorded < PACE_WINDOW:
            self._release()

    def _release(self) -> None:
        stamp, self._held_stamp = self._held_stamp, None
        self._publish_sample(stamp)

    # -- sampling ---------------------------------------------------------------------
    def _on_tick(self) -> None:
        now = time.monotonic()
        if self._origin is None:
            self._origin = now
            self._origin_ns = self.get_clock().now().nanoseconds
            self._publish_sample(self._origin_ns)
            return
        due = int((now - self._origin) / self.sim.period)
        behind = due - self.sim.ticks
        if behind <= 0:
            return
        self.timing.tick(now - (self._origin + (self.sim.ticks + 1) * self.sim.period), behind - 1)
        self._applied = self.guard.output(now)
        for _ in range(behind):
            self.sim.advance(self._applied, self._disturbance)
        self._publish_sample(self._origin_ns + self.sim.ticks * self._period_ns)

    def _publish_sample(self, stamp_ns: int) -> None:
        self._message = pack_joint_state(stamp_ns, self.sim.measure(), self._applied)
        if self.lockstep:
            self._clock_message = pack_clock(stamp_ns)
            self._clock_pub.publish(self._clock_message)
            self._waiting = True
        self._sent_at = self._first_sent_at = time.monotonic()
        self.timing.published(self._sent_at)
        self._published += 1
        self._state_pub.publish(self._message)
        self._display.offer(stamp_ns, self._message)

    def _lockstep_watch(self) -> None:
        now = time.monotonic()
        if self._message is None:
            # matched counts, not the graph: an endpoint shows in the graph before it matched
            if (self._state_pub.get_subscription_count() >= self._subscribers_needed
                    and self._command_sub.get_publisher_count() > 0):
                self._ready_since = self._ready_since or now
                if now - self._ready_since >= LOCKSTEP_SETTLE_S:
                    self._pacing = self._progress_sub.get_publisher_count() > 0
                    self._publish_sample(0)
            else:
                self._ready_since = None
            return
        if self._held_stamp is not None:
            if now - self._held_since > PACE_TIMEOUT_S:
                self._pacing = False
                self.get_logger().warning(
                    f'lock-step: no progress from the recorder for {PACE_TIMEOUT_S:g} s; '
                    'going on without pacing (the recording may miss samples)')
                self._release()
            return
        if not self._waiting or now - self._sent_at < RESEND_S:
            return
        if now - self._first_sent_at > 1.0 and now - self._warned_at > 5.0:
            self._warned_at = now
            self.get_logger().warning(
                f'lock-step: no torque_cmd for the sample at t = '
                f'{self.sim.ticks * self.sim.period:g} s for {now - self._first_sent_at:.1f} s; '
                f'publishing it again every {RESEND_S:g} s (are controller and reference '
                'running?)')
        self._clock_pub.publish(self._clock_message)
        self._sent_at = now
        self._published += 1
        self._state_pub.publish(self._message)

    # -- shutdown ---------------------------------------------------------------------
    def timing_summary(self) -> dict:
        return {'mode': 'lockstep' if self.lockstep else 'realtime',
                'sample_rate_hz': 1.0 / self.sim.period, **self.timing.summary()}

    def destroy_node(self) -> None:
        summary = self.timing_summary()
        lat = summary['latency_s']
        if lat['p50'] is not None:
            self.get_logger().info(
                f'loop timing over {summary["samples"]} samples: command latency p50 '
                f'{lat["p50"] * 1e3:.3f} ms, p99 {lat["p99"] * 1e3:.3f} ms, max '
                f'{lat["max"] * 1e3:.3f} ms, misses {summary["miss_fraction"] * 100:.3f} %'
                + ('' if self.lockstep else
                   f'; tick lateness p99 {summary["tick_lateness_s"]["p99"] * 1e3:.3f} ms, max '
                   f'{summary["tick_lateness_s"]["max"] * 1e3:.3f} ms, {summary["overruns"]} '
                   'overruns'))
        if self._report_path:
            with open(self._report_path, 'w') as handle:
                json.dump(summary, handle, indent=1)
        super().destroy_node()


# what `rip launch sim --compose` (rip_bringup.compose) builds in its one process
NODE, CONFIG_ERRORS = PlantNode, (RipSimError,)


def main() -> int:
    return spin_node(names.PLANT_NODE, NODE, CONFIG_ERRORS)


if __name__ == '__main__':
    raise SystemExit(main())
