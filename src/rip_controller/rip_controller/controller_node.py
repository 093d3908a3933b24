# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The controller node: the supervisor (swing-up, adaptive or exact balance law, safety).

Node `controller` in /rip (executable `controller`, or `python -m rip_controller.controller_node`).

  subscribes joint_states     one control step per new sample (stamp newer than the last);
                              effort[0] is the torque applied over the last period, which
                              gates the adaptation (rip_controller.supervisor)
             reference        the arm reference, see "Timing"
             driver/fault     a fault of the rig driver puts the controller in SAFE at once
                              (zero torque); torque flows again only after controller/reset,
                              whatever the driver does meanwhile. The faults that clear
                              themselves (names.SELF_CLEARING_FAULT_PREFIXES: the watchdog's
                              when commands flow, the driver's lifecycle while it is not
                              active) are not acted on
  publishes  torque_cmd       arm torque [N m] for each sample (0 in IDLE and SAFE)
             controller/mode  IDLE, SWING_UP, BALANCE, SAFE; latched, on change; every
                              transition is logged with its reason
             controller/<d>   the diagnostics of rip_msgs.names.DIAGNOSTICS at
                              diagnostics_rate (decimated by sample time); y, e1, e2, F_hat,
                              G_hat are NaN outside BALANCE
             _display/diagnostics  the same seven of the first control step of each period
                              of 1 / display_copy_rate in one message (stamp first), for the
                              live view (rip_core.display, rip_msgs.cdr.DISPLAY_DIAGNOSTICS)
  services   controller/reset (std_srvs/Trigger) weights back to W0, mode IDLE from any mode
                              (SAFE included); with autostart the next sample starts swing-up
             controller/start (std_srvs/Trigger) IDLE -> SWING_UP when autostart is off

Timing: the supervisor's time is the sample stamp [s]; dt of the adaptation is the stamp
difference to the previous sample (the plant's model time step; 0 for the very first
sample, which therefore adapts nothing). Real time: the latest reference point, carried
forward to the sample along its own derivatives by the time from its arrival to the
sample's (rip_controller.carry.carry_reference: the reference node publishes at a rate of its
own, below the loop's; a zero reference until the first point arrives). Sim time
(use_sim_time:=true, lock-step): the reference node publishes points for the /clock times
(one tick ahead), the last REFERENCE_BUFFER are kept here, and a sample waits until the
point for its own stamp has arrived - so sample k meets q_d(t_k) exactly as in the headless
loop, whichever of the two messages comes first.

Staleness: no new joint_states for stale_timeout (the steady clock in real time, immune to
steps of the system clock; simulated time under use_sim_time, where the graph simply pauses
together), seen by two checks in a row
STALE_CHECK_S apart (the second after anything that queued up while this process itself
was descheduled has been delivered), puts the supervisor in SAFE through
fault() (torque 0; re-arm with controller/reset), with the reason in the transition.

Parameters: every field of ControllerParams under its own name (the nominal model as
model.P1 ... model.P7), plus ControllerNodeParams and display_copy_rate (rip_core.display,
live). The on-set callback builds the candidate ControllerParams with `with_values` and
refuses it with the GainError reason (non-finite, out of range, condition (18), wrong
type); the post-set callback hands an accepted set to the supervisor, where it takes effect
at the next control step. Read-only (fixed at start,
since changing them re-initialises or refits the networks mid-run, a stall of tens of
milliseconds): hidden_neurons, nn_seed, weight_init, law and the model.
"""

from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray, String
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectoryPoint

from rip_controller.carry import carry_reference
from rip_controller.errors import GainError, RipControllerError
from rip_controller.gains import ControllerParams
from rip_controller.supervisor import Controller, Mode, warm_up
from rip_core.display import PARAMETER as DISPLAY_PARAMETER, DisplayCopy, DisplayCopyParams
from rip_core.params import accept, declare, names_of, param, reject, specs, values
from rip_core.runtime import after_queued, spin_node
from rip_core.scheduling import LoopScheduling, LoopStage
from rip_msgs import names
from rip_msgs.cdr import pack_display_diagnostics, pack_float64
from rip_msgs.convert import (ConversionError, joint_state_from_cdr, make_string,
                              reference_from_cdr)
from rip_msgs.qos import (CONTROL_PUB_QOS, CONTROL_SUB_QOS, DIAGNOSTIC_QOS, LATCHED_QOS,
                          PAIRED_SUB_QOS)

STALE_CHECK_S = 0.005       # how often staleness is checked [s, wall]
ZERO_REFERENCE = (0.0, 0.0, 0.0)
REFERENCE_BUFFER = PAIRED_SUB_QOS.depth  # sim time: points kept for pairing with samples
RATE_CHECK_SAMPLES = 200    # sample intervals per check of the observed rate
RATE_TOLERANCE = 0.2        # relative difference to control_rate that earns a warning


@dataclass(frozen=True)
class ControllerNodeParams:
    """The controller node's parameters beside ControllerParams."""

    stale_timeout: float = param(0.05, 'SAFE when no joint_states came for this long', 's',
                                 0.001, 10.0)
    diagnostics_rate: float = param(100.0, 'rate of the controller/<d> diagnostics', 'Hz', 0.01,
                                    100000.0)
    autostart: bool = param(True, 'start swing-up on the first sample and after a reset')


_GAINS = tuple(specs(ControllerParams))
SPECS = {**specs(ControllerParams), **specs(ControllerNodeParams), **specs(DisplayCopyParams),
         **specs(LoopScheduling)}
_NODE = names_of(ControllerNodeParams)
_NO_LAW = (math.nan,) * 5   # y, e1, e2, F_hat, G_hat outside BALANCE


class ControllerNode(Node):
    """Wires Controller (rip_controller.supervisor) to the topics; no control law here."""

    def __init__(self) -> None:
        super().__init__(names.CONTROLLER_NODE, namespace=names.NAMESPACE)
        p = declare(self, SPECS)
        params = ControllerParams().with_values(**{k: p[k] for k in _GAINS})
        self.controller = Controller(params, autostart=p['autostart'])
        warm_up(params)
        self.stale_timeout_ns = round(p['stale_timeout'] * 1e9)
        self.diagnostics_period_ns = round(1e9 / p['diagnostics_rate'])
        self.sim_time = bool(self.get_parameter('use_sim_time').value)
        # arrival times [ns] of samples and reference points, compared only with each other
        # (staleness, the reference carry): the node's simulated clock under use_sim_time,
        # else the steady clock, read per sample without building rclpy Time objects
        self._now_ns = self._ros_now_ns if self.sim_time else time.monotonic_ns
        self._next_params: ControllerParams | None = None   # applied at the next step
        self._references: deque[tuple[int, tuple]] = deque(maxlen=REFERENCE_BUFFER)
        self._latest: tuple[int, tuple] | None = None   # real time: (arrival ns, point)
        self._pending: tuple[int, tuple, float] | None = None
        self._last_stamp: int | None = None
        self._last_received_ns: int | None = None
        self._stale_suspect = False
        self._next_diagnostics = 0
        self._dts: deque[float] = deque(maxlen=RATE_CHECK_SAMPLES)
        self._rate_warned = False
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

        self._torque_pub = self.create_publisher(Float64, names.TORQUE_CMD, CONTROL_PUB_QOS)
        self._mode_pub = self.create_publisher(String, names.MODE, LATCHED_QOS)
        self._diag_pubs = {d: self.create_publisher(Float64, names.diagnostic_topic(d),
                                                    DIAGNOSTIC_QOS) for d in names.DIAGNOSTICS}
        self.display = DisplayCopy(self, p[DISPLAY_PARAMETER], Float64MultiArray,
                                   names.DISPLAY_DIAGNOSTICS)
        self.create_subscription(JointState, names.JOINT_STATES, self._on_state, CONTROL_SUB_QOS,
                                 raw=True)
        self.create_subscription(String, names.DRIVER_FAULT, self._on_driver_fault, LATCHED_QOS)
        self.create_subscription(JointTrajectoryPoint, names.REFERENCE, self._on_reference,
                                 PAIRED_SUB_QOS if self.sim_time else CONTROL_SUB_QOS, raw=True)
        self.create_service(Trigger, names.CONTROLLER_RESET, self._on_reset)
        self.create_service(Trigger, names.CONTROLLER_START, self._on_start)
        self.create_timer(STALE_CHECK_S, self._check_stale,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._mode_pub.publish(make_string(self.controller.mode.value))
        self.get_logger().info(
            f'{params.law} balance law, autostart {"on" if p["autostart"] else "off"}, '
            'reference ' + ('paired by stamp (sim time)' if self.sim_time
                            else 'latest, carried to each sample'))

    # -- inputs -----------------------------------------------------------------------
    def _on_state(self, raw: bytes) -> None:
        try:
            stamp, state, applied = joint_state_from_cdr(raw)
        except ConversionError as exc:
            self.get_logger().warning(f'ignored joint_states: {exc}', throttle_duration_sec=1.0)
            return
        newest = self._pending[0] if self._pending is not None else self._last_stamp
        if newest is not None and stamp <= newest:
            return  # already seen (a lock-step resend) or out of order
        self._last_received_ns = self._now_ns()
        reference = self._reference_for(stamp)
        if reference is None:
            self._pending = (stamp, state, applied)
            return
        self._control(stamp, state, applied, reference)

    def _on_reference(self, raw: bytes) -> None:
        try:
            point = reference_from_cdr(raw)
        except ConversionError as exc:
            self.get_logger().warning(f'ignored reference: {exc}', throttle_duration_sec=1.0)
            return
        if not self.sim_time:
            self._latest = (self._now_ns(), point[1])
            return
        self._references.append(point)
        if self._pending is not None:
            reference = self._reference_for(self._pending[0])
            if reference is not None:
                (stamp, state, applied), self._pending = self._pending, None
                self._control(stamp, state, applied, reference)

    def _reference_for(self, stamp: int) -> tuple | None:
        """
        Real time: the latest point carried forward to the sample's arrival.

        Sim time: the point for `stamp`, None while it has not arrived (the nearest one if the
        reference has already moved past it).
        """
        if not self.sim_time:
            if self._latest is None:
                return ZERO_REFERENCE
            arrived_ns, reference = self._latest
            return carry_reference(reference, self._last_received_ns - arrived_ns)
        for ns, reference in reversed(self._references):
            if abs(ns - stamp) <= names.MATCH_TOLERANCE_NS:
                return reference
        if self._references and self._references[-1][0] > stamp:
            return min(self._references, key=lambda r: abs(r[0] - stamp))[1]
        return None

    # -- control step -----------------------------------------------------------------
    def _on_driver_fault(self, msg: String) -> None:
        if msg.data and not msg.data.startswith(names.SELF_CLEARING_FAULT_PREFIXES):
            transitions = self.controller.fault(self._now_s(), f'driver fault: {msg.data}')
            self._torque_pub.publish(pack_float64(0.0))
            self._report(transitions)

    def _control(self, stamp: int, state, applied: float, reference) -> None:
        if self._next_params is not None:
            self.controller.set_params(self._next_params)
            self._next_params = None
        dt = 0.0 if self._last_stamp is None else (stamp - self._last_stamp) / 1e9
        self._last_stamp = stamp
        self._check_rate(dt)
        out = self.controller.step(stamp / 1e9, state, reference, dt, applied)
        self._torque_pub.publish(pack_float64(out.torque))
        self._report(out.transitions)
        diagnostics = stamp >= self._next_diagnostics
        display = self.display.due(stamp)
        if not (diagnostics or display):
            return
        if diagnostics:
            self._next_diagnostics = stamp + self.diagnostics_period_ns
        law = out.law
        values = (*((law.y, law.e1, law.e2, law.F_hat, law.G_hat) if law is not None
                    else _NO_LAW), *out.weight_norms)
        # after the torque's arrival at a composed plant: eight publishes would delay it
        after_queued(self, self._publish_diagnostics, stamp, values, diagnostics, display)

    def _publish_diagnostics(self, stamp: int, values: tuple, diagnostics: bool,
                             display: bool) -> None:
        if diagnostics:
            for name, value in zip(names.DIAGNOSTICS, values, strict=True):
                self._diag_pubs[name].publish(pack_float64(value))
        if display:
            self.display.publish(pack_display_diagnostics(stamp, values))

    def _check_rate(self, dt: float) -> None:
        """Warn (once per mismatch) when samples arrive at another rate than control_rate."""
        if dt <= 0.0:
            return
        self._dts.append(dt)
        if len(self._dts) < self._dts.maxlen:
            return
        observed = 1.0 / sorted(self._dts)[len(self._dts) // 2]
        rate = self.controller.params.control_rate
        mismatch = abs(observed / rate - 1.0) > RATE_TOLERANCE
        if mismatch and not self._rate_warned:
            self.get_logger().warning(
                f'samples arrive at {observed:.4g} Hz but control_rate is {rate:g} Hz: the LQR '
                f'catch, the dt bound and the gain checks assume control_rate; set '
                f'controller.control_rate to the plant or driver sample_rate')
        self._rate_warned = mismatch
        self._dts.clear()

    def _report(self, transitions) -> None:
        for tr in transitions:
            self.get_logger().info(f'{tr.source.value} -> {tr.target.value} at t = '
                                   f'{tr.time:.3f} s: {tr.reason}')
            if tr.source is Mode.BALANCE and tr.target is not Mode.BALANCE:
                self.get_logger().info(
                    'pendulum zero offset estimated while balanced: '
                    f'{self.controller.pendulum_zero_offset:+.4f} rad (pendulum_offset '
                    'starts the estimate there)')
        if transitions:
            self._mode_pub.publish(make_string(self.controller.mode.value))

    def _ros_now_ns(self) -> int:
        return self.get_clock().now().nanoseconds

    def _now_s(self) -> float:
        return (self._last_stamp or 0) / 1e9

    def _check_stale(self) -> None:
        if self._last_received_ns is None or self.controller.mode is Mode.SAFE:
            return
        age = self._now_ns() - self._last_received_ns
        if age <= self.stale_timeout_ns:
            self._stale_suspect = False
            return
        if not self._stale_suspect:  # once more after the samples queued during a stall
            self._stale_suspect = True  # of this process itself have been delivered
            return
        transitions = self.controller.fault(
            self._now_s(), f'stale state: no joint_states for {age / 1e6:.0f} ms '
                           f'(stale_timeout {self.stale_timeout_ns / 1e6:g} ms)')
        self._torque_pub.publish(pack_float64(0.0))
        self._report(transitions)

    # -- services ---------------------------------------------------------------------
    def _on_reset(self, request, response):
        before = self.controller.mode
        self._report(self.controller.reset(self._now_s()))
        response.success = True
        response.message = f'weights reset to W0; {before.value} -> {self.controller.mode.value}'
        return response

    def _on_start(self, request, response):
        transitions = self.controller.start(self._now_s())
        self._report(transitions)
        response.success = bool(transitions)
        response.message = ('started swing-up' if transitions else
                            f'not started: mode is {self.controller.mode.value}, not IDLE')
        return response

    # -- parameters -------------------------------------------------------------------
    def _validate_parameters(self, parameters):
        changes = {k: v for k, v in values(parameters).items() if k in _GAINS}
        if changes:
            try:
                self._gains(changes)
            except GainError as exc:
                return reject(exc)
        return accept()

    def _apply_parameters(self, parameters) -> None:
        changes = values(parameters)
        if any(name in _GAINS for name in changes):
            self._next_params = self._gains({})
        p = values(self.get_parameters(_NODE))
        self.stale_timeout_ns = round(p['stale_timeout'] * 1e9)
        self.diagnostics_period_ns = round(1e9 / p['diagnostics_rate'])
        self.controller.autostart = p['autostart']

    def _gains(self, changes: dict) -> ControllerParams:
        """Return ControllerParams of the node's values with `changes`; GainError if refused."""
        return self.controller.params.with_values(
            **{**values(self.get_parameters(_GAINS)), **changes})


# what `rip launch sim --compose` (rip_bringup.compose) builds in its one process
NODE, NAME, CONFIG_ERRORS = ControllerNode, names.CONTROLLER_NODE, (RipControllerError,)
STAGE = LoopStage.ANSWER   # its place in the loop: rip_core.scheduling.LoopStage


def main() -> int:
    return spin_node(names.CONTROLLER_NODE, NODE, CONFIG_ERRORS, stage=STAGE)


if __name__ == '__main__':
    raise SystemExit(main())
