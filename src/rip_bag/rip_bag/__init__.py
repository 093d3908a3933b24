# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
rip_bag: MCAP bags in the rosbag2 layout - record, replay, inspect, recover, read.

Modules (each one topic):
  recorder_node  the `recorder` node / `rip bag record`: its start, stop and command line
  recorder       what is recorded: topic scan, lock-step start and pacing, flushes, records
  topic_stats    per recorded topic: the message into the bag, losses, lateness, latency
  recording_result  a finished recording and its per-topic table
  capture        raw subscriptions drained through one wait set (the recorder's hot path)
  writer         BagWriter: MCAP file (profile ros2) + metadata.yaml
  reader         BagReader: messages of a finished bag as bytes, ROS messages, tuples or columns
  columns, cdr   topics as numpy columns; the graph's fixed-layout CDR decoded with numpy
  player         `rip bag play`: republish with the recorded timing and QoS
  info           `rip bag info`: what a bag holds
  scan, recover  reading damaged files record by record; `rip bag recover`
  msgdef         message definitions (rosbag2 text form) and classes by type name
  qos            the offered_qos_profiles format and the QoS used to record and play
  bag_metadata   metadata.yaml (rosbag2 version 9) and per-topic facts
  runinfo        run facts stored in the bag (rip_run, rip_params records)
  param_fetch    other nodes' parameters through their standard services
  layout         bag directory naming and resolving what a user names
  options        shared command-line options
  errors         BagError and its subclasses
"""
