# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Names of the graph: namespace, nodes, topics, joints, and what each topic and service carries.

No other module spells a topic. TOPICS and SERVICES at the end say the type and content of
each; the reference page docs/reference/topics.md is written from them
(rip_bringup.reference_pages).

Topic names are relative; every node of the stack runs in NAMESPACE, so e.g. JOINT_STATES
resolves to /rip/joint_states. SI units and REP-103 throughout.
"""

from __future__ import annotations

from dataclasses import dataclass

NAMESPACE = '/rip'

# Node names (the executables of the same name live in the packages given).
PLANT_NODE = 'plant'             # rip_sim/plant
DRIVER_NODE = 'driver'           # rip_driver/daq_driver
REFERENCE_NODE = 'reference'     # rip_controller/reference
CONTROLLER_NODE = 'controller'   # rip_controller/controller
RECORDER_NODE = 'recorder'       # rip_bag/recorder
PLAYER_NODE = 'player'           # rip bag play
LIVE_NODE = 'live'               # rip_live/live (the Foxglove live view)
LIVE_SAMPLER_NODE = '_live_sampler'  # its subscriptions at the display rate; hidden ('_')

# Controller modes as published on controller/mode; recorded series store the index.
MODES = ('IDLE', 'SWING_UP', 'BALANCE', 'SAFE')
# How every view shows them (the figures, the live view's scene, the Foxglove layout), sRGB.
MODE_COLOURS = {'IDLE': '#bbbbbb', 'SWING_UP': '#f2c14e', 'BALANCE': '#5fad56',
                'SAFE': '#d1495b'}

ARM_JOINT = 'arm_joint'
PENDULUM_JOINT = 'pendulum_joint'
JOINT_NAMES = (ARM_JOINT, PENDULUM_JOINT)

JOINT_STATES = 'joint_states'
# A copy of the first joint_states sample of each display period (plant, driver, bag player;
# rip_core.display), what the live view reads instead of the loop's 1 kHz topic. Hidden (the
# leading '_'): a recorder of every topic leaves it out.
DISPLAY_JOINT_STATES = '_display/joint_states'
# The same for the controller's diagnostics: one message per display period holding all of
# DIAGNOSTICS of one control step (rip_msgs.cdr.DISPLAY_DIAGNOSTICS), from the controller and
# the bag player, what the live view reads instead of the seven controller/<d> topics.
DISPLAY_DIAGNOSTICS = '_display/diagnostics'
TORQUE_CMD = 'torque_cmd'
REFERENCE = 'reference'
# A reference point pairs with the joint_states sample whose stamp is within this of the
# point's time (time_from_start): the controller node and the bag analysis both pair so.
MATCH_TOLERANCE_NS = 1000
# Real time: the reference node publishes at its own rate (below the loop's); the controller
# carries the latest point forward to each sample along its own derivatives, by the time from
# the point's arrival to the sample's, at most this long (rip_controller.carry.carry_reference;
# the bag analysis does the same with the recorder's receive times).
REFERENCE_CARRY_MAX_NS = 50_000_000
DISTURBANCE = 'disturbance'
MODE = 'controller/mode'
DRIVER_FAULT = 'driver/fault'
DRIVER_TIMING = 'driver/timing'  # rip_driver.driver_loop.DriverLoop.timing_counts()
# The rig's volts for the motor's identification (rip_ident.motor). A topic of its own rather
# than joint_states' effort: effort is a torque [N m] per joint by contract, and the
# controller checks effort[0] against the torque it sent. Float64 carries no stamp: a reader
# pairs each message with the joint_states published just before it (source timestamps).
DRIVER_VOLTAGE = 'driver/voltage'
DRIVER_RESET = 'driver/reset'    # service std_srvs/Trigger: clear the driver's latched fault
# A driver/fault that starts with one of these clears itself: the command watchdog's when
# torque_cmd flows again, the lifecycle's when the driver is activated (inactive: no torque,
# or braking the arm on deactivate). Every other fault stops the controller (SAFE until
# controller/reset).
WATCHDOG_FAULT_PREFIX = 'watchdog:'
INACTIVE_FAULT_PREFIX = 'inactive:'
SELF_CLEARING_FAULT_PREFIXES = (WATCHDOG_FAULT_PREFIX, INACTIVE_FAULT_PREFIX)
CLOCK = '/clock'
# The live view's 3D scene (foxglove.SceneUpdate), served over the Foxglove WebSocket only:
# never a ROS topic. Its other channels carry the ROS topics' own names and fields.
LIVE_SCENE = 'live/scene'

# rip_ident's experiment node; ident/phase: std_msgs/String (qos.EVENTS_LATCHED_QOS), one per
# phase change: '<phase> <stamp ns of the sample where it begins>'
IDENT_EXPERIMENT_NODE = 'experiment'   # rip_ident/ident_experiment
IDENT_PHASE = 'ident/phase'

# std_msgs/Int64 from the recorder in lock-step: the publication sequence number of the
# latest joint_states it has taken; the plant holds the next sample while it is too far ahead.
RECORDER_PROGRESS = 'recorder/progress'

# Services of the controller node, each a std_srvs/Trigger.
CONTROLLER_RESET = 'controller/reset'   # weights back to W0, re-arm: any mode (SAFE too) -> IDLE
CONTROLLER_START = 'controller/start'   # IDLE -> SWING_UP, for autostart:=false
# Standard ROS topics every node publishes (recorded with the /rip topics).
ROSOUT = '/rosout'                      # rcl_interfaces/msg/Log
PARAMETER_EVENTS = '/parameter_events'  # rcl_interfaces/msg/ParameterEvent

# The controller's diagnostics, each a std_msgs/Float64 on controller/<name> (TOPICS).
DIAGNOSTICS = ('y', 'e1', 'e2', 'F_hat', 'G_hat', 'Wf_norm', 'Wg_norm')


def diagnostic_topic(name: str) -> str:
    """controller/<name> for one of DIAGNOSTICS."""
    if name not in DIAGNOSTICS:
        raise KeyError(f'unknown diagnostic {name!r}; known: {", ".join(DIAGNOSTICS)}')
    return f'controller/{name}'


def qualified(topic: str) -> str:
    """Return the absolute name of a relative topic in NAMESPACE (absolute names pass through)."""
    return topic if topic.startswith('/') else f'{NAMESPACE}/{topic}'


@dataclass(frozen=True)
class Interface:
    """A topic or service of the graph, for the reference: its name, type and content."""

    name: str      # relative to NAMESPACE unless it starts with '/'
    type: str      # package/Type, ', latched' for transient-local QoS (rip_msgs.qos)
    content: str   # what it carries, in which units, and who publishes it


_DISPLAY_PERIOD = 'each 1/`display_copy_rate` of sample time'
TOPICS = (
    Interface(JOINT_STATES, 'sensor_msgs/JointState',
              f'`{ARM_JOINT}`, `{PENDULUM_JOINT}`: position rad, velocity rad/s, effort '
              '[applied arm torque N m, 0]; stamp = the sample time (plant, driver, '
              '`rip bag play`)'),
    Interface(DISPLAY_JOINT_STATES, 'sensor_msgs/JointState',
              f'the display copy for the live view: the first `{JOINT_STATES}` sample of '
              f'{_DISPLAY_PERIOD}, the same bytes (plant, driver, `rip bag play`; hidden: a '
              'recorder of every topic leaves it out, `ros2 topic list '
              '--include-hidden-topics` shows it)'),
    Interface(TORQUE_CMD, 'std_msgs/Float64', 'commanded arm torque, N m (controller)'),
    Interface(REFERENCE, 'trajectory_msgs/JointTrajectoryPoint',
              "the arm's q_d rad, q_d' rad/s, q_d'' rad/s^2; time_from_start = the "
              "reference's time (reference)"),
    Interface(DISTURBANCE, 'std_msgs/Float64',
              'torque on the pendulum, N m, held until the next message (read by the plant '
              'only)'),
    Interface(MODE, 'std_msgs/String, latched', f'{", ".join(MODES)} (controller)'),
    *(Interface(f'controller/{d}', 'std_msgs/Float64',
                f'{what} (controller, at `diagnostics_rate`; NaN outside BALANCE)')
      for d, what in (
        ('y', 'the filtered tracking error y of eq. (17), rad/s'),
        ('e1', 'the arm tracking error e1 of eq. (11), rad'),
        ('e2', 'the pendulum tracking error e2 of eq. (11), rad'),
        ('F_hat', 'the neural estimate of F (eq. 26), rad/s^2'),
        ('G_hat', 'the neural estimate of G (eq. 27, after Remark 2), rad/(s^2 N m)'),
        ('Wf_norm', "the Euclidean norm of the F network's output weights"),
        ('Wg_norm', "the Euclidean norm of the G network's output weights"))),
    Interface(DISPLAY_DIAGNOSTICS, 'std_msgs/Float64MultiArray',
              'the display copy of the diagnostics for the live view: the seven of the first '
              f'control step of {_DISPLAY_PERIOD} in one message, after its stamp [s]; one '
              f'dimension labelled `stamp,{",".join(DIAGNOSTICS)}` (controller, `rip bag '
              'play`; hidden)'),
    Interface(DRIVER_FAULT, 'std_msgs/String, latched',
              "'' when healthy, else the driver's fault; one that starts with "
              f"`{WATCHDOG_FAULT_PREFIX}` or `{INACTIVE_FAULT_PREFIX}` clears itself"),
    Interface(DRIVER_TIMING, 'std_msgs/String, latched',
              "the driver's timing in force and its counts of cycles, late cycles, missed "
              'samples, stale commands and late writes (at start, then at most once a second '
              'when a count changes)'),
    Interface(DRIVER_VOLTAGE, 'std_msgs/Float64',
              f'the DAQ output voltage, V, polarity included: its mean over the period that '
              f'ended at each `{JOINT_STATES}` sample, published right after it (driver only; '
              'for `rip ident fit`)'),
    Interface(CLOCK, 'rosgraph_msgs/Clock', 'the sample time, published by the plant in '
              'lock-step only'),
    Interface(IDENT_PHASE, 'std_msgs/String, latched',
              "the identification experiment's phase changes: `<phase> <stamp ns of the "
              "sample where it begins>`"),
    Interface(RECORDER_PROGRESS, 'std_msgs/Int64',
              f'lock-step only: the publication sequence number of the latest `{JOINT_STATES}` '
              'the recorder has taken; the plant holds the next sample while it is too far '
              'ahead'),
    Interface(ROSOUT, 'rcl_interfaces/Log', "every node's log (recorded with the `/rip` "
              'topics)'),
    Interface(PARAMETER_EVENTS, 'rcl_interfaces/ParameterEvent',
              "every node's parameter changes (recorded: `rip bag analyze` shows them)"),
    Interface(LIVE_SCENE, 'foxglove.SceneUpdate',
              "the live view's 3D scene, served over the Foxglove WebSocket only, never a ROS "
              'topic; the view\'s other channels carry the ROS topics\' own names'),
)
SERVICES = (
    Interface(CONTROLLER_RESET, 'std_srvs/Trigger',
              'weights back to W0 and re-arm: any mode (SAFE too) -> IDLE'),
    Interface(CONTROLLER_START, 'std_srvs/Trigger', 'IDLE -> SWING_UP when `autostart` is false'),
    Interface(DRIVER_RESET, 'std_srvs/Trigger', "clear the driver's latched arm-limit fault"),
    Interface('driver/change_state', 'lifecycle_msgs/ChangeState',
              'the driver is a lifecycle node, as `ros2 lifecycle` uses it (also '
              '`driver/get_state`, `driver/get_available_states`, '
              '`driver/get_available_transitions`, `driver/get_transition_graph` and the '
              'topic `driver/transition_event`)'),
)
