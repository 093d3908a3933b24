# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The live node: the stack's topics served to the Foxglove app over its WebSocket protocol.

Node `live` in /rip (executable `live`, or `python -m rip_live.live_node`); started by
`rip launch sim|rig --live` and `rip bag play BAG --live`, in its own process.

  subscribes  _display/joint_states, _display/diagnostics (the display copies of
              joint_states and of the controller's diagnostics: rip_core.display),
              reference, controller/mode (best effort, newest only:
              rip_msgs.qos.VIEW_SUB_QOS; the mode latched), through its helper node
              _live_sampler
  serves      ws://ADDRESS:PORT (foxglove-sdk, subprotocol foxglove.sdk.v1) with channels
              /rip/live/scene                 foxglove.SceneUpdate: the rig in 3D (rip_live.scene)
              /rip/joint_states, /rip/reference, /rip/controller/mode,
              /rip/controller/{y,e1,e2,F_hat,G_hat,Wf_norm,Wg_norm}
                                              JSON mirrors of the ROS messages (rip_live.views)

Display rate: the subscriptions (best effort, KEEP_LAST 1) belong to a second node,
`_live_sampler` (hidden), that no executor spins; a steady-clock timer at `display_rate` takes the
newest message of each topic that arrived since the last tick and sends it. The messages in
between are overwritten inside DDS and cost no Python. No 1 kHz topic is taken: one costs
the process CPU just for DDS delivering every sample (the unspun
subscription does not stop that) and its writer one more reader on the loop's critical
path. So the state comes from the display copy the plant, the driver or the bag player
publish at their display_copy_rate (60 Hz by default: every 30 Hz tick has a sample at most
17 ms old), and goes out on the view's /rip/joint_states channel as the sample it is; and
torque_cmd is not taken: the torque the view shows is the applied one, joint_states' effort,
of the sample the scene is posed from (the layout's commanded line is drawn from a bag
opened in Foxglove). Nor are the seven 100 Hz controller/<d> topics: the controller (or the
bag player) publishes all seven of one control step in one display copy at its own
display_copy_rate, and the view sends them on, each on the channel of its own topic
(/rip/controller/y ...), as the Float64 that topic carries. A taken message stays
serialized: the
few numbers the view sends on are read from its bytes (rip_msgs.cdr), which costs a tenth
of rclpy building the message object. The scene and joint_states go out
together from the same sample, the entity's timestamp being the sample's stamp; the mode
goes out on a change and once a second. The node needs no sim time (it keeps the stamps).
It publishes nothing on ROS and its server advertises neither client publishing nor
services, so no client can send a torque.

Tuning (`params:=true`, `rip launch --live-params`): the view's parameter panel shows the
controller's and the reference's parameters as NODE.PARAM and sets them through the nodes'
own set_parameters services (rclpy AsyncParameterClient); the node's range and on-set
callback decide. A refused value is answered with the value the node kept and a warning
status carrying the node's reason. A change made anywhere else (`rip param set`, `ros2
param set`, another client) reaches the clients subscribed to that parameter from the
nodes' /parameter_events. A request for a node that has gone is answered at once with a
status that says so; one for a node the view has not yet discovered (its first seconds,
on a loaded machine) waits for it up to DISCOVERY_S first. Without
`params` the Parameters capability is not advertised (`rip bag play` refuses
--live-params: a replay has nothing to tune). On the stop signal the bridge answers no more
requests, and a request still waiting for a node returns at once without touching the
server, which is then stopped.

Binding: `address` must be loopback unless `allow_remote` is true (rip_live.bind); tuning
(`params`) on such an address needs `params_remote` too: the protocol has no authentication.
The safe way to tune from another machine is an SSH tunnel to a loopback view. A refused
address is one line on stderr and exit code 2. Every change set through the view is logged
with the id of the client that made it (the server knows a client by that id only).
"""

from __future__ import annotations

import re
import threading
import time
from dataclasses import dataclass

import foxglove
from foxglove.channels import SceneUpdateChannel
from foxglove.messages import (Color, CubePrimitive, CylinderPrimitive, Pose, Quaternion,
                               SceneEntity, SceneUpdate, Timestamp, Vector3)
from foxglove.websocket import Capability, ServerListener, StatusLevel
from rcl_interfaces.msg import ParameterEvent
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter as RosParameter
from rclpy.parameter import parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, String
from trajectory_msgs.msg import JointTrajectoryPoint

from rip_core.params import declare, param, specs
from rip_core.runtime import spin_node
from rip_live import views
from rip_live.bind import DEFAULT_ADDRESS, DEFAULT_PORT, check_bind
from rip_live.errors import CdrError, LiveViewError, ServeError, UnknownParameterName
from rip_live.scene import default_geometry, scene_primitives
from rip_live.tuning import TUNABLE_NODES, group_by_node, split_name, view_name
from rip_msgs import cdr, names
from rip_msgs.convert import ConversionError, joint_fields_to_tuple, reference_fields_to_tuple
from rip_msgs.qos import LATCHED_QOS, VIEW_SUB_QOS

FRAME = 'world'
MODE_REPEAT_S = 1.0          # the mode is sent again this often, for clients that join late
# The line the node logs once it serves: its address and port, read by launchers and tests
SERVING_PREFIX = 'serving the live view on ws://'
SERVING = re.compile(re.escape(SERVING_PREFIX) + r'(?P<address>[0-9.]+):(?P<port>\d+)')
SERVICE_TIMEOUT_S = 2.0      # a parameter service call from the view waits this long
DISCOVERY_S = 10.0           # a tunable node not yet discovered is waited for this long


@dataclass(frozen=True)
class LiveParams:
    """The live view's parameters, all read-only (fixed when the server starts)."""

    address: str = param(DEFAULT_ADDRESS, 'address the WebSocket server binds to; anything but '
                         'loopback needs allow_remote', read_only=True)
    port: int = param(DEFAULT_PORT, 'WebSocket port (0 = any free port)', '1', 0, 65535,
                      read_only=True)
    allow_remote: bool = param(False, 'permit a non-loopback address (rip launch --live-bind)',
                               read_only=True)
    params: bool = param(False, 'offer the controller and reference parameters to the view for '
                         'live tuning (rip launch --live-params)', read_only=True)
    params_remote: bool = param(False, 'permit params on a non-loopback address: anyone who can '
                                'reach it may tune (rip launch --live-params-remote)',
                                read_only=True)
    display_rate: float = param(30.0, 'rate of the scene and the plots sent to the view', 'Hz',
                                1.0, 60.0, read_only=True)


SPECS = specs(LiveParams)


def _vec(v) -> Vector3:
    return Vector3(x=v[0], y=v[1], z=v[2])


def scene_update(stamp_ns: int, primitives) -> SceneUpdate:
    """Return a foxglove.SceneUpdate with one entity `rig` holding the primitives."""
    cubes, cylinders = [], []
    for p in primitives:
        pose = Pose(position=_vec(p.position), orientation=Quaternion(
            x=p.orientation[0], y=p.orientation[1], z=p.orientation[2], w=p.orientation[3]))
        colour = Color(r=p.colour[0], g=p.colour[1], b=p.colour[2], a=p.colour[3])
        if p.kind == 'cube':
            cubes.append(CubePrimitive(pose=pose, size=_vec(p.size), color=colour))
        else:
            cylinders.append(CylinderPrimitive(pose=pose, size=_vec(p.size), bottom_scale=1.0,
                                               top_scale=1.0, color=colour))
    stamp = Timestamp(sec=stamp_ns // 1_000_000_000, nsec=stamp_ns % 1_000_000_000)
    return SceneUpdate(entities=[SceneEntity(timestamp=stamp, frame_id=FRAME, id='rig',
                                             cubes=cubes, cylinders=cylinders)])


def decoded(read, raw: bytes):
    """
    Return read(raw) for one of rip_msgs.cdr's readers.

    Its rip_msgs CdrError becomes rip_live's (rip_live.errors), with the same one-line reason.
    """
    try:
        return read(raw)
    except cdr.CdrError as exc:
        raise CdrError(str(exc)) from None


def _json_channel(topic: str, ros_type: str) -> foxglove.Channel:
    return foxglove.Channel(topic, message_encoding='json', schema=foxglove.Schema(
        name=ros_type, encoding='jsonschema', data=views.schema_bytes(ros_type)))


class LiveView(Node):
    def __init__(self) -> None:
        super().__init__(names.LIVE_NODE, namespace=names.NAMESPACE)
        cfg = declare(self, SPECS)
        warning = check_bind(cfg['address'], cfg['allow_remote'], cfg['params'],
                             cfg['params_remote'], cfg['port'])
        if warning:
            self.get_logger().warning(warning)
        self.geometry = default_geometry()
        self.mode: str | None = None
        self.reference: float | None = None
        rate = cfg['display_rate']
        self.scene = SceneUpdateChannel(names.qualified(names.LIVE_SCENE))
        self.channels = {t: _json_channel(t, ty) for t, ty in views.view_topics().items()}
        self.bridge = ParameterBridge(self) if cfg['params'] else None
        try:
            self.server = foxglove.start_server(
                name='rip', host=cfg['address'], port=cfg['port'],
                capabilities=[Capability.Parameters] if self.bridge else [],
                server_listener=self.bridge)
        except Exception as exc:   # the SDK raises its own RuntimeError subclasses
            raise ServeError(f'cannot serve on {cfg["address"]}:{cfg["port"]}: {exc}') from None
        if self.bridge:
            self.bridge.server = self.server
        # The subscriptions belong to a second node that no executor spins: DDS keeps the
        # newest message of each topic (KEEP_LAST 1) and the display tick takes it, so a
        # message that is never shown costs no Python at all. It has no parameters and
        # offers no parameter services: unspun, it could not answer them (a recorder asking
        # for every node's parameters waited a minute for it, holding a lock-step start).
        self.sampler = Node(names.LIVE_SAMPLER_NODE, namespace=names.NAMESPACE,
                            context=self.context, start_parameter_services=False)
        types = {names.DISPLAY_JOINT_STATES: JointState, names.REFERENCE: JointTrajectoryPoint,
                 names.MODE: String, names.DISPLAY_DIAGNOSTICS: Float64MultiArray}
        self.samplers = {
            topic: self.sampler.create_subscription(
                msg_type, topic, lambda msg: None,
                LATCHED_QOS if topic == names.MODE else VIEW_SUB_QOS)
            for topic, msg_type in types.items()}
        # the view's channel of each value of the diagnostics' display copy, in its order
        self._diagnostic_channels = tuple(names.qualified(names.diagnostic_topic(d))
                                          for d in names.DIAGNOSTICS)
        self._ticks_per_mode = max(1, round(rate * MODE_REPEAT_S))
        self._tick = 0
        self.create_timer(1.0 / rate, self._on_tick, clock=Clock(clock_type=ClockType.STEADY_TIME))
        tuning = 'tunable (controller, reference)' if self.bridge else 'read-only'
        self.get_logger().info(f'{SERVING_PREFIX}{cfg["address"]}:{self.server.port} at '
                               f'{rate:g} Hz; parameters {tuning}')

    def _take(self) -> dict[str, bytes]:
        """Return {topic: newest message, serialized} for topics with news since the last tick."""
        fresh = {}
        for topic, sub in self.samplers.items():
            with sub.handle:
                taken = sub.handle.take_message(sub.msg_type, True)
            if taken is not None:
                fresh[topic] = taken[0]
        return fresh

    def _log(self, topic: str, message: dict) -> None:
        channel = self.channels[topic]
        if channel.has_sinks():   # no client subscribed: no JSON built
            channel.log(message)

    def _on_tick(self) -> None:
        fresh = self._take()
        self._tick += 1
        q = names.qualified
        mode = fresh.pop(names.MODE, None)
        if mode is not None:
            try:
                self.mode = decoded(cdr.string, mode)
            except CdrError as exc:
                self._ignored(names.MODE, exc)
        # the mode on a change, and again now and then for clients that join late
        if self.mode is not None and (mode is not None
                                      or self._tick % self._ticks_per_mode == 0):
            self._log(q(names.MODE), views.text(self.mode))
        if names.REFERENCE in fresh:
            try:
                *fields, time_ns = decoded(cdr.reference_point, fresh.pop(names.REFERENCE))
                position, velocity, acceleration = reference_fields_to_tuple(*fields)
            except (CdrError, ConversionError):
                pass
            else:
                self.reference = position
                self._log(q(names.REFERENCE), views.reference(
                    time_ns, position, velocity, acceleration))
        if names.DISPLAY_JOINT_STATES in fresh:
            try:
                stamp, x, effort = joint_fields_to_tuple(
                    *decoded(cdr.joint_state, fresh.pop(names.DISPLAY_JOINT_STATES)))
            except (CdrError, ConversionError) as exc:
                self._ignored(names.DISPLAY_JOINT_STATES, exc)
            else:
                self._log(q(names.JOINT_STATES), views.joint_state(stamp, x, effort))
                if self.scene.has_sinks():
                    self.scene.log(scene_update(stamp, scene_primitives(
                        x[0], x[1], self.reference, self.mode, self.geometry)))
        if names.DISPLAY_DIAGNOSTICS in fresh:
            try:
                _, values = decoded(cdr.display_diagnostics, fresh.pop(names.DISPLAY_DIAGNOSTICS))
            except CdrError as exc:
                self._ignored(names.DISPLAY_DIAGNOSTICS, exc)
            else:
                for channel, value in zip(self._diagnostic_channels, values, strict=True):
                    self._log(channel, views.scalar(value))

    def _ignored(self, topic: str, exc: Exception) -> None:
        self.get_logger().warning(f'{topic} ignored: {exc}', throttle_duration_sec=5.0)

    def stopping(self) -> None:
        """Answer no more parameter requests: the stop signal came (rip_core.runtime)."""
        if self.bridge:
            self.bridge.closing = True   # a flag only: this runs in the signal handler

    def destroy_node(self) -> None:
        if self.bridge:
            self.bridge.close()
        self.server.stop()
        self.sampler.destroy_node()
        super().destroy_node()


def _to_view(name: str, value) -> foxglove.Parameter:
    if isinstance(value, float):
        return foxglove.Parameter(name, value=value, type=foxglove.ParameterType.Float64)
    if isinstance(value, (list, tuple)):
        value = list(value)
        if value and all(isinstance(v, float) for v in value):
            return foxglove.Parameter(name, value=value,
                                      type=foxglove.ParameterType.Float64Array)
    return foxglove.Parameter(name, value=value)


class ParameterBridge(ServerListener):
    """
    The view's parameter requests as calls of the nodes' parameter services.

    The SDK calls these methods on its own thread; each service call is started there and
    its future, completed by the node's executor, is waited for with a timeout, or not at all
    once `closing` is set. close() waits for the requests in flight and then drops the
    server under the lock every use of it takes, so nothing reaches it once it stops.
    """

    def __init__(self, node: Node) -> None:
        self.node = node
        self.server = None
        self.clients = {n: AsyncParameterClient(node, n) for n in TUNABLE_NODES}
        self.closing = False   # set by the stop signal: no request waits any more
        self._discovered: set[str] = set()   # tunable nodes seen in the graph once
        self._server_lock = threading.Lock()
        self._in_flight = 0
        self._idle = threading.Condition()
        self._subscribed: set[str] = set()   # view names some client follows
        self._full_names = {f'{names.NAMESPACE}/{n}': n for n in TUNABLE_NODES}
        node.create_subscription(ParameterEvent, names.PARAMETER_EVENTS, self._on_event, 100)

    def close(self) -> None:
        """
        Answer no more requests and let go of the server (not from a signal handler).

        Waits, within SERVICE_TIMEOUT_S, for the requests the SDK's thread is still running,
        which then return at once: none uses the node once it is being destroyed.
        """
        self.closing = True
        with self._idle:
            self._idle.wait_for(lambda: self._in_flight == 0, SERVICE_TIMEOUT_S)
        with self._server_lock:
            self.server = None

    def _request(self, answer, *args):
        """Run answer(*args) for the SDK's thread, counted as in flight; [] once closing."""
        with self._idle:
            if self.closing:
                return []
            self._in_flight += 1
        try:
            return answer(*args)
        finally:
            with self._idle:
                self._in_flight -= 1
                self._idle.notify_all()

    def _wait_until(self, ready) -> bool:
        """Poll ready() for up to SERVICE_TIMEOUT_S; False at once when closing."""
        deadline = time.monotonic() + SERVICE_TIMEOUT_S
        while not self.closing:
            if ready():
                return True
            if time.monotonic() > deadline:
                return False
            time.sleep(0.05)
        return False

    def _wait(self, future):
        """Return the future's result; None past SERVICE_TIMEOUT_S, on its failure or closing."""
        done = threading.Event()
        future.add_done_callback(lambda _: done.set())
        deadline = time.monotonic() + SERVICE_TIMEOUT_S
        while not done.wait(0.05):
            if self.closing or time.monotonic() > deadline:
                return None
        return None if future.exception() is not None else future.result()

    def _running(self, node: str) -> bool:
        """Whether `node` is in the graph: a node not yet discovered is waited for DISCOVERY_S."""
        deadline = time.monotonic() + DISCOVERY_S
        while (node, names.NAMESPACE) not in self.node.get_node_names_and_namespaces():
            if node in self._discovered or self.closing or time.monotonic() > deadline:
                return False   # gone (it was here), stopping, or not come
            time.sleep(0.05)
        self._discovered.add(node)
        return True

    def _values(self, node: str, params: list[str] | None) -> dict[str, object]:
        """{param: value} of one node (every parameter when `params` is None)."""
        if self.closing:
            return {}
        if not self._running(node):
            self._status(f'{node} is not running: nothing of it to show or set')
            return {}
        client = self.clients[node]
        if not self._wait_until(client.services_are_ready):
            self._status(f'{node}: its parameter services did not answer within '
                         f'{SERVICE_TIMEOUT_S:g} s')
            return {}
        if params is None:
            listed = self._wait(client.list_parameters())
            params = sorted(listed.result.names) if listed is not None else []
        if not params:
            return {}
        answer = self._wait(client.get_parameters(params))
        if answer is None:
            return {}
        return {p: parameter_value_to_python(v) for p, v in zip(params, answer.values)
                if v.type != 0}   # type 0: PARAMETER_NOT_SET

    def on_get_parameters(self, client, param_names, request_id=None):
        return self._request(self._get, param_names)

    def _get(self, param_names):
        wanted = ({n: None for n in TUNABLE_NODES} if not param_names
                  else group_by_node(list(param_names)))
        return [_to_view(view_name(n, p), v) for n, params in wanted.items()
                for p, v in self._values(n, params).items()]

    def on_set_parameters(self, client, parameters, request_id=None):
        return self._request(self._set_all, client, parameters)

    def _set_all(self, client, parameters):
        touched: dict[str, list[str]] = {}
        for parameter in parameters:
            try:
                node, param = split_name(parameter.name)
            except UnknownParameterName as exc:
                self._status(str(exc))
                continue
            touched.setdefault(node, []).append(param)
            value = parameter.get_value()
            reason = self._set(node, param, value)
            # the server knows a client by a number it gave it on connecting, nothing more
            who = f'view client {client.id}'
            if reason is None:
                self.node.get_logger().info(f'{parameter.name} = {value!r} set by {who}')
            else:
                self.node.get_logger().info(f'{parameter.name} = {value!r} from {who} refused')
                self._status(f'{parameter.name} = {value!r} refused: {reason}')
        return [_to_view(view_name(n, p), v) for n, params in touched.items()
                for p, v in self._values(n, params).items()]

    def on_parameters_subscribe(self, param_names):
        self._subscribed.update(param_names)

    def on_parameters_unsubscribe(self, param_names):
        self._subscribed.difference_update(param_names)

    def _on_event(self, event: ParameterEvent) -> None:
        """Push a tunable node's changed parameters to the clients subscribed to them."""
        node = self._full_names.get(event.node)
        if node is None or not self._subscribed:
            return
        changed = [_to_view(view_name(node, p.name), parameter_value_to_python(p.value))
                   for p in (*event.new_parameters, *event.changed_parameters)
                   if view_name(node, p.name) in self._subscribed]
        if changed:
            with self._server_lock:
                if self.server is not None:
                    self.server.publish_parameter_values(changed)

    def _set(self, node: str, param: str, value) -> str | None:
        """None when the node took the value, else its reason."""
        if self.closing:
            return 'the live view is stopping'
        if not self._running(node):
            return f'{node} is not running'
        try:
            ros = RosParameter(param, value=value)
        except (TypeError, ValueError) as exc:
            return f'not a ROS parameter value ({exc})'
        if not self._wait_until(self.clients[node].services_are_ready):
            return f'{node}: its parameter services did not answer within {SERVICE_TIMEOUT_S:g} s'
        answer = self._wait(self.clients[node].set_parameters([ros]))
        if answer is None:
            return f'{node} did not answer within {SERVICE_TIMEOUT_S:g} s'
        result = answer.results[0]
        return None if result.successful else (result.reason or 'refused by the node')

    def _status(self, text: str) -> None:
        with self._server_lock:
            if self.server is None:
                return
            self.node.get_logger().warning(text)
            self.server.publish_status(text, StatusLevel.Warning)


def main(args=None) -> int:
    return spin_node(names.LIVE_NODE, LiveView, (LiveViewError,))


if __name__ == '__main__':
    raise SystemExit(main())
