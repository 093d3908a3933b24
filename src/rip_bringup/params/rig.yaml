# Rig set (rip launch rig): driver, reference and controller at 250 Hz.
#
# The paper's rig sampled at 100 Hz; paper_rig.yaml has that experiment, and the catch (a
# discrete LQR designed for the loop's period) works there too. This set runs at 250 Hz:
# more samples for the velocities differenced from 4000-count encoders, so less noise in the
# torque. Both rates are validated by `rip scenario sweep` (docs/how-to/robustness-sweep.md).
# Keep control_rate equal to the driver's sample_rate; delay_samples 0 fits the driver's loop
# (hardware- or software-timed), which writes each command on arrival, within the period it
# answers.
#
# Gains: the paper's simulation gains. Its experimental gains (k1=2, k2=25, k3=75) put the
# command at the 1 N m limit 72 % of the time in the 100 Hz simulation - the paper's u was
# very likely amplifier volts, not N m, so its G and gains live on another scale.
/rip/driver:
  ros__parameters:
    backend: nidaqmx       # or sim: rip launch rig --backend sim
    sample_rate: 250.0     # Hz
    timing: hardware       # the card's sample clock paces the loop; software: the host's clock
    velocity_cutoff_hz: 30.0   # Hz: one count per sample is 0.39 rad/s at 250 Hz
    torque_limit: 1.0      # N m
    arm_soft_limit: 3.0    # rad, latched fault beyond it (reset: driver/reset)

/rip/reference:
  ros__parameters:
    type: sine
    amplitude: 0.5      # rad
    frequency: 0.5      # rad/s, the paper's experimental case 2
    rate: 100.0         # Hz (the controller carries each point to its samples)

/rip/controller:
  ros__parameters:
    k1: 1.0
    k2: 5.0
    k3: 18.0
    K_f: -10.0
    K_g: -2.5
    k_wf: 0.1
    k_wg: 0.35
    law: adaptive
    control_rate: 250.0    # Hz, the loop's sample rate (LQR catch design, gain checks)
    delay_samples: 0        # periods from sampling to the command acting (predictor)
    u_max: 1.0              # N m
    stale_timeout: 0.05     # s
    diagnostics_rate: 100.0 # Hz
