# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Sample clocks of the driver loop (software and the card's), late cycles, period statistics.

Two clocks with one interface (`wait() -> SampleTick`, `period_ns`, `late_cycles`,
`missed_samples`, `elapsed_ns()`, `cycle_over(tick, margin_ns)`; `timing` names which):

SampleClock (timing 'software'): sample instants are absolute, t_k = t_0 + k T on the
monotonic clock (T = 1 / sample_rate), so waiting never accumulates drift.
`SampleClock.wait` sleeps until the next instant. When the loop comes back too late - the
next instant has already passed because the previous cycle overran - the cycle is *late*:
it runs at once on the latest instant that has passed, and the instants in between are
*missed* (skipped, never run in a burst). The semantics
are those of NI-DAQmx's Wait For Next Sample Clock with its isLate flag, except that a late
software cycle runs at once (the card's waits for its next edge).

HardwareSampleClock (timing 'hardware'): the card's sample clock seen from the host. The
card latches the encoders on its edges; `wait_for_edge()` (NI-DAQmx Wait For Next Sample
Clock, or a model of it) blocks until the next edge and says whether the loop came back late,
i.e. an edge passed while the previous cycle was still running. A late wait still waits for
the next edge, so a late cycle reads a fresh sample; the edges in between are missed. The
host never sees the edges themselves: their times are estimated from the wake-ups (see
HardwareSampleClock), and so are the missed edges of a late cycle.

A cycle k lasts from its sample instant t_k to t_{k+1}; `cycle_over(tick, margin)` says
whether the cycle of `tick` has ended, or will within `margin` (t_{k+1} on the clock's own
time base).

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
    deadline_ns: int  # t_k on the monotonic clock (the card's: host estimate)    [ns]
    woke_ns: int      # when the wait returned (>= deadline_ns)                   [ns]
    late: bool        # the previous cycle overran: an instant passed before this wait
    missed: int       # sample instants skipped since the previous tick


class _Clock:
    """What both clocks share: the period, the time base, the late-cycle counters."""

    timing = ''

    def __init__(self, period_s: float, now_ns: Callable[[], int]) -> None:
        if not period_s > 0.0:
            raise DriverParameterError(f'sample period must be > 0 s, got {period_s!r}')
        self.period_ns = round(period_s * 1e9)
        self._now_ns = now_ns
        self._t0_ns: int | None = None
        self._index = 0
        self.late_cycles = 0
        self.missed_samples = 0

    def elapsed_ns(self) -> int | None:
        """Time since sample instant 0 [ns]; None before the first wait."""
        return None if self._t0_ns is None else self._now_ns() - self._t0_ns

    def cycle_over(self, tick: SampleTick, margin_ns: int = 0) -> bool:
        """
        Tell whether the cycle of `tick` has ended.

        The next sample instant is < `margin_ns` away.
        """
        return self._now_ns() >= tick.deadline_ns + self.period_ns - margin_ns


class SampleClock(_Clock):
    """Absolute-deadline pacing at `period_s` on an injectable monotonic clock and sleep."""

    timing = 'software'

    def __init__(self, period_s: float, now_ns: Callable[[], int] = time.monotonic_ns,
                 sleep_s: Callable[[float], None] = time.sleep) -> None:
        super().__init__(period_s, now_ns)
        self._sleep_s = sleep_s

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


# How fast the edge estimate may move later than predicted, per period: 200 ppm, four times
# the accuracy of an M Series timebase (50 ppm), so the estimate follows a card slower than
# the host. The estimate lags the edge by the smallest wake-up latency
# (benchmarks/driver_timing.py measures it on the stand-in card).
EDGE_DRIFT = 2e-4
LATE_WAKE_SHARE = 0.25  # see HardwareSampleClock: the edge count of a late wait
# Edges the card's clock is waited on before sample 0: the estimate of the first edge is the
# best of these wake-ups, not the first alone (NI-DAQmx's real-time warm-up iterations).
WARMUP_EDGES = 3


class HardwareSampleClock(_Clock):
    """
    The card's sample clock: `wait_for_edge()` blocks until its next edge, returns is_late.

    The host's estimate of edge k (SampleTick.deadline_ns) is the earliest time consistent
    with the wake-ups so far: min(woke_k, estimate_{k-1} + n T (1 + EDGE_DRIFT)) for n
    periods since the previous cycle - a wake-up is never before its edge, so the estimate
    converges on the edges from above to within the smallest wake-up latency, and it may
    drift later by EDGE_DRIFT per period to follow a card crystal slower than the host's.
    Index: an on-time wait is the next edge; a late wait counts the edges the host time says
    have passed since the previous one (at least one was missed, or the card would not say
    late), the same convention as SampleClock: floor((woke - estimate) / T + 1/4), right
    for any wake-up latency up to 3/4 of a period (after a stall the thread wakes late; a
    count rounded to the nearest period was off by one from half a period on, and the
    estimate then took the late wake-up for the edge).

    That count can take a wake-up more than 3/4 of a period after its edge for the next edge,
    which has not come yet; the estimate, the wake-up itself, would then be up to a period
    after the edge the encoders were latched on, and a command answering them written after
    their cycle had ended. So when the edge counted is ahead of the wake-up on the estimate
    (its drift allowance aside) and one edge fewer still makes the wait late, the count is
    one edge fewer and the tick's deadline that edge on the estimate: the cycle ends early,
    its command at worst stale, never written late. The estimate the next edges are
    predicted from takes the wake-up all the same: an estimate a period early would persist
    (the estimate only moves earlier with the wake-ups), a late one is corrected by the next
    wake-up. (If the edge ahead had in fact passed - a wake-up sooner after its edge than
    the estimate lags the edges - the index stays one short: one missed edge not counted.)

    The first call waits `warmup_edges` edges more before it returns sample 0 (counting
    nothing): a first wake-up held up by the start of the process would otherwise be the
    estimate the first cycle ends by.

    `after_edge(late)`, if given, runs after every wait - the warm-up's included - once the
    wake-up time is taken: the card's reads (rip_driver.nidaqmx_daq), which so do not delay
    the estimate.
    """

    timing = 'hardware'

    def __init__(self, period_s: float, wait_for_edge: Callable[[], bool],
                 now_ns: Callable[[], int] = time.monotonic_ns,
                 warmup_edges: int = WARMUP_EDGES,
                 after_edge: Callable[[bool], None] | None = None) -> None:
        super().__init__(period_s, now_ns)
        self._wait_for_edge = wait_for_edge
        self._after_edge = after_edge or (lambda late: None)
        self._edge_ns = 0
        self._warmup_edges = warmup_edges

    def wait(self) -> SampleTick:
        if self._t0_ns is not None:
            return self._next()
        late = bool(self._wait_for_edge())
        self._t0_ns = self._edge_ns = self._now_ns()
        self._after_edge(late)
        tick = SampleTick(0, self._t0_ns, self._t0_ns, False, 0)
        for _ in range(self._warmup_edges):
            tick = self._next()
        self._t0_ns, self._index = tick.deadline_ns, 0
        self.late_cycles = self.missed_samples = 0
        return SampleTick(0, tick.deadline_ns, tick.woke_ns, False, 0)

    def _next(self) -> SampleTick:
        late = bool(self._wait_for_edge())
        now = self._now_ns()
        self._after_edge(late)
        steps, ahead = 1, False
        if late:
            steps = max(2, int((now - self._edge_ns) / self.period_ns + LATE_WAKE_SHARE))
            ahead = steps > 2 and self._edge_ns + steps * self.period_ns > now
            steps -= ahead
            self.late_cycles += 1
            self.missed_samples += steps - 1
        deadline = self._edge_ns + round(steps * self.period_ns * (1.0 + EDGE_DRIFT))
        self._edge_ns = now if ahead else min(now, deadline)
        self._index += steps
        return SampleTick(self._index, min(now, deadline), now, late, steps - 1)


class EmulatedCardClock:
    """
    Wait For Next Sample Clock of a card whose edges are t_0 + k T on `now_ns` (sim backend).

    Calling it is the wait: the first call starts the clock (edge 0 is now); each later call
    sleeps until the first edge after the current time and returns True (late) when an edge
    passed since the previous call returned.
    """

    def __init__(self, period_s: float, now_ns: Callable[[], int] = time.monotonic_ns,
                 sleep_s: Callable[[float], None] = time.sleep) -> None:
        self.period_ns = round(period_s * 1e9)
        self._now_ns = now_ns
        self._sleep_s = sleep_s
        self._t0_ns: int | None = None
        self.last_edge = 0   # the edge the latest wait returned on (0: the clock's start)

    def __call__(self) -> bool:
        now = self._now_ns()
        if self._t0_ns is None:
            self._t0_ns = now
            return False
        passed = (now - self._t0_ns) // self.period_ns   # edges up to now
        late = passed > self.last_edge
        self.last_edge = passed + 1
        deadline = self._t0_ns + self.last_edge * self.period_ns
        while now < deadline:
            self._sleep_s((deadline - now) * 1e-9)
            now = self._now_ns()
        return late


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
