# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
# Rig set (rip launch rig): driver, reference and controller at 250 Hz, on the card
# (the driver's default backend, nidaqmx; rip launch rig --backend sim for the model behind
# the same driver), hardware-timed, with the paper's simulation gains (the defaults).
# Only what differs from the code defaults is here (all of them: docs/reference/parameters.md).
#
# The paper's rig sampled at 100 Hz; paper_rig.yaml has that experiment, and the catch (a
# discrete LQR designed for the loop's period) works there too. This set runs at 250 Hz:
# more samples for the velocities differenced from 4000-count encoders, so less noise in the
# torque. Both rates are validated by `rip scenario sweep` (docs/how-to/robustness-sweep.md).
# Keep control_rate equal to the driver's sample_rate; delay_samples 0 (the default) fits
# the driver's loop, which writes each command on arrival, within the period it answers.
#
# Gains: the paper's experimental gains (k1=2, k2=25, k3=75) hold the command at the torque
# limit most of the time in simulation: the paper's u was very likely amplifier volts, not
# N m, so its G and gains live on another scale.
/rip/driver:
  ros__parameters:
    sample_rate: 250.0     # Hz
    velocity_cutoff_hz: 30.0   # Hz: one count per sample is 0.39 rad/s at 250 Hz

/rip/reference:
  ros__parameters:
    frequency: 0.5      # rad/s, the paper's experimental case 2

/rip/controller:
  ros__parameters:
    control_rate: 250.0    # Hz, the loop's sample rate (LQR catch design, gain checks)
