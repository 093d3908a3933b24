# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
# Simulated set (rip launch sim): the paper's simulation (Section 4.1) with ideal sensors at
# 1 kHz, which is what the nodes' code defaults are: the paper's P, gains and reference.
# Every default is listed in docs/reference/parameters.md (generated from the code). This
# file holds only what the set runs differently from them; tests/test_registry.py refuses
# a value here that equals its default, so a changed default always takes effect.
# Load with:  python -m <node module> --ros-args --params-file sim.yaml
# Float parameters may be written without a decimal point (the nodes widen them).
/rip/plant:
  ros__parameters: {}

/rip/reference:
  ros__parameters: {}

/rip/controller:
  ros__parameters: {}
