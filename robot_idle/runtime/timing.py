"""Per-stage wall-time accounting for the loop (microseconds, median / p99 / max).

A robot left running for hours must not grow: every tick adds one sample per stage, so
samples are not kept (beyond a batch of 256 waiting to be binned). Each stage feeds a
fixed-size logarithmic histogram (`StreamingPercentiles`): bins 1 % wide from 0.1 us to
100 s, about 2,100 counters whatever the length of the run. The count, minimum and maximum are exact; a percentile is
the geometric centre of the bin holding its rank, so it lies within 0.5 % (relative) of
a sample at that rank (below 0.1 us or above 100 s: clamped to those bounds, then to the
exact min / max).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

# Bin edges LOW_US * RATIO**k. 1 % bins: a reported percentile is off by at most half a bin.
LOW_US = 0.1
HIGH_US = 1e8
RATIO = 1.01
_INV_LOG_RATIO = 1.0 / math.log(RATIO)
N_BINS = int(math.ceil(math.log(HIGH_US / LOW_US) * _INV_LOG_RATIO)) + 1
RELATIVE_PRECISION = math.sqrt(RATIO) - 1.0  # 0.5 %


@dataclass(frozen=True)
class Percentiles:
    p50: float
    p99: float
    max: float

    @staticmethod
    def of(samples_us: list[float] | np.ndarray) -> Percentiles:
        """Exact percentiles of samples kept by the caller (benchmarks; the loop streams instead)."""
        if len(samples_us) == 0:
            return Percentiles(0.0, 0.0, 0.0)
        a = np.asarray(samples_us, dtype=float)
        return Percentiles(float(np.percentile(a, 50)), float(np.percentile(a, 99)), float(a.max()))

    def as_dict(self) -> dict[str, float]:
        return {"p50": round(self.p50, 1), "p99": round(self.p99, 1), "max": round(self.max, 1)}


class StreamingPercentiles:
    """Percentiles of a stream of durations in fixed memory (see the module's note on precision).

    ``add`` only appends: the samples are binned ``BATCH`` at a time, in numpy (a tick adds about ten,
    and a Python add that bins each one costs several times the append). Every reading bins the
    samples held first, so what it reads counts every sample added.
    """

    __slots__ = ("_count", "_counts", "_max_us", "_min_us", "_pending", "_total_us")

    BATCH = 256  # samples held at most (a few kB per histogram)

    def __init__(self) -> None:
        self._counts = np.zeros(N_BINS, dtype=np.int64)
        self._pending: list[float] = []
        self._count = 0
        self._min_us = math.inf
        self._max_us = -math.inf
        self._total_us = 0.0

    def add(self, us: float) -> None:
        pending = self._pending
        pending.append(us)
        if len(pending) >= self.BATCH:
            self._bin_pending()

    def _bin_pending(self) -> None:
        pending = self._pending
        if not pending:
            return
        samples = np.array(pending, dtype=float)
        self._count += samples.size
        self._total_us = sum(pending, self._total_us)  # left to right, as one += per sample
        pending.clear()
        # NaN/negative durations cannot come from perf_counter_ns; they go to bin 0 and not into the
        # extremes anyway (fmin/fmax pass over a NaN); past 100 s, the last bin.
        bins = np.zeros(samples.size, dtype=np.int64)
        above = samples > LOW_US
        with np.errstate(over="ignore"):
            position = np.minimum(np.log(samples[above] / LOW_US) * _INV_LOG_RATIO, N_BINS - 1)
        bins[above] = position.astype(np.int64)
        self._counts += np.bincount(bins, minlength=N_BINS)
        high, low = float(np.fmax.reduce(samples)), float(np.fmin.reduce(samples))
        if high > self._max_us:
            self._max_us = high
        if low < self._min_us:
            self._min_us = low

    @property
    def count(self) -> int:
        self._bin_pending()
        return self._count

    @property
    def min_us(self) -> float:
        self._bin_pending()
        return self._min_us

    @property
    def max_us(self) -> float:
        self._bin_pending()
        return self._max_us

    @property
    def total_us(self) -> float:
        self._bin_pending()
        return self._total_us

    @property
    def n_bins(self) -> int:
        """Size of the state, constant over the run (what the memory test checks)."""
        return len(self._counts)

    def percentile(self, q: float) -> float:
        """The q-th percentile (0-100), numpy's rank convention, to the histogram's precision."""
        self._bin_pending()
        if self._count == 0:
            return 0.0
        if q >= 100.0:
            return self._max_us
        if q <= 0.0:
            return self._min_us
        rank = q / 100.0 * (self._count - 1)  # 0-based, as np.percentile's default (linear)
        target = int(math.floor(rank)) + 1  # the sample at floor(rank), counted from 1
        i = int(np.searchsorted(np.cumsum(self._counts), target))  # the first bin that many samples fill
        if i >= N_BINS:
            return self._max_us
        centre = LOW_US * RATIO ** (i + 0.5)
        return min(max(centre, self._min_us), self._max_us)

    def summary(self) -> Percentiles:
        if self.count == 0:
            return Percentiles(0.0, 0.0, 0.0)
        return Percentiles(self.percentile(50.0), self.percentile(99.0), self._max_us)


class _Stage:
    """``with timer.stage(name):`` for one name, reused every tick.

    A plain class rather than ``@contextmanager``: a generator-based context costs about
    1.5 us per use, and a tick times several stages.
    """

    __slots__ = ("_hist", "_start")

    def __init__(self, hist: StreamingPercentiles) -> None:
        self._hist = hist
        self._start = 0

    def __enter__(self) -> None:
        self._start = time.perf_counter_ns()

    def __exit__(self, exc_type: object, exc: object, traceback: object) -> None:
        self._hist.add((time.perf_counter_ns() - self._start) / 1000.0)


class StageTimer:
    """Collects the time each named stage takes, once per tick, in fixed memory.

    Stages do not nest under the same name (each name holds one start time).
    """

    def __init__(self) -> None:
        self._stages: dict[str, StreamingPercentiles] = {}
        self._contexts: dict[str, _Stage] = {}

    def stage(self, name: str) -> _Stage:
        context = self._contexts.get(name)
        if context is None:
            context = self._contexts[name] = _Stage(self._histogram(name))
        return context

    def add(self, name: str, us: float) -> None:
        self._histogram(name).add(us)

    def histograms_of(self, *names: str) -> tuple[StreamingPercentiles, ...]:
        """The histograms of ``names`` (made now if new), for a caller that times those stages itself."""
        return tuple(self._histogram(name) for name in names)

    def _histogram(self, name: str) -> StreamingPercentiles:
        hist = self._stages.get(name)
        if hist is None:
            hist = self._stages[name] = StreamingPercentiles()
        return hist

    def histograms(self) -> dict[str, StreamingPercentiles]:
        return dict(self._stages)

    def summary(self) -> dict[str, Percentiles]:
        return {name: h.summary() for name, h in self._stages.items()}
