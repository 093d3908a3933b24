# Simulated set (rip launch sim): the paper's simulation (Section 4.1) with ideal sensors at
# 1 kHz. Load with:  python -m <node module> --ros-args --params-file sim.yaml
# Float parameters may be written without a decimal point (the nodes widen them).
/rip/plant:
  ros__parameters:
    # lumped model of eq. (1), the paper's values
    P1: 0.0619      # kg m^2
    P2: 0.0149      # kg m^2
    P3: 0.0185      # kg m^2
    P4: 0.0131      # kg m^2
    P5: 0.5076      # N m
    P6: 0.0083      # N m s/rad
    P7: 0.0007      # N m s/rad
    sample_rate: 1000.0         # Hz
    plant_dt: 0.001             # s, RK4 step
    counts_per_rev: 0           # 0 = continuous angles
    angle_noise_std: 0.0        # rad
    velocity_from_angles: false
    initial_state: [0.0, 3.141592653589793, 0.0, 0.0]   # hanging at rest
    torque_limit: 1.0           # N m
    command_timeout: 0.02       # s, watchdog

/rip/reference:
  ros__parameters:
    type: sine
    amplitude: 0.5      # rad
    frequency: 1.0      # rad/s
    offset: 0.0         # rad
    rate: 100.0         # Hz (real time; the controller carries each point to its samples)

/rip/controller:
  ros__parameters:
    # the paper's simulation gains
    k1: 1.0
    k2: 5.0
    k3: 18.0
    K_f: -10.0
    K_g: -2.5
    k_wf: 0.1
    k_wg: 0.35
    law: adaptive
    control_rate: 1000.0    # Hz, the loop's sample rate (LQR catch design, gain checks)
    delay_samples: 0        # periods from sampling to the command acting (predictor)
    u_max: 1.0              # N m
    stale_timeout: 0.05     # s
    diagnostics_rate: 100.0 # Hz
