"""Software sample clock of the driver loop, with late-cycle counting and period statistics.

Sample instants are absolute, t_k = t_0 + k T on the monotonic clock (T = 1 / sample_rate),
so waiting never accumulates drift. `SampleClock.wait` sleeps until the next instant. When
the loop comes back too late - the next instant has already passed because the previous
cycle overran - the cycle is *late*: it runs at once on the latest instant that has passed,
and the instants in between are *missed* (skipped, never run in a burst). The semantics
match NI-DAQmx's Wait For Next Sample Clock with its isLate flag.

Period error: |(wake-up time of cycle k) - (wake-up time of cycle k-1) - T| for consecutive
cycles, i.e. the jitter of the sampling period the controller sees.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from rip_driver.errors import DriverParameterError


@dataclass(frozen=True)
class SampleTick:
    """One sample instant the loop runs on."""

    index: int        # k of t_k = t_0 + k T since the first wait
    deadline_ns: int  # t_k on the monotonic clock                                [ns]
    woke_ns: int      # when the wait returned (>= deadline_ns)                   [ns]
    late: bool        # the loop came back after t_k had passed (previous cycle overran)
    missed: int       # sample instants skipped since the previous tick


class SampleClock:
    """Absolute-deadline pacing at `period_s` on an injectable monotonic clock and sleep."""

    def __init__(self, period_s: float, now_ns: Callable[[], int] = time.monotonic_ns,
                 sleep_s: Callable[[float], None] = time.sleep) -> None:
        if not period_s > 0.0:
            raise DriverParameterError(f'sample period must be > 0 s, got {period_s!r}')
        self.period_ns = round(period_s * 1e9)
        self._now_ns = now_ns
        self._sleep_s = sleep_s
        self._t0_ns: int | None = None
        self._index = 0
        self.late_cycles = 0
        self.missed_samples = 0

    def elapsed_ns(self) -> int | None:
        """Time since sample instant 0 [ns]; None before the first wait."""
        return None if self._t0_ns is None else self._now_ns() - self._t0_ns

    def wait(self) -> SampleTick:
        """Block until the next sample instant; the first call starts the clock (index 0)."""
        now = self._now_ns()
        if self._t0_ns is None:
            self._t0_ns = now
            return SampleTick(0, now, now, False, 0)
        index = self._index + 1
        deadline = self._t0_ns + index * self.period_ns
        late = now > deadline
        if late:
            latest = (now - self._t0_ns) // self.period_ns
            self.late_cycles += 1
            self.missed_samples += latest - index
            index = latest
            deadline = self._t0_ns + index * self.period_ns
        else:
            while now < deadline:
                self._sleep_s((deadline - now) * 1e-9)
                now = self._now_ns()
        missed = index - self._index - 1
        self._index = index
        return SampleTick(index, deadline, now, late, missed)


class PeriodStatistics:
    """Period errors of the most recent `window` consecutive cycle pairs (a ring buffer)."""

    def __init__(self, period_ns: int, window: int = 1 << 16) -> None:
        self.period_ns = period_ns
        self._errors_ns = np.zeros(window, dtype=np.int64)
        self._count = 0
        self._last: SampleTick | None = None
        self.cycles = 0

    def record(self, tick: SampleTick) -> None:
        self.cycles += 1
        last, self._last = self._last, tick
        if last is None or tick.index != last.index + 1:
            return
        error = abs(tick.woke_ns - last.woke_ns - self.period_ns)
        self._errors_ns[self._count % len(self._errors_ns)] = error
        self._count += 1

    def percentiles_ms(self) -> dict[str, float]:
        """{'p50', 'p99', 'max'} period error over the window [ms] (zeros before two cycles)."""
        errors = self._errors_ns[:min(self._count, len(self._errors_ns))]
        if errors.size == 0:
            return {'p50': 0.0, 'p99': 0.0, 'max': 0.0}
        p50, p99 = np.percentile(errors, [50.0, 99.0])
        return {'p50': p50 * 1e-6, 'p99': p99 * 1e-6, 'max': float(errors.max()) * 1e-6}

    @property
    def samples(self) -> int:
        return min(self._count, len(self._errors_ns))
