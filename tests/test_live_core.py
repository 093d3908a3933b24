# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The live view's core without a graph: forward kinematics against the model and the
conventions (docs/concepts/architecture.md), the decimator, the bag player's sets of
diagnostics, the loopback rule, the parameter names, and the shipped Foxglove layout
against the names in rip_msgs."""

import configparser
import json
import math
import re
import struct
from pathlib import Path

import numpy as np
import pytest

from rip_core.display import DISPLAY_COPY_RATE, DisplayDecimator
from rip_live import views
from rip_live.bind import check_bind
from rip_live.errors import BindRefused, UnknownParameterName
from rip_live.layout import layout_text
from rip_live.scene import (MODE_COLOURS, Geometry, default_geometry,
                            pendulum_orientation, pendulum_tip, pivot_position, rotate,
                            scene_primitives)
from rip_live.tuning import split_name
from rip_model.dynamics import mass_matrix
from rip_model.params import PlantParams
from rip_msgs import names

LAYOUT = Path(__file__).resolve().parent.parent / 'src' / 'rip_live' / 'layouts' / 'rip.json'
ANGLES = [(0.0, 0.0), (0.3, 0.2), (-1.2, 2.5), (2.0, -0.7), (0.5, math.pi), (-3.0, 4.0)]


def by_id(prims):
    return {p.id: p for p in prims}


def test_upright_and_hanging_follow_the_readme_convention():
    g = default_geometry()
    for q1 in (0.0, 1.0, -2.0):
        px, py, pz = pivot_position(q1, g)
        up, down = pendulum_tip(q1, 0.0, g), pendulum_tip(q1, math.pi, g)
        assert up == pytest.approx((px, py, g.base_height + g.pendulum_length), abs=1e-12)
        assert down == pytest.approx((px, py, g.base_height - g.pendulum_length), abs=1e-12)
    # q1 > 0 turns the arm counter-clockwise seen from above (REP-103: z up, x forward, y left)
    assert pivot_position(math.pi / 2, g) == pytest.approx((0.0, g.arm_length, g.base_height))


def test_lengths_and_the_sign_of_q2_reproduce_the_models_mass_matrix():
    """The point mass m at the centre of the pendulum (l_p = L/2) on the drawn geometry has
    the coupling M12 = m (dc/dq1 . dc/dq2) = P3 cos q2 and the q2-dependent part of M11
    m |dc/dq1|^2 - m l_a^2 = P2 sin^2 q2 of rip_model.dynamics: so the lengths are the model's
    and a positive q2 leans the way the model says."""
    p = PlantParams()
    g = default_geometry()
    m = p.P5 / (9.80665 * g.pendulum_length / 2)
    half = Geometry(arm_length=g.arm_length, pendulum_length=g.pendulum_length / 2,
                    base_height=g.base_height)
    h = 1e-6
    for q1, q2 in ANGLES:
        d1 = (np.array(pendulum_tip(q1 + h, q2, half)) - pendulum_tip(q1 - h, q2, half)) / (2 * h)
        d2 = (np.array(pendulum_tip(q1, q2 + h, half)) - pendulum_tip(q1, q2 - h, half)) / (2 * h)
        M = mass_matrix(p, q2)
        assert m * d1 @ d2 == pytest.approx(M[0, 1], abs=1e-8)
        assert m * d1 @ d1 - m * g.arm_length ** 2 == pytest.approx(p.P2 * math.sin(q2) ** 2,
                                                                   abs=1e-8)


def test_primitives_are_posed_by_the_kinematics():
    g = default_geometry()
    for q1, q2 in ANGLES:
        prims = by_id(scene_primitives(q1, q2, 0.4, 'BALANCE', g))
        pend = prims['pendulum']
        axis = rotate(pend.orientation, (0.0, 0.0, 1.0))   # a cylinder's axis is its local z
        pivot, tip = pivot_position(q1, g), pendulum_tip(q1, q2, g)
        ends = [tuple(pend.position[i] + s * 0.5 * pend.size[2] * axis[i] for i in range(3))
                for s in (-1, 1)]
        assert ends[0] == pytest.approx(pivot, abs=1e-12)
        assert ends[1] == pytest.approx(tip, abs=1e-12)
        assert pend.orientation == pytest.approx(pendulum_orientation(q1, q2))
        assert pend.colour == MODE_COLOURS['BALANCE']
        arm = prims['arm']
        along = rotate(arm.orientation, (1.0, 0.0, 0.0))
        assert along == pytest.approx((math.cos(q1), math.sin(q1), 0.0), abs=1e-12)
        assert arm.position == pytest.approx((0.5 * g.arm_length * math.cos(q1),
                                              0.5 * g.arm_length * math.sin(q1), g.base_height))
        ghost = rotate(prims['reference_arm'].orientation, (1.0, 0.0, 0.0))
        assert ghost == pytest.approx((math.cos(0.4), math.sin(0.4), 0.0), abs=1e-12)
    assert 'reference_arm' not in by_id(scene_primitives(0.0, 0.0, None, None, g))


def copied(decimator: DisplayDecimator, stamps) -> list[int]:
    return [int(s) for s in stamps if decimator.due(int(s))]


def test_the_display_copy_is_the_first_sample_of_each_display_period():
    rate = DISPLAY_COPY_RATE.default
    period = round(1e9 / rate)
    sample = 1_000_000                                 # 1 kHz, as the simulated plant
    stamps = np.arange(0, 10_000_000_000, sample)      # 10 s
    out = copied(DisplayDecimator(rate), stamps)
    assert len(out) == round(10 * rate)                # exactly `rate` a second
    assert all(s % period < sample for s in out)       # the first sample of its period ...
    assert len({s // period for s in out}) == len(out)   # ... and one per period
    assert set(np.diff(out)) <= {period // sample * sample, (period // sample + 1) * sample}
    # the rig at 100 Hz with its clock's jitter: one copy per period that holds a sample
    rng = np.random.default_rng(3)
    jittered = 7_000_000_000 + np.arange(0, 10_000_000_000, 10_000_000) + rng.integers(
        -2_000_000, 2_000_000, 1000)
    out = copied(DisplayDecimator(rate), jittered)
    assert len(out) == len(set(jittered // period)) <= 10 * rate + 1
    # a sample published again (lock-step resend) is not copied again; a recording played
    # again from its start (stamps going back) is copied from its first sample
    d = DisplayDecimator(rate)
    assert copied(d, [0, 0, 1_000_000]) == [0]
    assert copied(d, [period, period, 0]) == [period, 0]
    # faster than the samples: every sample; 0: none
    assert copied(DisplayDecimator(2000.0), stamps[:100]) == list(stamps[:100])
    assert copied(DisplayDecimator(0.0), stamps) == []
    assert copied(DisplayDecimator(1e-300), stamps) == [0]   # the range allows it
    # a new rate: the next sample is copied, the new periods count from there
    d = DisplayDecimator(rate)
    assert len(copied(d, stamps[:1000])) == round(rate)
    d.set_rate(10.0)
    assert copied(d, stamps[1000:3000]) == [1_000_000_000 + k * 100_000_000 for k in range(20)]
    d.set_rate(0.0)
    assert copied(d, stamps[3000:]) == []


def test_the_player_gathers_the_seven_diagnostics_of_a_step_into_one_set():
    from rip_bag.player import DIAGNOSTIC_INDEX, DiagnosticSets
    n = len(names.DIAGNOSTICS)
    assert sorted(DIAGNOSTIC_INDEX.values()) == list(range(n))
    assert all(t == names.qualified(names.diagnostic_topic(names.DIAGNOSTICS[i]))
               for t, i in DIAGNOSTIC_INDEX.items())
    sets = DiagnosticSets()
    # the controller's order, step after step: one set per step, completed by its last one
    out = [sets.add(i, 10.0 * step + i) for step in range(3) for i in range(n)]
    done = [o for o in out if o is not None]
    assert [k for k, o in enumerate(out) if o is not None] == [n - 1, 2 * n - 1, 3 * n - 1]
    assert done == [tuple(10.0 * step + i for i in range(n)) for step in range(3)]
    # logged out of order, or one lost: the set holds the newest of each, complete once
    # every diagnostic has had a message since the last set
    assert sets.add(0, 40.0) is None and sets.add(0, 50.0) is None
    assert [sets.add(i, 50.0 + i) for i in range(n - 1, 0, -1)][-1] == tuple(
        50.0 + i for i in range(n))
    assert sets.add(3, 1.0) is None


def test_loopback_only_unless_allowed():
    for address in ('127.0.0.1', '127.0.0.5', '::1', 'localhost'):
        assert check_bind(address, False) is None
    for address in ('0.0.0.0', '192.0.2.7', '::', 'example.invalid'):
        with pytest.raises(BindRefused) as info:
            check_bind(address, False)
        assert '\n' not in str(info.value) and '--live-bind' in str(info.value)
        assert 'other machines' in check_bind(address, True)


def test_tuning_beyond_loopback_needs_a_second_consent_and_says_the_safe_way():
    assert check_bind('127.0.0.1', False, tuning=True) is None   # loopback: tuning as asked
    for address in ('0.0.0.0', '192.0.2.7'):
        with pytest.raises(BindRefused) as info:
            check_bind(address, True, tuning=True)
        text = str(info.value)
        assert '\n' not in text and 'ssh -L 8765:127.0.0.1:8765' in text
        assert '--live-params-remote' in text
        with pytest.raises(BindRefused, match='ssh -L 9000:127.0.0.1:9000 '):
            check_bind(address, True, tuning=True, port=9000)
        warning = check_bind(address, True, tuning=True, tuning_remote=True)
        assert 'change' in warning and "client's id" in warning
        assert 'change' not in check_bind(address, True)   # viewing only: as it was


def test_parameter_names_are_node_dot_param_of_tunable_nodes_only():
    assert split_name('controller.k3') == ('controller', 'k3')
    assert split_name('controller.model.P5') == ('controller', 'model.P5')
    assert split_name('reference.amplitude') == ('reference', 'amplitude')
    for bad in ('plant.torque_limit', 'driver.torque_limit', 'k3', 'controller.', 'live.port'):
        with pytest.raises(UnknownParameterName):
            split_name(bad)


def test_view_channels_mirror_the_ros_fields():
    js = views.joint_state(1_500_000_000, (0.1, 3.0, 0.2, -0.3), 0.05)
    assert js['header']['stamp'] == {'sec': 1, 'nanosec': 500_000_000}
    assert js['name'] == list(names.JOINT_NAMES) and js['position'] == [0.1, 3.0]
    assert views.scalar(float('nan')) == {'data': None}
    assert set(views.SCHEMAS) == set(views.view_topics().values())


JSON_TYPES = {'object': dict, 'array': list, 'string': str, 'null': type(None),
              'integer': int, 'number': (int, float)}


def schema_errors(value, schema: dict, path: str = '$') -> list[str]:
    """Where `value` breaks `schema` (the JSON Schema keywords the view uses: type,
    properties, items), as a client validating the channel's schema would see it."""
    kinds = schema.get('type')
    kinds = [kinds] if isinstance(kinds, str) else kinds or []
    if kinds and not any(isinstance(value, JSON_TYPES[k]) and not (
            k in ('integer', 'number') and isinstance(value, bool)) for k in kinds):
        return [f'{path}: {value!r} is not {"/".join(kinds)}']
    errors = []
    for key, sub in schema.get('properties', {}).items():
        if isinstance(value, dict) and key in value:
            errors += schema_errors(value[key], sub, f'{path}.{key}')
    if 'items' in schema and isinstance(value, list):
        for i, item in enumerate(value):
            errors += schema_errors(item, schema['items'], f'{path}[{i}]')
    return errors


@pytest.mark.parametrize('x', [0.25, -0.0, float('nan'), float('inf'), -float('inf')])
def test_every_message_the_view_sends_is_valid_json_of_its_schema(x):
    """Non-finite floats (the diagnostics outside BALANCE are NaN) go out as null, which the
    schema admits; the text is strict JSON (no NaN token)."""
    sent = {views.JOINT_STATE_TYPE: views.joint_state(7, (x, 1.0, x, 2.0), x),
            views.REFERENCE_TYPE: views.reference(7, x, x, 0.5),
            views.FLOAT64_TYPE: views.scalar(x),
            views.STRING_TYPE: views.text('BALANCE')}
    for ros_type, message in sent.items():
        text = json.dumps(message, allow_nan=False)
        schema = json.loads(views.schema_bytes(ros_type))
        assert schema_errors(json.loads(text), schema) == [], (ros_type, message)
    assert views.scalar(x)['data'] == (x if math.isfinite(x) else None)
    assert schema_errors({'data': 'x'}, json.loads(views.schema_bytes(views.FLOAT64_TYPE)))


def _message_paths(node) -> list[str]:
    """Every string (value or key) in the layout that is a Foxglove message path on /rip."""
    out = []
    if isinstance(node, dict):
        for k, v in node.items():
            out += _message_paths(k) + _message_paths(v)
    elif isinstance(node, list):
        for v in node:
            out += _message_paths(v)
    elif isinstance(node, str) and node.startswith('/rip/'):
        out.append(node)
    return out


def test_the_shipped_layout_names_only_topics_of_rip_msgs():
    layout = json.loads(LAYOUT.read_text())
    paths = _message_paths(layout)
    assert paths
    ros_topics = {names.qualified(t) for t in (names.JOINT_STATES, names.TORQUE_CMD,
                                               names.REFERENCE, names.MODE,
                                               *map(names.diagnostic_topic, names.DIAGNOSTICS))}
    scene = names.qualified(names.LIVE_SCENE)
    # the view serves the ROS names; all but torque_cmd (1 kHz, every sample of which DDS
    # would deliver to the view: its plot line comes with a bag, the applied torque with
    # joint_states)
    assert set(views.view_topics()) == ros_topics - {names.qualified(names.TORQUE_CMD)}
    fields = {'/rip/joint_states': r'\.(position|velocity|effort)\[[01]\]',
              '/rip/reference': r'\.(positions|velocities|accelerations)\[0\]'}
    used = set()
    for path in paths:
        topic = re.match(r'(/rip/[A-Za-z0-9_/]+)', path).group(1)
        assert topic in ros_topics | {scene}, f'layout path {path!r}: no such topic in rip_msgs'
        used.add(topic)
        rest = path[len(topic):]
        if topic == scene:
            assert rest == ''
        else:
            assert re.fullmatch(fields.get(topic, r'\.data'), rest), path
    # every diagnostic, both angles, the torque, the mode and the scene are shown
    assert used == ros_topics | {scene}
    assert LAYOUT.read_text() == layout_text(), 'regenerate: python -m rip_live.layout'
    setup = configparser.ConfigParser()
    setup.read(LAYOUT.parent.parent / 'setup.cfg')
    assert setup['options.data_files']['share/rip_live/layouts'] == 'layouts/*.json'


def _launch_args(**kw):
    import argparse
    base = dict(set='sim', params=None, duration=None, lockstep=False, assignments=None,
                record=None, backend=None, live=False, live_port=None, live_params=False,
                live_bind=None, live_params_remote=False)
    base.update(kw)
    return argparse.Namespace(**base)


def test_launch_plan_with_live_adds_the_node_read_only_on_loopback():
    from rip_bringup.launch import plan
    nodes, _, parameters, _ = plan(_launch_args(live=True, lockstep=True, duration=5.0))
    assert [n.name for n in nodes] == ['plant', 'reference', 'controller', 'live']
    assert [n.module for n in nodes][-1] == 'rip_live.live_node'
    assert parameters['live'] == {}          # node defaults: 127.0.0.1:8765, params off
    assert parameters['controller']['use_sim_time'] is True
    nodes, _, parameters, _ = plan(_launch_args(live=True, live_port=9001, live_params=True,
                                                live_bind='0.0.0.0', live_params_remote=True,
                                                set='rig'))
    assert parameters['live'] == {'port': 9001, 'params': True, 'params_remote': True,
                                  'address': '0.0.0.0', 'allow_remote': True}
    nodes, _, _, _ = plan(_launch_args())
    assert 'live' not in [n.name for n in nodes]


def test_launch_plan_refuses_a_remote_address_without_the_option():
    from rip_bringup.errors import UsageError
    from rip_bringup.launch import plan
    with pytest.raises(UsageError, match='not loopback'):
        plan(_launch_args(live=True, assignments=['live.address=10.0.0.1']))
    with pytest.raises(UsageError, match='--live-params needs --live'):
        plan(_launch_args(live_params=True))
    with pytest.raises(UsageError, match='0..65535'):
        plan(_launch_args(live=True, live_port=70000))
    with pytest.raises(UsageError, match='ssh -L'):
        plan(_launch_args(live=True, live_params=True, live_bind='0.0.0.0'))
    with pytest.raises(UsageError, match='ssh -L'):
        plan(_launch_args(live=True, live_params=True,
                          assignments=['live.address=0.0.0.0', 'live.allow_remote=true']))
    with pytest.raises(UsageError, match='--live-params-remote needs --live-params'):
        plan(_launch_args(live=True, live_params_remote=True, live_bind='0.0.0.0'))
    _, _, parameters, _ = plan(_launch_args(live=True, live_params=True, live_bind='0.0.0.0',
                                            live_params_remote=True))
    assert parameters['live']['params_remote'] is True


def test_a_replay_refuses_live_params_with_one_line_before_anything_starts():
    import subprocess
    import sys
    run = subprocess.run([sys.executable, '-m', 'rip_bringup.cli', 'bag', 'play',
                          str(Path(__file__).parent / 'fixtures' / 'small_run'),
                          '--live', '--live-params'], capture_output=True, text=True, timeout=60)
    assert run.returncode == 2 and run.stdout == ''
    assert run.stderr.strip().splitlines() == [
        'rip bag: error: --live-params: a replay has no controller or reference to tune '
        '(the view of a bag is read-only; drop --live-params)']


# The view reads the serialized messages itself (rip_msgs.cdr): against rclpy's own
# serialization of the messages the stack publishes, and of messages it must refuse.
def _serialized(msg) -> bytes:
    from rclpy.serialization import serialize_message
    return serialize_message(msg)


@pytest.mark.parametrize('order', [(0, 1), (1, 0)])
def test_cdr_joint_state_reads_what_rclpy_wrote(order):
    from sensor_msgs.msg import JointState
    from rip_msgs import cdr
    from rip_msgs.convert import joint_fields_to_tuple, joint_state_to_tuple, make_joint_state
    msg = make_joint_state(1_234_567_890_123, (0.1, -3.0, 0.25, -1e-3), 0.5)
    msg.header.frame_id = 'base_odd'          # a string that leaves the next field unaligned
    msg.name = [msg.name[i] for i in order]
    for field in ('position', 'velocity', 'effort'):
        setattr(msg, field, [getattr(msg, field)[i] for i in order])
    fields = cdr.joint_state(_serialized(msg))
    assert joint_fields_to_tuple(*fields) == joint_state_to_tuple(msg)
    empty = JointState(name=list(names.JOINT_NAMES), position=[0.0, 1.0], velocity=[2.0, 3.0])
    assert joint_fields_to_tuple(*cdr.joint_state(_serialized(empty)))[2] == 0.0   # no effort


def test_cdr_reference_float_and_string_read_what_rclpy_wrote():
    from std_msgs.msg import Float64, String
    from trajectory_msgs.msg import JointTrajectoryPoint
    from rip_msgs import cdr
    from rip_msgs.convert import make_reference, reference_time_ns, reference_to_tuple
    point = make_reference(12.345, 0.5, -0.25, 1.5)
    point.effort = [7.0]
    *fields, time_ns = cdr.reference_point(_serialized(point))
    assert tuple(f[0] for f in fields) == reference_to_tuple(point)
    assert time_ns == reference_time_ns(point)
    assert cdr.reference_point(_serialized(JointTrajectoryPoint()))[:3] == ((), (), ())
    assert cdr.float64(_serialized(Float64(data=-2.5e-7))) == -2.5e-7
    assert cdr.float64(b'\x00\x00\x00\x00' + struct.pack('>d', 1.5)) == 1.5   # big-endian
    assert cdr.string(_serialized(String(data='SWING_UP'))) == 'SWING_UP'


def test_cdr_refuses_bytes_that_are_not_the_message():
    # rip_msgs raises its own root's error; the live view reports it as rip_live's
    from std_msgs.msg import Float64
    from rip_live.errors import CdrError, LiveViewError
    from rip_live.live_node import decoded
    from rip_msgs import cdr
    from rip_msgs.errors import ConversionError
    raw = _serialized(Float64(data=1.0))
    for read, data, reason in [
            (cdr.float64, raw[:8], 'ends at byte 8'),
            (cdr.float64, b'', 'not a CDR message'),
            (cdr.joint_state, raw, 'ends at byte 12'),      # a Float64 read as a JointState
            (cdr.string, raw, 'string of 0 bytes does not fit')]:   # the double's low word
        with pytest.raises(cdr.CdrError, match=reason) as refused:
            read(data)
        assert isinstance(refused.value, ConversionError)
        with pytest.raises(CdrError, match=reason) as refused:
            decoded(read, data)
        assert isinstance(refused.value, LiveViewError)
    assert decoded(cdr.float64, raw) == 1.0
