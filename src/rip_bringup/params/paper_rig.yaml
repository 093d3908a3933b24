# The paper's experiment (Section 4.2): 100 Hz and the experimental gains.
#   rip launch rig --params src/rip_bringup/params/paper_rig.yaml
# Measured in simulation with these gains: rig-100hz balanced, rms e1 0.044 rad, but 59 %
# of the samples at the 1 N m torque limit (the paper's u was most likely amplifier volts);
# swing-up at 100 Hz from hanging (q_d = 0.5 sin 0.5t) caught at 2.29 s and balanced
# (rms e1 0.041 rad), 58 % saturated.
/rip/driver:
  ros__parameters:
    sample_rate: 100.0     # Hz
    torque_limit: 1.0      # N m
    arm_soft_limit: 3.0    # rad

/rip/reference:
  ros__parameters:
    type: sine
    amplitude: 0.5      # rad
    frequency: 0.5      # rad/s (case 2); 1.5 for case 3
    rate: 100.0         # Hz

/rip/controller:
  ros__parameters:
    k1: 2.0
    k2: 25.0
    k3: 75.0
    K_f: -0.85
    K_g: -0.65
    k_wf: 0.45
    k_wg: 0.5
    law: adaptive
    control_rate: 100.0    # Hz, the loop's sample rate (LQR catch design, gain checks)
    delay_samples: 0        # periods from sampling to the command acting (predictor)
    u_max: 1.0              # N m
    stale_timeout: 0.05     # s: five samples at 100 Hz
    diagnostics_rate: 100.0 # Hz
