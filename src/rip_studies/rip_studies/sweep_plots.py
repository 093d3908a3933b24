# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Figures of a robustness sweep (rip_studies.sweep_plan), written as PNG files.

balanced_fraction.png   balanced fraction per condition (bars, with the draws' count)
swing_up_time.png       histogram of the swing-up time per condition (draws that never caught
                        are counted in the legend, not drawn)
rms_e1.png              histogram of the rms arm tracking error per condition (log bins; its
                        ticks labelled as plain numbers, spaced so as not to overlap: log_ticks)
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import matplotlib

matplotlib.use(os.environ.get('MPLBACKEND', 'Agg'))
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import FixedLocator, MaxNLocator, NullFormatter  # noqa: E402

MAX_LEGEND = 12
MAX_LOG_TICKS = 6       # a log axis's labelled ticks: at least 1/MAX_LOG_TICKS of it apart
# mantissas of those ticks per decade, sparsest first (log_ticks takes the densest that fits)
LOG_SERIES = ((1,), (1, 3), (1, 2, 5), (1, 2, 3, 5), (1, 2, 3, 4, 5, 6, 7, 8, 9))


def log_ticks(lo: float, hi: float) -> list[float]:
    """
    Return the labelled ticks of a log axis over [lo, hi] (0 < lo < hi).

    Ticks are at least 1/MAX_LOG_TICKS of the range apart, on a log scale, so that their
    labels do not overlap: the densest series of LOG_SERIES so spaced (every n-th decade
    when the decades are closer), or evenly spaced ticks (MaxNLocator) when the range is too
    narrow for two of a series.
    """
    closest = math.log10(hi / lo) / MAX_LOG_TICKS
    decades = range(math.floor(math.log10(lo)), math.ceil(math.log10(hi)) + 1)
    ticks = [10.0 ** d for d in decades if lo <= 10.0 ** d <= hi][::math.ceil(closest)]
    for series in LOG_SERIES[1:]:
        denser = [m * 10.0 ** d for d in decades for m in series if lo <= m * 10.0 ** d <= hi]
        if np.min(np.diff(np.log10(denser)), initial=math.inf) < closest:
            break
        ticks = denser
    if len(ticks) < 2:
        ticks = [float(t) for t in MaxNLocator(MAX_LOG_TICKS - 1).tick_values(lo, hi)
                 if lo <= t <= hi]
    return ticks


def _histograms(ax, per_condition, labels, key, log: bool) -> None:
    series = [[getattr(r, key) for r in runs
               if getattr(r, key) is not None and math.isfinite(getattr(r, key))]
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
        ax.xaxis.set_major_locator(FixedLocator(log_ticks(bins[0], bins[-1])))
        ax.xaxis.set_major_formatter('{x:g}')
        ax.xaxis.set_minor_formatter(NullFormatter())
    else:
        bins = np.linspace(lo, hi if hi > lo else lo + 1.0, 30)
    for s, label, runs in zip(series, labels, per_condition):
        missing = sum(not r.caught for r in runs)
        extra = f' ({missing} never)' if key == 'swing_up_time_s' and missing else ''
        ax.hist(np.clip(s, bins[0], bins[-1]), bins=bins, histtype='step', lw=1.2,
                label=label + extra)
    ax.set_ylabel('draws')
    if len(labels) <= MAX_LEGEND:
        ax.legend(fontsize=6)


def write_sweep_figures(conditions: list[dict], per_condition: list[list],
                        labels: list[str], directory, title: str = '') -> list[Path]:
    """
    Return the three figures above.

    `per_condition[i]` are the runs (rip_studies.sweep_runs.SweepRun) of `conditions[i]`.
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
