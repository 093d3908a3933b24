# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The reference point carried forward from its arrival to a sample, without rclpy.

In real time the reference node publishes at its own rate and the controller node carries
the latest point to each sample; the bag analysis does the same with the recorder's receive
times. Both call carry_reference, so a recording is analysed by the rule that made it.
"""

import numpy as np

from rip_msgs.names import REFERENCE_CARRY_MAX_NS


def carry_reference(reference, elapsed_ns):
    """
    Return the reference point (q_d, q_d', q_d'') carried forward by elapsed_ns [ns].

    The second-order Taylor step along the point's own derivatives, with the elapsed time
    clipped to [0, names.REFERENCE_CARRY_MAX_NS]; numbers or numpy arrays (the bag analysis).
    """
    q, v, a = reference
    dt = (min(max(elapsed_ns, 0), REFERENCE_CARRY_MAX_NS)
          if isinstance(elapsed_ns, (int, float)) or np.ndim(elapsed_ns) == 0
          else np.clip(elapsed_ns, 0, REFERENCE_CARRY_MAX_NS)) * 1e-9
    return q + (v + 0.5 * a * dt) * dt, v + a * dt, a
