# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
QoS profiles for the control loop, the latched status topics and the recorder.

Control loop (joint_states, torque_cmd, reference, disturbance):
  RELIABLE - over loopback/shared memory a retransmission costs microseconds, and lock-step
  simulation must never lose the command that releases the next plant step.
  Publishers keep the last 200 samples (0.2 s at 1 kHz, twice the lock-step plant's pacing
  window, rip_sim.plant_node.PACE_WINDOW), so that a recorder whose socket overflowed for a
  moment gets the lost samples again. Not more: when an ACKNACK arrives, a volatile writer
  drops every sample all its readers acknowledged, in one go, in the receiving DDS thread,
  which runs on the loop's CPU; the time that takes grows with the depth, and the plant's
  tick and the controller's answer wait behind it (docs/concepts/realtime.md). Loop
  subscribers keep only the newest one: a controller must act on the current state and a
  plant on the current command, never work through a queue of stale ones. VOLATILE: a late
  joiner gets no old sample.

Status (controller/mode, driver/fault): RELIABLE + TRANSIENT_LOCAL depth 1 ("latched"), so a
node or tool that starts later learns the current mode/fault at once.
"""

from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy)

CONTROL_PUB_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=200,
                             reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.VOLATILE)

CONTROL_SUB_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                             reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.VOLATILE)

LATCHED_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)

# Diagnostics are for plots: the newest value matters to a live view; 1 s at 100 Hz is kept
# for a recorder that stalls for a moment.
DIAGNOSTIC_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                            reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.VOLATILE)

# Lock-step (sim time) subscriptions where every message counts, in order: the controller's
# reference (each sample is paired with the point of its own stamp, and the reference node
# publishes a tick ahead, so two points can be in flight at once) and the reference node's
# /clock (it is off the loop's critical path and may fall a few ticks behind).
PAIRED_SUB_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=64,
                            reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.VOLATILE)

# Observers off the loop (the live view): BEST_EFFORT, newest sample only. A best-effort
# reader matches reliable writers too, and the writers never retransmit to it or wait for
# it, so a slow viewer costs the loop nothing but the copy.
VIEW_SUB_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                          reliability=ReliabilityPolicy.BEST_EFFORT,
                          durability=DurabilityPolicy.VOLATILE)

# The display copy of joint_states (rip_core.display): reliable so that any reader matches,
# newest only (a viewer wants the current sample; a slow reliable reader never holds a
# sample back, KEEP_LAST overwrites it).
DISPLAY_PUB_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                             reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.VOLATILE)

# Latched with history: a late joiner (the recorder) gets every message of a topic that
# publishes a handful of events per run (rip_ident's experiment phases).
EVENTS_LATCHED_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=32,
                                reliability=ReliabilityPolicy.RELIABLE,
                                durability=DurabilityPolicy.TRANSIENT_LOCAL)
