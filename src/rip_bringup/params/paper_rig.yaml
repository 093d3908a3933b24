# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
# The paper's experiment (Section 4.2): 100 Hz (the driver's default sample_rate) and the
# experimental gains.
#   rip launch rig --params src/rip_bringup/params/paper_rig.yaml
# In simulation these gains balance and track, but hold the command at the 1 N m torque
# limit much of the time (the paper's u was most likely amplifier volts): the study is
# `sweep_paper_gains` on the results pages (docs/how-to/robustness-sweep.md).
# Only what differs from the code defaults is here (all of them: docs/reference/parameters.md).
/rip/reference:
  ros__parameters:
    frequency: 0.5      # rad/s (case 2); 1.5 for case 3

/rip/controller:
  ros__parameters:
    k1: 2.0
    k2: 25.0
    k3: 75.0
    K_f: -0.85
    K_g: -0.65
    k_wf: 0.45
    k_wg: 0.5
    control_rate: 100.0    # Hz, the loop's sample rate (LQR catch design, gain checks)
