# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Names of the graph: namespace, nodes, topics, joints.

No other module spells a topic.

Topic names are relative; every node of the stack runs in NAMESPACE, so e.g. JOINT_STATES
resolves to /rip/joint_states. SI units and REP-103 throughout.

| topic             | type                                 | content                              |
|-------------------|--------------------------------------|--------------------------------------|
| joint_states      | sensor_msgs/JointState               | [arm, pendulum] position rad,        |
|                   |                                      | velocity rad/s, effort [applied arm  |
|                   |                                      | torque N m, 0]                       |
| _display/         | sensor_msgs/JointState               | the display copy: the first          |
|   joint_states    |                                      | joint_states sample of each display  |
|                   |                                      | period, for the live view (hidden;   |
|                   |                                      | rip_core.display)                    |
| torque_cmd        | std_msgs/Float64                     | commanded arm torque, N m            |
| reference         | trajectory_msgs/JointTrajectoryPoint | arm q_d, q_d', q_d'' (rad, rad/s,    |
|                   |                                      | rad/s^2)                             |
| disturbance       | std_msgs/Float64                     | torque on the pendulum, N m (sim     |
|                   |                                      | only)                                |
| controller/mode   | std_msgs/String (latched)            | IDLE, SWING_UP, BALANCE, SAFE        |
| controller/<d>    | std_msgs/Float64                     | diagnostics, see DIAGNOSTICS         |
| _display/         | std_msgs/Float64MultiArray           | the display copy of the diagnostics: |
|   diagnostics     |                                      | stamp [s] and DIAGNOSTICS of the     |
|                   |                                      | first control step of each display   |
|                   |                                      | period, for the live view (hidden;   |
|                   |                                      | rip_msgs.cdr.DISPLAY_DIAGNOSTICS)    |
| driver/fault      | std_msgs/String (latched)            | '' when healthy, else the fault      |
|                   |                                      | reason                               |
| driver/timing     | std_msgs/String (latched)            | the driver's timing and late-cycle   |
|                   |                                      | counts                               |
| driver/voltage    | std_msgs/Float64                     | DAQ output voltage V, one per        |
|                   |                                      | joint_states sample, published right |
|                   |                                      | after it: the mean over the period   |
|                   |                                      | that ended at the sample             |
|                   |                                      | (effort[0]'s period), polarity       |
|                   |                                      | included                             |
| /clock            | rosgraph_msgs/Clock                  | sample time, lock-step simulation    |
|                   |                                      | only                                 |
| recorder/progress | std_msgs/Int64                       | lock-step: joint_states taken        |
|                   |                                      | (sequence)                           |

Services: controller/reset, controller/start and driver/reset (std_srvs/Trigger), see below.
"""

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
# the point's arrival to the sample's, at most this long (rip_msgs.carry.carry_reference;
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

# Controller diagnostics, each a std_msgs/Float64 on controller/<name>:
#   y        filtered tracking error of eq. (17)           [rad/s]
#   e1, e2   arm and pendulum tracking errors, eq. (11)     [rad]
#   F_hat    neural estimate of F (eq. 26)                  [rad/s^2]
#   G_hat    neural estimate of G (eq. 27), after Remark 2  [rad/(s^2 N m)]
#   Wf_norm  Euclidean norm of the F network output weights
#   Wg_norm  Euclidean norm of the G network output weights
DIAGNOSTICS = ('y', 'e1', 'e2', 'F_hat', 'G_hat', 'Wf_norm', 'Wg_norm')


def diagnostic_topic(name: str) -> str:
    """controller/<name> for one of DIAGNOSTICS."""
    if name not in DIAGNOSTICS:
        raise KeyError(f'unknown diagnostic {name!r}; known: {", ".join(DIAGNOSTICS)}')
    return f'controller/{name}'


def qualified(topic: str) -> str:
    """Return the absolute name of a relative topic in NAMESPACE (absolute names pass through)."""
    return topic if topic.startswith('/') else f'{NAMESPACE}/{topic}'
