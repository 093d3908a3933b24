# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The live view in a running graph, seen by a plain WebSocket client (tests/foxglove_ws.py,
subprotocol foxglove.sdk.v1): channels, scene poses against the simulated angles, tuning
through the view (accepted and refused), the read-only default, the bind refusal, and a
bag played into the same scene.

Scene against angles: every scene update carries the stamp of the joint_states sample it
was posed from. A ROS probe records joint_states beside the view; for a scene update whose
sample the probe holds, the poses must be the forward kinematics of that sample's angles
(written out here from the conventions of docs/concepts/architecture.md: q1
counter-clockwise about z, q2 = 0 upright, positive q2 leaning along the arm tip's direction
of motion) to 1e-9 m, and nearly
every update must lie within one display period of a recorded sample. The graph runs in
lock-step, so the run is the same however loaded the machine is. Lengths are the ones the
paper's P imply (checked against the model in test_live_core).

The view reads the plant's display copy, not the 1 kHz joint_states (rip_core.display): the
first sample of each 1/60 s of sample time, so in lock-step (stamps k ms from 0) every
update's stamp lies within one sample after a multiple of the copy's period; a live change
of the plant's display_copy_rate moves the copies onto the new period's grid. A bag played
with --live gets its copy from the player (the recorder leaves the hidden topic out).

The diagnostics likewise: the view's seven controller/<d> channels carry the controller's
display copy of them, one message of one control step per 1/60 s of sample time, not the
100 Hz topics - each tick's seven values are those of one copy the probe holds, and with the
controller's display_copy_rate set to 0 the view sends no diagnostic while the 100 Hz
topics go on. Played from a bag, the values are recorded ones.
"""

from __future__ import annotations

import base64
import json
import math
import re
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray, String

from foxglove_ws import FoxgloveClient, decode, descriptors, message_data
from graph_helpers import DEEP, RIP, ParameterServices, no_traceback, rip, states, wrap
from node_processes import NodeProcess, Probe, ros_env, wait_until
from rip_bag.reader import BagReader
from rip_core.display import DISPLAY_COPY_RATE, PARAMETER
from rip_live.live_node import SERVING
from rip_live.scene import MODE_COLOURS, default_geometry
from rip_msgs import cdr, names
from rip_msgs.qos import LATCHED_QOS
from rip_studies.loop_topics import read_recording

SCENE = names.qualified(names.LIVE_SCENE)
JS = names.qualified(names.JOINT_STATES)
MODE = names.qualified(names.MODE)
DIAGNOSTIC_CHANNELS = tuple(names.qualified(names.diagnostic_topic(d)) for d in names.DIAGNOSTICS)
DISPLAY_RATE = 30.0   # the live node's default display_rate [Hz]
PERIOD_NS = int(1e9 / DISPLAY_RATE)
COPY_PERIOD_NS = round(1e9 / DISPLAY_COPY_RATE.default)   # the plant's display copy
SAMPLE_NS = 1_000_000   # the simulated plant's 1 kHz


def on_copy_grid(stamp_ns: int, period_ns: int = COPY_PERIOD_NS) -> bool:
    """Whether a lock-step sample (stamps k ms from 0) is the first of its copy period."""
    return stamp_ns % period_ns < SAMPLE_NS


def wait_for_port(proc: NodeProcess, timeout: float = 40.0) -> int:
    found = []

    def serving():
        m = SERVING.search(proc.stdout + proc.stderr)
        if m:
            found.append(int(m.group('port')))
        return bool(found) or proc.proc.poll() is not None
    assert wait_until(serving, timeout, 0.1) and found, (proc.stdout + proc.stderr)[-3000:]
    return found[0]


def swinging(probe: Probe, samples: list) -> bool:
    """The controller is driving the plant: the pendulum has left hanging by 0.1 rad."""
    return any(abs(wrap(x[1] - math.pi)) > 0.1
               for _, _, x, _ in states(probe.snapshot(samples)[-50:]))


def logs(proc: NodeProcess) -> str:
    """stdout + stderr of a process, also after stop()."""
    return proc.stdout_path.read_text() + proc.stderr_path.read_text()


def open_view(port: int):
    """(client, serverInfo, {topic: channel}) once the server has advertised its channels."""
    deadline = time.monotonic() + 10.0
    while True:   # the server logs its port once it listens; allow a starved machine a moment
        try:
            client = FoxgloveClient(port)
            break
        except ConnectionRefusedError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.2)
    info, channels = None, {}
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline and (info is None or SCENE not in channels):
        for m in client.collect(0.5):
            if isinstance(m, dict) and m.get('op') == 'serverInfo':
                info = m
            elif isinstance(m, dict) and m.get('op') == 'advertise':
                channels.update({c['topic']: c for c in m['channels']})
    assert info is not None and SCENE in channels, channels
    return client, info, channels


def first(d: dict, key: str, default=0.0):
    """A decoded protobuf field (proto3 leaves zeros off the wire)."""
    return d.get(key, [default])[0]


def vec(d: dict) -> np.ndarray:
    return np.array([first(d, k) for k in 'xyz'])


def rotation(qd: dict) -> np.ndarray:
    x, y, z, w = (first(qd, k) for k in 'xyzw')
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def scene_frames(frames, subs, channels, schema) -> list[dict]:
    """Decoded SceneEntity of every scene message, with 'stamp_ns'."""
    scene_id = channels[SCENE]['id']
    out = []
    for f in frames:
        md = message_data(f) if isinstance(f, bytes) else None
        if md is None or subs.get(md[0]) != scene_id:
            continue
        entity = decode(md[2], '.foxglove.SceneUpdate', schema)['entities'][0]
        ts = entity['timestamp'][0]
        entity['stamp_ns'] = first(ts, 'seconds', 0) * 1_000_000_000 + first(ts, 'nanos', 0)
        out.append(entity)
    return out


def expected_pendulum(q1: float, q2: float, g) -> tuple[np.ndarray, np.ndarray]:
    """(centre, axis) of the pendulum rod from the conventions (docs/concepts/architecture.md)."""
    pivot = np.array([g.arm_length * math.cos(q1), g.arm_length * math.sin(q1), g.base_height])
    axis = np.array([-math.sin(q2) * math.sin(q1), math.sin(q2) * math.cos(q1), math.cos(q2)])
    return pivot + 0.5 * g.pendulum_length * axis, axis


def check_pose(entity: dict, q1: float, q2: float, g, tol: float) -> None:
    arm, pend = entity['cubes'][0], entity['cylinders'][1]
    assert first(arm['size'][0], 'x') == pytest.approx(g.arm_length)
    assert first(pend['size'][0], 'z') == pytest.approx(g.pendulum_length)
    pose = arm['pose'][0]
    assert vec(pose['position'][0]) == pytest.approx(
        [0.5 * g.arm_length * math.cos(q1), 0.5 * g.arm_length * math.sin(q1), g.base_height],
        abs=tol)
    assert rotation(pose['orientation'][0]) @ [1, 0, 0] == pytest.approx(
        [math.cos(q1), math.sin(q1), 0.0], abs=tol)
    centre, axis = expected_pendulum(q1, q2, g)
    pose = pend['pose'][0]
    assert vec(pose['position'][0]) == pytest.approx(centre, abs=tol)
    assert rotation(pose['orientation'][0]) @ [0, 0, 1] == pytest.approx(axis, abs=tol)


def diagnostic_ticks(frames, subs, channels) -> list[tuple]:
    """The diagnostic values the view sent, one tuple per tick (names.DIAGNOSTICS order)."""
    index = {channels[t]['id']: i for i, t in enumerate(DIAGNOSTIC_CHANNELS)}
    ticks, current = [], {}
    for f in frames:
        md = message_data(f) if isinstance(f, bytes) else None
        if md is None or subs.get(md[0]) not in index:
            continue
        i = index[subs[md[0]]]
        if i in current:   # a tick sends each once, in order: a repeat starts the next tick
            ticks.append(current)
            current = {}
        current[i] = json.loads(md[2])['data']
    ticks.append(current)
    return [tuple(t.get(i) for i in range(len(DIAGNOSTIC_CHANNELS))) for t in ticks if t]


def as_sent(values) -> tuple:
    """The values as the view's JSON carries them (a non-finite one as null)."""
    return tuple(v if math.isfinite(v) else None for v in values)


def colour(primitive: dict) -> tuple:
    c = primitive['color'][0]
    return tuple(round(first(c, k), 5) for k in 'rgba')


def test_scene_follows_the_simulated_angles_and_the_view_is_read_only(tmp_path):
    g = default_geometry()
    probe = Probe('live_probe')
    params = ParameterServices(timeout=40.0)
    # lock-step: the same swing-up however loaded the machine is (real time would go SAFE
    # on stale samples when starved); the view samples it at its wall-clock tick. Recorded:
    # the pacing recorder holds every sample, which the test's Python probe beside the fast
    # lock-step loop does not
    bag = tmp_path / 'run'
    launch = NodeProcess([*RIP, 'launch', 'sim', '--lockstep', '--live', '--live-port', '0',
                          '--duration', '120', '--record', str(bag)], tmp_path, 'launch')
    try:
        # not joint_states itself: a reader of it would count in the lock-step plant's start
        # gate in the recorder's place (the recorder would then join late and hold the run)
        copies = probe.subscribe(JointState, names.DISPLAY_JOINT_STATES, DEEP)
        diagnostic_copies = probe.subscribe(Float64MultiArray, names.DISPLAY_DIAGNOSTICS, DEEP,
                                            raw=True)
        last_diagnostic = probe.subscribe(Float64, names.diagnostic_topic(names.DIAGNOSTICS[-1]),
                                          DEEP)
        mode = probe.subscribe(String, names.MODE, LATCHED_QOS)
        port = wait_for_port(launch)
        # the controller is driving the plant (start-up is slow on a loaded machine)
        assert wait_until(lambda: probe.snapshot(mode) and swinging(probe, copies), 90.0, 0.2), \
            logs(launch)[-2000:]
        client, info, channels = open_view(port)
        # read-only by default: no parameters, no client publishing, no services
        assert not {'parameters', 'parametersSubscribe', 'clientPublish', 'services'} & set(
            info['capabilities']), info
        assert {SCENE, JS, MODE, *DIAGNOSTIC_CHANNELS} <= set(channels)
        assert channels[SCENE]['schemaName'] == 'foxglove.SceneUpdate'
        schema = descriptors(base64.b64decode(channels[SCENE]['schema']))
        subs = client.subscribe([channels[t]['id'] for t in (SCENE, JS, MODE,
                                                             *DIAGNOSTIC_CHANNELS)])
        frames = client.collect(6.0)
        # no display copy of the diagnostics: the view sends none, the 100 Hz topics go on
        assert params.set('/rip/controller', PARAMETER, 0.0).successful
        client.collect(0.5)   # a copy taken before the change may still go out
        n_diagnostic = len(probe.snapshot(last_diagnostic))
        quiet = client.collect(2.0)
        n_diagnostic = len(probe.snapshot(last_diagnostic)) - n_diagnostic
        client.send({'op': 'setParameters', 'id': 'ro',
                     'parameters': [{'name': 'controller.k3', 'value': 30.0}]})
        client.collect(1.0)
        assert params.get('/rip/controller', 'k3') == 18.0   # not applied
        client.close()
        # the plant's display copy is live-tunable: 10 Hz puts it on a 100 ms grid
        assert not params.set('/rip/plant', PARAMETER, -1.0).successful   # out of range
        # counted before the set: the first sample after it is copied wherever its stamp
        # lies (the periods of 100 ms stay those of stamp // period), and may arrive before
        # the set's answer
        n_set = len(probe.snapshot(copies))
        assert params.set('/rip/plant', PARAMETER, 10.0).successful

        def last_six_slow():   # six copies in a row at least 50 ms apart: the new rate
            last = [s for _, s, _, _ in states(probe.snapshot(copies)[-6:])]
            return len(last) == 6 and all(b - a >= 50 * 1_000_000 for a, b in zip(last, last[1:]))
        # copies taken before the change may still arrive after its answer (a Python probe
        # lags the fast lock-step loop on a loaded machine): wait for the new rate itself. The
        # first of the six may be the off-grid first copy after the set; the five after it
        # must be on the 100 ms grid
        assert wait_until(lambda: len(probe.snapshot(copies)) >= n_set + 8 and last_six_slow(),
                          30.0), [s for _, s, _, _ in states(probe.snapshot(copies)[-12:])]
        slow = [s for _, s, _, _ in states(probe.snapshot(copies)[-5:])]
    finally:
        launch.send(signal.SIGINT)   # the set stops and the recorder finishes the bag
        try:
            launch.wait(60)
        except subprocess.TimeoutExpired:
            pass
        launch.stop()
        params.close()
        copied = [s for _, s, _, _ in states(probe.snapshot(copies)[:n_set])]
        diagnostics_copied = [cdr.display_diagnostics(raw)
                              for _, raw in probe.snapshot(diagnostic_copies)]
        probe.close()
    assert no_traceback(logs(launch))
    with BagReader(str(bag)) as reader:
        rec = read_recording(reader)
    recorded = {int(stamp): x for stamp, x in zip(rec.stamp_ns, rec.state)}
    # the diagnostics' display copy: the first control step of each 1/60 s, all seven of it,
    # and what the view sends, tick by tick
    assert len(diagnostics_copied) > 30
    diagnostic_stamps = [s for s, _ in diagnostics_copied]
    assert all(on_copy_grid(s) for s in diagnostic_stamps)
    assert np.all(np.diff(diagnostic_stamps) >= 16 * SAMPLE_NS)
    assert sum(s in recorded for s in diagnostic_stamps) >= 0.8 * len(diagnostic_stamps)
    sent = diagnostic_ticks(frames, subs, channels)
    assert len(sent) > 30 and all(len(t) == len(names.DIAGNOSTICS) for t in sent)
    assert len(sent) <= 1.1 * 7.0 * DISPLAY_RATE
    copied_values = {as_sent(values) for _, values in diagnostics_copied}
    assert sum(t in copied_values for t in sent) >= 0.8 * len(sent), (sent[:5], len(sent))
    # ... and only that: with the copy off, nothing, while the 100 Hz diagnostics went on
    assert n_diagnostic >= 10
    assert diagnostic_ticks(quiet, subs, channels) == []
    assert scene_frames(quiet, subs, channels, schema)   # the scene went on
    entities = scene_frames(frames, subs, channels, schema)
    assert len(entities) > 30, len(entities)
    stamps = np.array([e['stamp_ns'] for e in entities])
    # decimated: each update shows a newer sample than the one before (never one twice), and
    # a 30 Hz tick sends at most one per topic per tick over the 6 s watched; how many fewer
    # a loaded machine delivers is a matter for the benchmark, not for this test
    assert np.all(np.diff(stamps) > 0)
    assert len(entities) <= 1.1 * 7.0 * DISPLAY_RATE
    # ... from the display copy: samples of the plant, the first of each 1/60 s
    assert len(copied) > 30 and sum(s in recorded for s in copied) >= 0.8 * len(copied)
    assert all(on_copy_grid(s) for s in copied) and np.all(np.diff(copied) >= 16 * SAMPLE_NS)
    assert all(on_copy_grid(int(s)) for s in stamps), [s for s in stamps if not on_copy_grid(int(s))]
    assert all(on_copy_grid(s, 100_000_000) for s in slow), slow   # after the change to 10 Hz
    recorded_stamps = np.array(sorted(recorded))
    exact = near = 0
    for e in entities:
        stamp = e['stamp_ns']
        if stamp in recorded:
            q1, q2 = recorded[stamp][:2]
            check_pose(e, q1, q2, g, 1e-9)
            exact += 1
            near += 1
        else:   # not in the bag (the recording ends at the stop)
            i = np.searchsorted(recorded_stamps, stamp)
            gap = min(abs(int(recorded_stamps[j]) - stamp) for j in (i - 1, i)
                      if 0 <= j < len(recorded_stamps))
            near += gap <= PERIOD_NS
    # every update is a sample of the plant; the probe holds most of them exactly, and a
    # recorded sample within one display period for nearly all
    assert exact >= 0.8 * len(entities), (exact, len(entities))
    assert near >= 0.9 * len(entities), (near, len(entities))
    q1s = [recorded[e['stamp_ns']][0] for e in entities if e['stamp_ns'] in recorded]
    assert max(q1s) - min(q1s) > 0.3   # the arm moved while we watched
    # mode: advertised, sent, and the pendulum wears its colour
    modes = [m for m in _json_messages(frames, subs, channels[MODE]['id'])]
    assert modes and all(m['data'] in names.MODES for m in modes)
    assert colour(entities[-1]['cylinders'][1]) == tuple(round(c, 5) for c in
                                                         MODE_COLOURS[modes[-1]['data']])


def _json_messages(frames, subs, channel_id):
    for f in frames:
        md = message_data(f) if isinstance(f, bytes) else None
        if md is not None and subs.get(md[0]) == channel_id:
            yield json.loads(md[2])


def test_tuning_through_the_view_uses_the_nodes_own_validation(tmp_path):
    params = ParameterServices(timeout=40.0)
    launch = NodeProcess([*RIP, 'launch', 'sim', '--live', '--live-port', '0', '--live-params',
                          '--duration', '40'], tmp_path, 'launch')
    try:
        port = wait_for_port(launch)
        assert params.get('/rip/controller', 'k3') == 18.0   # the controller is up
        client, info, _ = open_view(port)
        assert 'parameters' in info['capabilities']
        assert 'clientPublish' not in info['capabilities']

        def ask(op: dict, rid: str) -> tuple[dict, list[dict]]:
            client.send({**op, 'id': rid})
            got = client.collect(8.0, until=lambda m: isinstance(m, dict) and m.get('id') == rid)
            answer = next(m for m in got if isinstance(m, dict) and m.get('id') == rid)
            return ({p['name']: p.get('value') for p in answer['parameters']},
                    [m for m in got if isinstance(m, dict) and m.get('op') == 'status'])

        listed, _ = ask({'op': 'getParameters', 'parameterNames': []}, 'all')
        assert listed.get('controller.k3') == 18.0 and listed['controller.k2'] == 5.0, listed
        assert 'reference.amplitude' in listed
        assert not any(n.startswith(('plant.', 'live.')) for n in listed)

        accepted, _ = ask({'op': 'setParameters',
                           'parameters': [{'name': 'controller.k3', 'value': 25.0}]}, 'k3')
        assert accepted == {'controller.k3': 25.0}
        assert params.get('/rip/controller', 'k3') == 25.0
        # a whole number typed in the panel arrives as a JSON integer: widened by the node
        accepted, _ = ask({'op': 'setParameters',
                           'parameters': [{'name': 'controller.k3', 'value': 24}]}, 'k3i')
        assert accepted == {'controller.k3': 24.0}
        assert params.get('/rip/controller', 'k3') == 24.0

        # k2 = 0.5 violates condition (18): the controller refuses, the old value stays
        refused, status = ask({'op': 'setParameters',
                               'parameters': [{'name': 'controller.k2', 'value': 0.5}]}, 'k2')
        assert refused == {'controller.k2': 5.0}
        assert params.get('/rip/controller', 'k2') == 5.0
        direct = params.set('/rip/controller', 'k2', 0.5)   # the node's own reason, for comparison
        assert not direct.successful and direct.reason
        if not status:
            status = [m for m in client.collect(2.0)
                      if isinstance(m, dict) and m.get('op') == 'status']
        assert any('controller.k2' in s['message'] and 'refused' in s['message']
                   and direct.reason in s['message'] for s in status), status

        # the plant (and with it the torque limit) is not reachable from the view
        _, status = ask({'op': 'setParameters',
                         'parameters': [{'name': 'plant.torque_limit', 'value': 50.0}]}, 'tl')
        assert params.get('/rip/plant', 'torque_limit') == 1.0

        # a change made from ROS reaches a client subscribed to that parameter, not another
        client.send({'op': 'subscribeParameterUpdates', 'parameterNames': ['controller.k3']})
        ask({'op': 'getParameters', 'parameterNames': ['controller.k3']}, 'after')   # in order
        assert params.set('/rip/controller', 'k1', 1.5).successful   # not subscribed: first
        set_at = time.monotonic()
        assert params.set('/rip/controller', 'k3', 30.0).successful
        pushed = client.collect(10.0, until=lambda m: isinstance(m, dict)
                                and m.get('op') == 'parameterValues' and 'id' not in m)
        updates = [m for m in pushed if isinstance(m, dict) and m.get('op') == 'parameterValues'
                   and 'id' not in m]
        assert updates, 'no parameterValues pushed for a change made from ROS'
        print(f'ROS-side change pushed to the view after {time.monotonic() - set_at:.3f} s')
        values = {p['name']: p.get('value') for m in updates for p in m['parameters']}
        assert values == {'controller.k3': 30.0}, values

        # requests still in flight when the set stops end without an exception in the view
        for k in range(5):
            client.send({'op': 'getParameters', 'parameterNames': [], 'id': f'last{k}'})
        launch.send(signal.SIGINT)
        assert launch.wait(20) == 0
        client.close()
    finally:
        launch.stop()
        params.close()
    assert no_traceback(logs(launch))
    assert 'Callback failed' not in logs(launch) and 'borrowed' not in logs(launch)


def test_binding_beyond_loopback_without_the_option_is_refused_with_one_line(tmp_path):
    r = rip('launch', 'sim', '--live', '--set', 'live.address=0.0.0.0', '--duration', '5')
    assert r.returncode == 2
    assert r.stderr.strip().count('\n') == 0 and 'loopback' in r.stderr, r.stderr
    assert '[launch] started' not in r.stdout
    r = rip('launch', 'sim', '--live-port', '9000')
    assert r.returncode == 2 and r.stderr.strip() == 'rip launch: error: --live-port needs --live'
    node = subprocess.run([sys.executable, '-m', 'rip_live.live_node', '--ros-args', '-p',
                           'address:=192.0.2.1'], capture_output=True, text=True, timeout=30,
                          env=ros_env())
    assert node.returncode == 2, node.stderr
    assert node.stderr.strip().count('\n') == 0 and 'not loopback' in node.stderr
    # with the explicit option it serves, and says so with a warning (only lo exists here)
    allowed = NodeProcess([sys.executable, '-m', 'rip_live.live_node', '--ros-args', '-p',
                           'address:=0.0.0.0', '-p', 'allow_remote:=true', '-p', 'port:=0'],
                          tmp_path, 'allowed')
    try:
        assert wait_until(lambda: 'serving the live view on ws://0.0.0.0' in allowed.stderr, 30)
        assert 'WARN' in allowed.stderr and 'other machines' in allowed.stderr
    finally:
        allowed.stop()


def test_tuning_beyond_loopback_is_refused_unless_asked_twice_and_then_logged(tmp_path):
    # only lo exists in the suite's network namespace: 0.0.0.0 reaches nothing else
    r = rip('launch', 'sim', '--live', '--live-bind', '0.0.0.0', '--live-params',
            '--duration', '5')
    assert r.returncode == 2 and '[launch] started' not in r.stdout
    assert r.stderr.strip().count('\n') == 0, r.stderr
    assert 'ssh -L 8765:127.0.0.1:8765' in r.stderr and '--live-params-remote' in r.stderr
    params = ParameterServices(timeout=40.0)
    launch = NodeProcess([*RIP, 'launch', 'sim', '--live', '--live-port', '0', '--live-bind',
                          '0.0.0.0', '--live-params', '--live-params-remote',
                          '--duration', '40'], tmp_path, 'launch')
    try:
        port = wait_for_port(launch)
        assert params.get('/rip/controller', 'k3') == 18.0   # the controller is up
        assert 'anyone can also change' in logs(launch)
        client, info, _ = open_view(port)
        assert 'parameters' in info['capabilities']
        client.send({'op': 'setParameters', 'id': 'k3',
                     'parameters': [{'name': 'controller.k3', 'value': 25.0}]})
        client.collect(8.0, until=lambda m: isinstance(m, dict) and m.get('id') == 'k3')
        assert params.get('/rip/controller', 'k3') == 25.0
        client.send({'op': 'setParameters', 'id': 'k2',
                     'parameters': [{'name': 'controller.k2', 'value': 0.5}]})   # refused
        client.collect(8.0, until=lambda m: isinstance(m, dict) and m.get('id') == 'k2')
        assert wait_until(lambda: 'controller.k2 = 0.5 from view client' in logs(launch), 10)
        client.close()
    finally:
        launch.stop()
        params.close()
    text = logs(launch)
    assert re.search(r'controller\.k3 = 25\.0 set by view client \d+', text), text[-2000:]
    assert re.search(r'controller\.k2 = 0\.5 from view client \d+ refused', text)
    assert no_traceback(text)


def test_a_bag_played_with_live_shows_its_samples_in_the_same_scene(tmp_path):
    bag = tmp_path / 'run'
    # lock-step: the recording holds the swing-up from t = 0 however loaded the machine is
    r = rip('launch', 'sim', '--lockstep', '--duration', '4', '--record', str(bag), timeout=240)
    assert r.returncode == 0, r.stderr[-2000:]
    with BagReader(str(bag)) as reader:
        rec = read_recording(reader)
        assert names.qualified(names.DISPLAY_JOINT_STATES) not in reader.topics   # hidden
    recorded = {int(s): x for s, x in zip(rec.stamp_ns, rec.state)}
    play = NodeProcess([*RIP, 'bag', 'play', str(bag), '--live', '--live-port', '0'],
                       tmp_path, 'play')
    try:
        client, _, channels = open_view(wait_for_port(play))
        schema = descriptors(base64.b64decode(channels[SCENE]['schema']))
        subs = client.subscribe([channels[t]['id'] for t in (SCENE, *DIAGNOSTIC_CHANNELS)])
        frames = client.collect(40.0)   # ends when the play ends and the view stops
        client.close()
        assert play.wait(30) == 0, play.stderr[-2000:]
    finally:
        play.stop()
    assert 'played' in logs(play) and no_traceback(logs(play))
    entities = scene_frames(frames, subs, channels, schema)
    # at most one update per tick over the play, which takes the recording's log-time span
    span = (rec.sample_log_ns[-1] - rec.sample_log_ns[0]) * 1e-9
    assert 10 <= len(entities) <= 1.1 * (span + 1.0) * DISPLAY_RATE, (len(entities), span)
    g = default_geometry()
    for e in entities:
        q = recorded[e['stamp_ns']]   # every update is a recorded sample, posed from it
        check_pose(e, q[0], q[1], g, 1e-9)
        assert on_copy_grid(e['stamp_ns'])   # ... of the player's display copy
    shown = np.array([recorded[e['stamp_ns']][:2] for e in entities])
    assert np.ptp(shown, axis=0).max() > 0.2   # the scene moved with the recording
    # the diagnostics, from the player's display copy of the recorded ones (the view reads
    # no other): recorded values, seven of a set per tick, balancing ones among them
    sent = diagnostic_ticks(frames, subs, channels)
    assert 10 <= len(sent) <= 1.1 * (span + 1.0) * DISPLAY_RATE, (len(sent), span)
    for i, d in enumerate(names.DIAGNOSTICS):
        values = set(as_sent(rec.diagnostics[d][1]))
        assert all(t[i] in values for t in sent), d
    assert any(t[0] is not None for t in sent)   # y: the recording reaches BALANCE


def test_a_gone_node_is_answered_at_once_and_an_undiscovered_one_waited_for(monkeypatch):
    """The bridge's view of the graph (live_node.ParameterBridge._running), on a stand-in graph."""
    from rip_live import live_node

    class Graph:
        nodes: list = []

        def get_node_names_and_namespaces(self):
            return list(self.nodes)

    monkeypatch.setattr(live_node, 'DISCOVERY_S', 0.5)
    bridge = object.__new__(live_node.ParameterBridge)
    bridge.node, bridge.closing, bridge._discovered = Graph(), False, set()
    Graph.nodes = [('controller', names.NAMESPACE)]
    assert bridge._running('controller')
    Graph.nodes = []
    started = time.monotonic()
    assert not bridge._running('controller')            # it was here: gone, at once
    assert time.monotonic() - started < 0.2
    started = time.monotonic()
    assert not bridge._running('reference')             # never seen: waited for, then not
    assert 0.45 < time.monotonic() - started < 2.0
    threading.Timer(0.2, lambda: Graph.nodes.append(('reference', names.NAMESPACE))).start()
    assert bridge._running('reference')                 # discovered while waited for
