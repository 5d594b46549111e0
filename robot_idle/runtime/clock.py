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
        # Sleep in the kernel for all of it: on Linux time.sleep is a high-resolution
        # clock_nanosleep that overshoots by the timer slack (~50-100 us), well inside a tick.
        # Spinning the last millisecond (as before) burnt ~1 ms of CPU per 10 ms tick, a core's
        # tenth on a Raspberry Pi for nothing. The loop repeats only if a signal woke it early.
        while True:
            remaining = t_s - self.now()
            if remaining <= 0.0:
                return
            time.sleep(remaining)
