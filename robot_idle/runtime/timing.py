"""Per-stage wall-time accounting for the loop (microseconds, median / p99 / max)."""

from __future__ import annotations

import time
from collections import defaultdict
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Percentiles:
    p50: float
    p99: float
    max: float

    @staticmethod
    def of(samples_us: list[float] | np.ndarray) -> Percentiles:
        if len(samples_us) == 0:
            return Percentiles(0.0, 0.0, 0.0)
        a = np.asarray(samples_us, dtype=float)
        return Percentiles(float(np.percentile(a, 50)), float(np.percentile(a, 99)), float(a.max()))

    def as_dict(self) -> dict[str, float]:
        return {"p50": round(self.p50, 1), "p99": round(self.p99, 1), "max": round(self.max, 1)}


class StageTimer:
    """Collects the time each named stage takes, once per tick."""

    def __init__(self) -> None:
        self._samples: dict[str, list[float]] = defaultdict(list)

    @contextmanager
    def stage(self, name: str) -> Iterator[None]:
        start = time.perf_counter_ns()
        try:
            yield
        finally:
            self._samples[name].append((time.perf_counter_ns() - start) / 1000.0)

    def add(self, name: str, us: float) -> None:
        self._samples[name].append(us)

    def summary(self) -> dict[str, Percentiles]:
        return {name: Percentiles.of(s) for name, s in self._samples.items()}
