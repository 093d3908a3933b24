"""
Figures of a robustness sweep (rip_analysis.sweep), written as PNG files.

balanced_fraction.png   balanced fraction per condition (bars, with the draws' count)
swing_up_time.png       histogram of the swing-up time per condition (draws that never caught
                        are counted in the legend, not drawn)
rms_e1.png              histogram of the rms arm tracking error per condition (log bins)
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import matplotlib

matplotlib.use(os.environ.get('MPLBACKEND', 'Agg'))
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

MAX_LEGEND = 12


def _histograms(ax, per_condition, labels, key, log: bool) -> None:
    series = [[r[key] for r in runs if r[key] is not None and math.isfinite(r[key])]
              for runs in per_condition]
    values = [v for s in series for v in s]
    if not values:
        ax.text(0.5, 0.5, 'no values', ha='center', va='center', transform=ax.transAxes)
        return
    lo, hi = min(values), max(values)
    if log:
        lo = max(lo, 1e-6)
        bins = np.geomspace(lo, max(hi, lo * 1.01), 30)
        ax.set_xscale('log')
    else:
        bins = np.linspace(lo, hi if hi > lo else lo + 1.0, 30)
    for s, label, runs in zip(series, labels, per_condition):
        missing = sum(not r['caught'] for r in runs)
        extra = f' ({missing} never)' if key == 'swing_up_time_s' and missing else ''
        ax.hist(np.clip(s, bins[0], bins[-1]), bins=bins, histtype='step', lw=1.2,
                label=label + extra)
    ax.set_ylabel('draws')
    if len(labels) <= MAX_LEGEND:
        ax.legend(fontsize=6)


def write_sweep_figures(conditions: list[dict], per_condition: list[list[dict]],
                        labels: list[str], directory, title: str = '') -> list[Path]:
    """
    Return the three figures above.

    `per_condition[i]` are the draw results of `conditions[i]`.
    """
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    paths = []

    fig, ax = plt.subplots(figsize=(max(6.0, 0.5 * len(conditions) + 2.0), 4.5))
    x = np.arange(len(conditions))
    fractions = [c['balanced_fraction'] or 0.0 for c in conditions]
    ax.bar(x, fractions, color='#5fad56')
    for xi, c in zip(x, conditions):
        ax.text(xi, 1.01, f'{c["draws"]}', ha='center', va='bottom', fontsize=6)
    ax.set_xticks(x, labels, rotation=60, ha='right', fontsize=6)
    ax.set_ylim(0.0, 1.08)
    ax.set_ylabel('balanced fraction of draws')
    ax.set_title(title + ' - balanced fraction (draws above the bars)', fontsize=9)
    fig.tight_layout()
    paths.append(out / 'balanced_fraction.png')
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)

    for key, name, xlabel, log in (('swing_up_time_s', 'swing_up_time.png', 'swing-up time [s]',
                                    False),
                                   ('rms_e1_rad', 'rms_e1.png', 'rms e1 [rad]', True)):
        fig, ax = plt.subplots(figsize=(7.0, 4.5))
        _histograms(ax, per_condition, labels, key, log)
        ax.set_xlabel(xlabel)
        ax.set_title(f'{title} - {xlabel}', fontsize=9)
        fig.tight_layout()
        paths.append(out / name)
        fig.savefig(paths[-1], dpi=120)
        plt.close(fig)
    return paths
