# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The simulated plant node: the Furuta pendulum model behind the rig driver's topics.

Node `plant` in /rip (executable `plant`, or `python -m rip_sim.plant_node`).

  publishes  joint_states  one sensor sample per period T = 1 / sample_rate; stamp = sample
                           time; effort[0] = the arm torque applied over the period that
                           ended at the sample [N m] (0 when the command watchdog tripped)
             _display/joint_states  the same bytes for the first sample of each period of
                           1 / display_copy_rate, for the live view (rip_core.display),
                           published once the sample's answer has arrived (or with the
                           next sample when none came): in the composed set the plant's
                           callbacks share a thread with the controller's, and a copy sent
                           before the answer would delay it
             /clock        lock-step only: the sample time, published before each sample
  subscribes torque_cmd    arm torque [N m] through rip_core.command_guard.CommandGuard:
                           zero-order hold, clamp to +-torque_limit, zero when no command
                           came for command_timeout (the watchdog the rig driver shares)
             disturbance   torque on the pendulum joint [N m] (positive accelerates q2
                           positively), held from the next period until the next message;
                           publish 0 to end a push

Real time (default, class RealTime): a timer at sample_rate. A tick integrates the model
over the periods that elapsed since the last one (several when a tick came late, so model
time stays locked to the wall clock; a tick more than a period late is an "overrun"; the
periods are those of the timer's own grid, rip_sim.loop_timing.TickGrid) with the guard's
output,
then samples and publishes. The command received during a period acts over the whole of it
(the headless loop's zero-order hold); the few hundred microseconds of transport inside a
period are not modelled. Stamps are the start time plus k T.

Lock-step (lockstep:=true, read-only, class LockStep): sample k goes out with /clock = k T
(simulated time from 0), and the plant integrates to k + 1 only when a torque_cmd arrives
after it, which is then taken as the answer to sample k. The whole graph runs on this clock
(use_sim_time:=true in the other nodes), deterministically and as fast as the loop allows,
in the exact ordering of rip_controller.closed_loop. The first sample goes out once
joint_states has lockstep_subscribers matched readers (the controller, and a recorder that
subscribes to joint_states last, once it has matched every other loop topic:
rip_bag.recorder) and our torque_cmd subscription a matched publisher; a sample left
unanswered for RESEND_S seconds (wall time) is published again unchanged - the cure for a
node that joined after the sample had left - and the controller ignores a sample it has
already seen (torque_cmd carries no stamp, so one answer per sample is the protocol).
Because the graph can show the controller's publisher before our subscription has matched
it (the first answer is then lost and the run stalls), the first sample waits until the
condition has held for LOCKSTEP_SETTLE_S. With stop_time > 0 the plant stops after the
command for the last sample before stop_time and the node exits (code 0). Pacing: when
recorder/progress has a publisher at sample 0 (a recorder started for the run,
rip_bag.recorder), the plant holds a sample while more than PACE_WINDOW of its joint_states
are not yet taken by the recorder, and publishes it when the recorder's progress catches
up; a recorder silent for PACE_TIMEOUT_S ends the pacing (warning). The command watchdog
runs on simulated time here: the loop waits for the controller.

Messages: joint_states, /clock and torque_cmd travel as serialized bytes (rip_msgs.cdr's
fixed layouts, rip_msgs.convert's readers): the same messages as the message objects, without
rclpy's per-field conversion (profiled at 1 kHz: the object's construction and conversion
were most of the node's Python time besides the middleware's own).

Timing (both modes): per sample, the latency from publication to the first torque_cmd
after it and before the next sample, the misses, and the tick lateness
(rip_sim.loop_timing), from timing_warmup s after the first command to the stop signal;
logged at shutdown and written as JSON to `timing_report` if set.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.task import Future
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Int64

from rip_core.command_guard import CommandGuard
from rip_core.display import PARAMETER as DISPLAY_PARAMETER, DisplayCopy, DisplayCopyParams
from rip_core.errors import RipCoreError
from rip_core.params import accept, declare, names_of, param, reject, specs, values
from rip_core.runtime import spin_node
from rip_core.scheduling import LoopScheduling, LoopStage
from rip_model.errors import ModelError
from rip_model.effects import PlantEffects
from rip_model.params import PlantParams
from rip_model.pushes import PushParams
from rip_msgs import names
from rip_msgs.cdr import pack_clock, pack_joint_state
from rip_msgs.convert import ConversionError, float_from_cdr
from rip_msgs.qos import CONTROL_PUB_QOS, CONTROL_SUB_QOS
from rip_sim.loop_timing import LoopTiming, TickGrid
from rip_sim.plant import PlantSimulator
from rip_sim.sensors import SensorParams

RESEND_S = 0.2          # lock-step: publish an unanswered sample again after this [s, wall]
PACE_WINDOW = 100       # lock-step: samples the plant may run ahead of a pacing recorder
PACE_TIMEOUT_S = 10.0   # ... held this long without progress: stop pacing [s, wall]
LOCKSTEP_SETTLE_S = 0.5  # lock-step: how long the peers must be in the graph before sample 0 [s]
START_POLL_S = 0.02     # lock-step: how often to look for the controller before starting [s]


@dataclass(frozen=True)
class PlantNodeParams:
    """The plant node's parameters beside the model's (PlantParams) and the sensors'."""

    plant_dt: float = param(0.001, 'RK4 step; 1/sample_rate must be a whole multiple', 's',
                            1e-6, 1.0, read_only=True)
    initial_state: tuple = param((0.0, math.pi, 0.0, 0.0), 'start state [q1, q2, dq1, dq2]; '
                                 'q2 = pi hangs', 'rad, rad, rad/s, rad/s', read_only=True)
    torque_limit: float = param(1.0, 'motor torque limit: commands clamp to +-this', 'N m',
                                0.0, 100.0)
    command_timeout: float = param(0.02, 'watchdog: zero torque when no torque_cmd came for '
                                   'this long', 's', 0.0, 10.0)
    lockstep: bool = param(False, 'true: advance one sample per command and publish /clock '
                           '(use_sim_time:=true in the other nodes)', read_only=True)
    lockstep_subscribers: int = param(1, 'lock-step: publish the first sample once '
                                      'joint_states has this many subscribers (the controller, '
                                      'plus e.g. a recorder that must not miss the start)', '1',
                                      1, 1000, read_only=True)
    stop_time: float = param(0.0, 'lock-step: stop and exit at this simulated time; 0 = run '
                             'until stopped', 's', 0.0, None, read_only=True)
    timing_warmup: float = param(1.0, 'loop timing counts from this long after the first '
                                 'torque_cmd', 's', 0.0, None, read_only=True)
    timing_report: str = param('', 'file to write the loop timing summary to at shutdown '
                               '(JSON); empty = log only', read_only=True)


SPECS = {**specs(PlantParams), **specs(PlantEffects), **specs(PushParams),
         **specs(SensorParams), **specs(PlantNodeParams),
         **specs(DisplayCopyParams), **specs(LoopScheduling)}
_LIVE = tuple(name for name, spec in SPECS.items() if not spec.read_only)


class PlantNode(Node):
    """Wires PlantSimulator, CommandGuard and LoopTiming to the topics; no physics here."""

    def __init__(self) -> None:
        super().__init__(names.PLANT_NODE, namespace=names.NAMESPACE)
        p = declare(self, SPECS)
        sensors = SensorParams(**{k: p[k] for k in names_of(SensorParams)})
        plant, effects, limits = _live_settings(p)
        pushes = PushParams(**{k: p[k] for k in names_of(PushParams)})
        self.sim = PlantSimulator(plant, sensors, p['initial_state'], p['plant_dt'], effects,
                                  pushes)
        self.guard = CommandGuard(*limits)
        self.timing = LoopTiming(p['timing_warmup'])
        self._report_path = p['timing_report']
        self.done = Future()
        self.disturbance = 0.0
        self.applied = 0.0              # the torque over the period that ends at the next sample
        self.message: bytes | None = None   # the latest joint_states, serialized
        self.published = 0              # joint_states publications (= its sequence number)
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

        self.state_pub = self.create_publisher(JointState, names.JOINT_STATES, CONTROL_PUB_QOS)
        self.display = DisplayCopy(self, p[DISPLAY_PARAMETER])
        self._display_due: bytes | None = None   # the display copy waiting for its answer
        self.command_sub = self.create_subscription(Float64, names.TORQUE_CMD,
                                                    self._on_command, CONTROL_SUB_QOS, raw=True)
        self.create_subscription(Float64, names.DISTURBANCE, self._on_disturbance,
                                 CONTROL_SUB_QOS)
        # the one place the mode is chosen; all that differs between the two is in its class
        self.mode = (LockStep(self, p['lockstep_subscribers'], p['stop_time']) if p['lockstep']
                     else RealTime(self))
        self.get_logger().info(
            f'{self.mode.LABEL} at {sensors.sample_rate:g} Hz, '
            f'RK4 {self.sim.substeps} x {self.sim.period / self.sim.substeps:g} s per sample, '
            f'torque limit {self.guard.torque_limit:g} N m, command timeout '
            f'{self.guard.timeout_s:g} s')

    # -- parameters -------------------------------------------------------------------
    def _validate_parameters(self, parameters):
        try:
            _live_settings({**values(self.get_parameters(_LIVE)), **values(parameters)})
        except (ModelError, RipCoreError) as exc:
            return reject(exc)
        return accept()

    def _apply_parameters(self, parameters) -> None:
        plant, effects, limits = _live_settings(values(self.get_parameters(_LIVE)))
        self.sim.set_model(plant, effects)
        self.guard.set_limits(*limits)

    # -- inputs -----------------------------------------------------------------------
    def _on_disturbance(self, msg: Float64) -> None:
        if math.isfinite(msg.data):
            self.disturbance = msg.data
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
        self._publish_display_copy()
        self.mode.command(torque, now)

    # -- sampling ---------------------------------------------------------------------
    def publish_sample(self, stamp_ns: int) -> None:
        """Sample the model, publish joint_states stamped `stamp_ns` (the mode's /clock first)."""
        self.message = pack_joint_state(stamp_ns, self.sim.measure(), self.applied)
        sent_at = self.mode.sending(stamp_ns)
        self.timing.published(sent_at)
        self.published += 1
        self._publish_display_copy()   # the previous sample's, when its answer never came
        self.state_pub.publish(self.message)
        if self.display.due(stamp_ns):
            self._display_due = self.message

    def _publish_display_copy(self) -> None:
        if self._display_due is not None:
            self.display.publish(self._display_due)
            self._display_due = None

    # -- shutdown ---------------------------------------------------------------------
    def stopping(self) -> None:
        """End the loop's timing: the stop signal came (rip_core.runtime)."""
        self.timing.close()

    def timing_summary(self) -> dict:
        return {'mode': self.mode.KIND, 'sample_rate_hz': 1.0 / self.sim.period,
                **self.timing.summary()}

    def finish(self) -> None:
        """Log the loop timing and write `timing_report` (rip_core.runtime, before destroy)."""
        summary = self.timing_summary()
        lat = summary['latency_s']
        if lat['p50'] is not None:
            self.get_logger().info(
                f'loop timing over {summary["samples"]} samples: command latency p50 '
                f'{lat["p50"] * 1e3:.3f} ms, p99 {lat["p99"] * 1e3:.3f} ms, max '
                f'{lat["max"] * 1e3:.3f} ms, misses {summary["miss_fraction"] * 100:.3f} %'
                + self.mode.timing_tail(summary))
        if self._report_path:
            with open(self._report_path, 'w') as handle:
                json.dump(summary, handle, indent=1)


class RealTime:
    """Real-time mode (module doc): a timer at sample_rate keeps model time on the wall clock."""

    KIND, LABEL = 'realtime', 'real-time'

    def __init__(self, node: PlantNode) -> None:
        self.node = node
        self._grid: TickGrid | None = None
        self._origin_ns = 0
        self._timer = node.create_timer(node.sim.period, self._on_tick,
                                        clock=Clock(clock_type=ClockType.STEADY_TIME))

    def command(self, torque: float, now: float) -> None:
        self.node.guard.command(torque, now)

    def sending(self, stamp_ns: int) -> float:
        """Return the monotonic send time of the sample about to be published."""
        return time.monotonic()

    def timing_tail(self, summary: dict) -> str:
        return (f'; tick lateness p99 {summary["tick_lateness_s"]["p99"] * 1e3:.3f} ms, max '
                f'{summary["tick_lateness_s"]["max"] * 1e3:.3f} ms, {summary["overruns"]} '
                'overruns')

    def _on_tick(self) -> None:
        node, sim = self.node, self.node.sim
        now = time.monotonic()   # the steady clock of the timer
        next_due = now + self._timer.time_until_next_call() * 1e-9
        if self._grid is None:
            self._grid = TickGrid(sim.period, next_due)
            self._origin_ns = node.get_clock().now().nanoseconds
            node.publish_sample(self._origin_ns)
            return
        behind = self._grid.slot(next_due) - sim.ticks
        if behind <= 0:
            return
        node.timing.tick(self._grid.lateness(sim.ticks + 1, now), behind - 1)
        node.applied = node.guard.output(now)
        for _ in range(behind):
            sim.advance(node.applied, node.disturbance)
        node.publish_sample(self._origin_ns + sim.ticks * sim.period_ns)


class LockStep:
    """Lock-step mode (module doc): one sample per answer, /clock, start gate, resend, pacing."""

    KIND, LABEL = 'lockstep', 'lock-step'

    def __init__(self, node: PlantNode, subscribers_needed: int, stop_time: float) -> None:
        self.node = node
        self._subscribers_needed = subscribers_needed
        self._stop_tick = round(stop_time / node.sim.period) if stop_time > 0.0 else None
        self._clock_message: bytes | None = None    # the latest sample's /clock, serialized
        self._sent_at = self._first_sent_at = 0.0
        self._waiting = False
        self._ready_since: float | None = None   # monotonic time the lock-step peers appeared
        self._warned_at = 0.0
        self._recorded = 0              # joint_states the pacing recorder has taken
        self._pacing = False
        self._held_stamp: int | None = None
        self._held_since = 0.0
        self._clock_pub = node.create_publisher(ClockMsg, names.CLOCK, CONTROL_PUB_QOS)
        self._progress_sub = node.create_subscription(
            Int64, names.RECORDER_PROGRESS, self._on_progress, CONTROL_SUB_QOS)
        node.create_timer(START_POLL_S, self._watch, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def command(self, torque: float, now: float) -> None:
        """Take `torque` as the answer to the sample out, advance one sample, publish it."""
        if not self._waiting:
            return
        node, sim = self.node, self.node.sim
        t = sim.ticks * sim.period
        node.guard.command(torque, t)
        self._waiting = False
        if self._stop_tick is not None and sim.ticks + 1 >= self._stop_tick:
            node.get_logger().info(f'lock-step reached stop_time at t = {t + sim.period:g} s')
            node.done.set_result(True)
            return
        node.applied = node.guard.output(t)
        sim.advance(node.applied, node.disturbance)
        if self._pacing and node.published - self._recorded >= PACE_WINDOW:
            self._held_stamp, self._held_since = sim.ticks * sim.period_ns, now
            return
        node.publish_sample(sim.ticks * sim.period_ns)

    def sending(self, stamp_ns: int) -> float:
        """Publish /clock for the sample about to be published; return its send time."""
        self._clock_message = pack_clock(stamp_ns)
        self._clock_pub.publish(self._clock_message)
        self._waiting = True
        self._sent_at = self._first_sent_at = time.monotonic()
        return self._sent_at

    def timing_tail(self, summary: dict) -> str:
        return ''

    def _on_progress(self, msg: Int64) -> None:
        self._recorded = msg.data
        if self._held_stamp is not None and self.node.published - self._recorded < PACE_WINDOW:
            self._release()

    def _release(self) -> None:
        stamp, self._held_stamp = self._held_stamp, None
        self.node.publish_sample(stamp)

    def _watch(self) -> None:
        node = self.node
        now = time.monotonic()
        if node.message is None:
            # matched counts, not the graph: an endpoint shows in the graph before it matched
            if (node.state_pub.get_subscription_count() >= self._subscribers_needed
                    and node.command_sub.get_publisher_count() > 0):
                self._ready_since = self._ready_since or now
                if now - self._ready_since >= LOCKSTEP_SETTLE_S:
                    self._pacing = self._progress_sub.get_publisher_count() > 0
                    node.publish_sample(0)
            else:
                self._ready_since = None
            return
        if self._held_stamp is not None:
            if now - self._held_since > PACE_TIMEOUT_S:
                self._pacing = False
                node.get_logger().warning(
                    f'lock-step: no progress from the recorder for {PACE_TIMEOUT_S:g} s; '
                    'going on without pacing (the recording may miss samples)')
                self._release()
            return
        if not self._waiting or now - self._sent_at < RESEND_S:
            return
        if now - self._first_sent_at > 1.0 and now - self._warned_at > 5.0:
            self._warned_at = now
            node.get_logger().warning(
                f'lock-step: no torque_cmd for the sample at t = '
                f'{node.sim.ticks * node.sim.period:g} s for {now - self._first_sent_at:.1f} s; '
                f'publishing it again every {RESEND_S:g} s (are controller and reference '
                'running?)')
        self._clock_pub.publish(self._clock_message)
        self._sent_at = now
        node.published += 1
        node.state_pub.publish(node.message)


def _live_settings(p: dict) -> tuple[PlantParams, PlantEffects, tuple[float, float]]:
    """Return the model, its effects, the guard's (timeout, limit); raise if invalid."""
    limits = (p['command_timeout'], p['torque_limit'])
    CommandGuard(*limits)  # validates them
    return (PlantParams(**{k: p[k] for k in names_of(PlantParams)}),
            PlantEffects(**{k: p[k] for k in names_of(PlantEffects)}), limits)


# what `rip launch sim --compose` (rip_bringup.compose) builds in its one process
NODE, NAME, CONFIG_ERRORS = PlantNode, names.PLANT_NODE, (ModelError, RipCoreError)
STAGE = LoopStage.SAMPLE   # its place in the loop: rip_core.scheduling.LoopStage


def main() -> int:
    return spin_node(names.PLANT_NODE, NODE, CONFIG_ERRORS, stage=STAGE)


if __name__ == '__main__':
    raise SystemExit(main())
