# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
rip_driver: the rig driver and its safety layer.

NI-DAQmx or a simulated DAQ behind one interface.

Pure core (no rclpy): encoders (counts -> angles; the motor model is rip_model.motor), safety
(watchdog, limits, latched arm soft limit), sample_clock (software timing, late cycles),
daq (backend interface) with nidaqmx_daq and sim_daq, backends (the backends by name),
driver_loop (one cycle), rig_check (bench sign checks) and realtime (thread scheduling).
Only driver_node imports rclpy.
"""
