# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Paper-style figures (Figs. 4-7) from a closed-loop series, written as PNG files.

tracking.png    arm angle q1 against q_d, pendulum angle q2 (wrapped), torque u, mode timeline
adaptation.png  F_hat, G_hat and the weight norms |W_f|, |W_g| of the two networks

`events` are (time [s], label) pairs drawn as vertical lines on every axis, e.g. parameter
changes found in a bag.
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use(os.environ.get('MPLBACKEND', 'Agg'))
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rip_controller.tracking import wrap_angles  # noqa: E402
from rip_msgs.names import MODE_COLOURS, MODES  # noqa: E402


def _mark_events(axes, events) -> None:
    for ax in axes:
        for t, _ in events:
            ax.axvline(t, color='#7a5195', lw=0.8, ls='--', alpha=0.7)
    if events:
        top = axes[0]
        for t, label in events:
            top.annotate(label, (t, 1.0), xycoords=('data', 'axes fraction'), rotation=90,
                         fontsize=6, va='top', ha='right', color='#7a5195')


def _mode_strip(ax, time: np.ndarray, mode: np.ndarray) -> None:
    if not len(time):
        return
    change = np.nonzero(np.diff(mode))[0] + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [len(time) - 1]])
    for s, e in zip(starts, ends):
        name = MODES[int(mode[s])] if np.isfinite(mode[s]) else 'IDLE'
        ax.axvspan(time[s], time[e], color=MODE_COLOURS[name], lw=0)
    ax.set_yticks([])
    ax.set_ylabel('mode')
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in MODE_COLOURS.values()]
    ax.legend(handles, MODE_COLOURS.keys(), ncol=4, fontsize=7, loc='upper right')


def _finish(fig, data_axes, path: Path, title: str, events) -> Path:
    """Grid, event marks and title on the data axes; save and close."""
    _mark_events(data_axes, events)
    for ax in data_axes:
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_tracking(series: dict, path: Path, title: str, events=()) -> Path:
    t = np.asarray(series['time'])
    fig, axes = plt.subplots(4, 1, sharex=True, figsize=(8, 8),
                             gridspec_kw={'height_ratios': [3, 3, 3, 0.6]})
    axes[0].plot(t, series['q_d'], 'k--', lw=1, label='q_d (reference)')
    axes[0].plot(t, series['q1'], 'C0', lw=1.2, label='q1 (arm)')
    axes[0].set_ylabel('arm angle [rad]')
    axes[0].legend(fontsize=8, loc='upper right')
    axes[1].plot(t, wrap_angles(series['q2']), 'C3', lw=1.0)
    axes[1].set_ylabel('pendulum q2 [rad]\n(0 = upright)')
    axes[2].plot(t, series['torque'], 'C2', lw=0.8)
    axes[2].set_ylabel('torque u [N m]')
    _mode_strip(axes[3], t, np.asarray(series['mode']))
    axes[3].set_xlabel('time [s]')
    return _finish(fig, axes[:3], path, title, events)


def plot_adaptation(series: dict, path: Path, title: str, events=()) -> Path:
    t = np.asarray(series['time'])
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 7))
    axes[0].plot(t, series['F_hat'], 'C1', lw=0.8)
    axes[0].set_ylabel('F_hat [rad/s^2]')
    axes[1].plot(t, series['G_hat'], 'C4', lw=0.8)
    axes[1].set_ylabel('G_hat [rad/(s^2 N m)]')
    axes[2].plot(t, series['Wf_norm'], 'C1', lw=1, label='|W_f|')
    axes[2].plot(t, series['Wg_norm'], 'C4', lw=1, label='|W_g|')
    axes[2].set_ylabel('weight norm')
    axes[2].legend(fontsize=8)
    axes[2].set_xlabel('time [s]')
    return _finish(fig, axes, path, title, events)


def write_figures(series: dict, out_dir, title: str, events=()) -> list[Path]:
    """Both figures into out_dir (created); returns their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = [plot_tracking(series, out / 'tracking.png', title, events)]
    if all(k in series for k in ('F_hat', 'G_hat', 'Wf_norm', 'Wg_norm')):
        paths.append(plot_adaptation(series, out / 'adaptation.png', title, events))
    return paths
