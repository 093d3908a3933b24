# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""A stand-in for the running graph, for bag tests and the recording benchmark.

    python tests/fake_graph.py --count N [--rate HZ] [--all [--decimate D]] [--subscribers K]

Publishes N messages on each loop topic at HZ (default 1000) on a fixed schedule: sample k
is published at start + k / HZ. joint_states carries stamp = start + k / HZ (ns) and
position [k / HZ, pi], so a reader can tell exactly which samples it has; torque_cmd carries
k * 1e-3, reference the point for time k / HZ. controller/mode (latched) is IDLE before the
first sample, SWING_UP from sample N/2 and BALANCE from sample 3N/4. With --all, also
disturbance and every controller/<diagnostic> at HZ / D (samples k = 0, D, 2D, ...;
carrying k / HZ) and driver/fault (latched, '').
The node (/rip/fake_graph) has parameters rate (HZ), count (N) and phase ('first_half',
set to 'second_half' at sample N/2, which shows on /parameter_events), served from a
background thread.

Before the first sample it waits until every publisher has K subscribers (default 1; 0 to
skip); after the last it waits (at most --ack-timeout s) until they acknowledged. Output
on stdout, one JSON object per line:
    {"event": "start", "start_ns": ...}                   when sample 0 is due
    {"event": "published", "end_ns": ...}                 after the last sample
    {"event": "done", "counts": {topic: n}, "start_ns": ..., "end_ns": ...}
Names, QoS and message construction come from rip_msgs. The loop publishers keep what
rip_msgs.qos.CONTROL_PUB_QOS keeps (200 samples, 0.2 s at 1 kHz), the diagnostics what
DIAGNOSTIC_QOS keeps (100): a subscriber stalled longer than that - e.g. on a loaded machine -
loses samples; --depth D sets another depth for both.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import threading
import time

import rclpy
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, String
from trajectory_msgs.msg import JointTrajectoryPoint

from rip_core import transport
from rip_msgs import convert, names, qos


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--count', type=int, required=True)
    parser.add_argument('--rate', type=float, default=1000.0)
    parser.add_argument('--all', action='store_true')
    parser.add_argument('--decimate', type=int, default=1,
                        help='with --all, publish disturbance and diagnostics every N samples')
    parser.add_argument('--subscribers', type=int, default=1)
    parser.add_argument('--depth', type=int,
                        help='publisher queue depth of the loop and diagnostic topics '
                             '(default: that of rip_msgs.qos)')
    parser.add_argument('--wait-timeout', type=float, default=20.0)
    parser.add_argument('--ack-timeout', type=float, default=5.0,
                        help='at most this long in total for subscribers to acknowledge')
    args = parser.parse_args()

    transport.init()
    node = rclpy.create_node('fake_graph', namespace=names.NAMESPACE)
    node.declare_parameter('rate', args.rate)
    node.declare_parameter('count', args.count)
    node.declare_parameter('phase', 'first_half')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spinning = threading.Event()
    spinning.set()

    def spin() -> None:
        while spinning.is_set():
            executor.spin_once(timeout_sec=0.05)
    services = threading.Thread(target=spin, daemon=True)
    services.start()
    try:
        return publish(node, args)
    finally:
        spinning.clear()
        services.join()
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()


def with_depth(profile: QoSProfile, depth: int | None) -> QoSProfile:
    if depth is None:
        return profile
    return QoSProfile(history=profile.history, depth=depth, reliability=profile.reliability,
                      durability=profile.durability)


def publish(node, args) -> int:
    control = with_depth(qos.CONTROL_PUB_QOS, args.depth)
    joint = node.create_publisher(JointState, names.JOINT_STATES, control)
    torque = node.create_publisher(Float64, names.TORQUE_CMD, control)
    reference = node.create_publisher(JointTrajectoryPoint, names.REFERENCE, control)
    mode = node.create_publisher(String, names.MODE, qos.LATCHED_QOS)
    floats = []
    latched = [mode]
    if args.all:
        floats.append(node.create_publisher(Float64, names.DISTURBANCE, control))
        diagnostic = with_depth(qos.DIAGNOSTIC_QOS, args.depth)
        floats += [node.create_publisher(Float64, names.diagnostic_topic(d), diagnostic)
                   for d in names.DIAGNOSTICS]
        fault = node.create_publisher(String, names.DRIVER_FAULT, qos.LATCHED_QOS)
        fault.publish(convert.make_string(''))
        latched.append(fault)
    counts = {p.topic_name: 0 for p in [joint, torque, reference, *floats, *latched]}
    if args.all:
        counts[fault.topic_name] = 1

    def set_mode(text: str) -> None:
        mode.publish(convert.make_string(text))
        counts[mode.topic_name] += 1

    set_mode('IDLE')
    publishers = [joint, torque, reference, *floats, *latched]
    deadline = time.monotonic() + args.wait_timeout
    while any(p.get_subscription_count() < args.subscribers for p in publishers):
        if time.monotonic() > deadline:
            missing = [p.topic_name for p in publishers
                       if p.get_subscription_count() < args.subscribers]
            print(json.dumps({'event': 'error', 'unmatched': missing}), flush=True)
            return 1
        time.sleep(0.01)

    period_ns = int(round(1e9 / args.rate))
    settle_ns = 300_000_000   # the subscribers may see the match later than we do
    start_ns = time.time_ns() + settle_ns
    start_mono = time.monotonic_ns() + settle_ns
    print(json.dumps({'event': 'start', 'start_ns': start_ns}), flush=True)
    for k in range(args.count):
        delay = (start_mono + k * period_ns - time.monotonic_ns()) / 1e9
        if delay > 0:
            time.sleep(delay)
        t = k * period_ns / 1e9
        joint.publish(convert.make_joint_state(start_ns + k * period_ns,
                                               (t, math.pi, 0.0, 0.0), 0.001 * k))
        torque.publish(convert.make_float(0.001 * k))
        reference.publish(convert.make_reference(t, 0.1 * math.sin(t), 0.1 * math.cos(t),
                                                 -0.1 * math.sin(t)))
        if k % args.decimate == 0:
            for pub in floats:
                pub.publish(convert.make_float(t))
        if k == args.count // 2:
            set_mode('SWING_UP')
            node.set_parameters([Parameter('phase', value='second_half')])
        elif k == 3 * args.count // 4:
            set_mode('BALANCE')
    for topic in (joint.topic_name, torque.topic_name, reference.topic_name):
        counts[topic] = args.count
    for pub in floats:
        counts[pub.topic_name] = len(range(0, args.count, args.decimate))
    end_ns = time.time_ns()
    print(json.dumps({'event': 'published', 'end_ns': end_ns}), flush=True)
    ack_deadline = time.monotonic() + args.ack_timeout
    for pub in publishers:
        pub.wait_for_all_acked(Duration(seconds=max(0.0, ack_deadline - time.monotonic())))
    print(json.dumps({'event': 'done', 'counts': counts, 'start_ns': start_ns,
                      'end_ns': end_ns}), flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
