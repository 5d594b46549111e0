"""Clocks for the fixed-rate loop: wall time on hardware, simulated time in MuJoCo."""

from __future__ import annotations

import abc
import time


class Clock(abc.ABC):
    """Source of loop time. ``sleep_until`` returns once ``now() >= t_s``."""

    @abc.abstractmethod
    def now(self) -> float:
        """Seconds since an arbitrary origin."""

    @abc.abstractmethod
    def sleep_until(self, t_s: float) -> None:
        """Block (hardware) or advance the simulation (sim) until ``t_s``."""


class MonotonicClock(Clock):
    """Wall-clock time from ``time.monotonic``; used on real robots."""

    def __init__(self) -> None:
        self._t0 = time.monotonic()

    def now(self) -> float:
        return time.monotonic() - self._t0

    def sleep_until(self, t_s: float) -> None:
        # Sleep most of the way, then spin briefly: time.sleep overshoots by up to ~1 ms.
        while True:
            remaining = t_s - self.now()
            if remaining <= 0.0:
                return
            if remaining > 0.002:
                time.sleep(remaining - 0.001)
