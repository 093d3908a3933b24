# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Figures of a fit: the twin against the recording over the held-out part."""

from __future__ import annotations

from pathlib import Path


def plot_validation(result, out_dir: str | Path) -> list[Path]:
    """validation_<i>.png per validated recording: q1, q2 recorded vs simulated, torque."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for i, v in enumerate(result.validation):
        t = v.t - v.t[0]
        fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
        for ax, col, label in ((axes[0], 0, 'arm q1 [rad]'), (axes[1], 1, 'pendulum q2 [rad]')):
            ax.plot(t, v.recorded[:, col], label='recorded', lw=1.6)
            ax.plot(t, v.simulated[:, col], '--', label='identified model (twin)', lw=1.2)
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
        axes[0].legend(loc='upper right', fontsize=8)
        axes[0].set_title(f'held-out part of {Path(v.source).name}: rms error arm '
                          f'{v.rms["arm"]:.4f} rad, pendulum {v.rms["pendulum"]:.4f} rad',
                          fontsize=9)
        axes[2].plot(t, v.torque, lw=1.0, color='k')
        axes[2].set_ylabel('applied torque [N m]')
        axes[2].set_xlabel('time in the held-out part [s]')
        axes[2].grid(alpha=0.3)
        fig.tight_layout()
        path = out / f'validation_{i}.png'
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    return written
