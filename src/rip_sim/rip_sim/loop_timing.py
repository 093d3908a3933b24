# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Timing of the closed loop as the plant sees it: command latency, misses, tick lateness.

For each published sample, its latency is the time from its publication to the first
torque command that arrives after it and before the next sample; a sample without such a
command is a miss. torque_cmd carries no stamp, so a command that answers sample k late
(after sample k+1 left) is counted as sample k+1's answer; `extra_commands` counts the
windows that got more than one command, the bound on how often that can have happened.
Counting starts `warmup` seconds after the first command: samples before any controller was
there are not misses of the loop, and the first second of a joining controller is start-up.
It ends at close() (the plant's stop signal): samples sent while the peers stop are not
misses of the loop either.
Times are seconds of one monotonic clock.

TickGrid places the real-time plant's timer ticks on sample periods by the timer's own
grid: read in the tick, the timer's next due time lies on it however late the tick was
dispatched, and the tick belongs to the period before that one (after a stall, the last
period that has started). Placing ticks by their dispatch times instead went wrong both
ways: from a late first tick, every tick dispatched sooner after its due time counted a
period back (the plant skipped a sample, then integrated two: an "overrun" that was the
timer's jitter); and a stall misread as an early tick shifted the grid for good.
"""

from __future__ import annotations

import numpy as np


class LoopTiming:
    def __init__(self, warmup: float = 0.0) -> None:
        self.warmup = warmup
        self._first_command: float | None = None
        self._sample_time: float | None = None
        self._answered = True
        self._started = False
        self._closed = False
        self.samples = 0
        self.latencies: list[float] = []
        self.extra_commands = 0
        self.tick_lateness: list[float] = []
        self.overruns = 0

    def published(self, now: float) -> None:
        """Note that a sample left the plant at `now`."""
        if self._closed:
            return
        self._sample_time = now
        if self._first_command is not None and now >= self._first_command + self.warmup:
            self._started = True
        if self._started:
            self.samples += 1
            self._answered = False

    def command(self, now: float) -> None:
        """Note that a torque command arrived at `now`."""
        if self._first_command is None:
            self._first_command = now
        if not self._started or self._closed:
            return
        if self._answered:
            self.extra_commands += 1
            return
        self._answered = True
        self.latencies.append(now - self._sample_time)

    def tick(self, lateness: float, skipped: int) -> None:
        """Note that a sampling tick ran `lateness` s late, `skipped` periods behind."""
        if not self._started or self._closed:
            return
        self.tick_lateness.append(lateness)
        if skipped:
            self.overruns += 1

    def close(self) -> None:
        """Stop counting; the figures so far are the summary's."""
        self._closed = True

    def summary(self) -> dict:
        """Figures in seconds and fractions; the sample still waiting for its answer left out."""
        closed = self.samples - (0 if self._answered else 1)
        lat = np.asarray(self.latencies)
        late = np.asarray(self.tick_lateness)

        def stats(a: np.ndarray) -> dict:
            if not a.size:
                return {'p50': None, 'p99': None, 'max': None}
            return {'p50': float(np.percentile(a, 50)), 'p99': float(np.percentile(a, 99)),
                    'max': float(a.max())}

        return {'samples': closed, 'answered': int(lat.size),
                'miss_fraction': (closed - lat.size) / closed if closed else None,
                'latency_s': stats(lat), 'extra_commands': self.extra_commands,
                'tick_lateness_s': stats(late), 'overruns': self.overruns}


class TickGrid:
    """The sample period [s] each timer tick belongs to, from the timer's next due time [s]."""

    def __init__(self, period: float, next_due: float) -> None:
        self.period = period
        self.origin = next_due - period   # the start of period 0: the first tick's

    def slot(self, next_due: float) -> int:
        """Return the period of a tick read when the timer's next due time is `next_due`."""
        return round((next_due - self.origin) / self.period) - 1

    def lateness(self, index: int, now: float) -> float:
        """Return how long after the start of period `index` the time `now` is [s]."""
        return now - (self.origin + index * self.period)
