# Rig set (rip launch rig): the paper's experimental gains (Section 4.2) at the rig's 100 Hz.
# The driver's own parameters (/rip/driver) are documented by rip_driver.
/rip/reference:
  ros__parameters:
    type: sine
    amplitude: 0.5      # rad
    frequency: 1.0      # rad/s
    rate: 100.0         # Hz, the rig's sample rate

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
    stale_timeout: 0.05     # s: five samples at 100 Hz
    diagnostics_rate: 100.0 # Hz
