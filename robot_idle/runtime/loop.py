"""The fixed-rate loop: the one place that writes to a backend.

Every tick: read -> behaviour.cycle -> safety.filter -> write -> wait for the next slot.
Time is the backend's clock (simulated time in MuJoCo, monotonic time on hardware).
A tick that ends after its slot is an overrun: counted, and the schedule skips ahead
instead of bursting to catch up.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from robot_idle.errors import ConfigError, TargetError
from robot_idle.runtime.backend import Backend
from robot_idle.runtime.behaviour import Behaviour
from robot_idle.runtime.measured import Measured
from robot_idle.runtime.safety import SafetyFilter, SafetyResult
from robot_idle.runtime.timing import Percentiles, StageTimer


@dataclass(frozen=True)
class TickRecord:
    index: int
    t_s: float
    measured: Measured
    q_desired_rad: np.ndarray
    safety: SafetyResult
    q_sent_rad: np.ndarray
    # Wall time of this tick's read -> cycle -> filter -> write, for records and plots.
    compute_us: float = 0.0


class TickObserver(Protocol):
    def on_tick(self, tick: TickRecord) -> None: ...


@dataclass
class LoopStats:
    ticks: int = 0
    overruns: int = 0
    non_finite_events: int = 0
    held_ticks: int = 0
    limit_clamps: int = 0
    speed_caps: int = 0
    last_error: str = ""
    tick_us: Percentiles = field(default_factory=lambda: Percentiles(0.0, 0.0, 0.0))
    stage_us: dict[str, Percentiles] = field(default_factory=dict)


class Loop:
    """Runs a behaviour on a backend at ``rate_hz``."""

    def __init__(
        self,
        backend: Backend,
        behaviour: Behaviour,
        safety: SafetyFilter,
        rate_hz: float,
        observers: Sequence[TickObserver] = (),
    ) -> None:
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise ConfigError(
                "behaviour settings", "loop.rate_hz", f"must be a positive number of hertz, got {rate_hz}"
            )
        self.backend = backend
        self.behaviour = behaviour
        self.safety = safety
        self.dt_s = 1.0 / rate_hz
        self.observers = list(observers)
        self.timer = StageTimer()
        self.stats = LoopStats()
        self._tick_us: list[float] = []

    def run(self, seconds: float | None, stop_requested: Callable[[], bool] = lambda: False) -> LoopStats:
        """Run until ``seconds`` of backend time have passed or ``stop_requested()`` is true."""
        clock = self.backend.clock
        first = self.backend.read()
        self.safety.reset(first.q_rad)
        self.behaviour.reset(first)
        t0 = clock.now()
        n_slots = None if seconds is None else int(round(seconds / self.dt_s))
        k = 0
        slot = 0
        try:
            while (n_slots is None or slot < n_slots) and not stop_requested():
                start = time.perf_counter_ns()
                measured = first if k == 0 else self.backend.read()
                self.behaviour.poll_config()
                try:
                    q_desired = self.behaviour.cycle(measured, self.dt_s, self.timer)
                except TargetError as exc:
                    # A stage refused its input: hold the last good targets, and say why in the report.
                    self.stats.held_ticks += 1
                    self.stats.last_error = str(exc)
                    q_desired = self.safety.last_rad
                with self.timer.stage("safety"):
                    result = self.safety.filter(q_desired, self.dt_s)
                sent = self.backend.write(result.q_rad)
                compute_us = (time.perf_counter_ns() - start) / 1000.0
                self._tick_us.append(compute_us)
                self._account(result)
                record = TickRecord(k, measured.t_s, measured, q_desired, result, sent, compute_us)
                for observer in self.observers:
                    observer.on_tick(record)
                k += 1
                slot += 1
                t_next = t0 + slot * self.dt_s
                if clock.now() > t_next:
                    # Late: skip the missed slots rather than run ticks back to back.
                    self.stats.overruns += 1
                    slot = int(math.floor((clock.now() - t0) / self.dt_s)) + 1
                    t_next = t0 + slot * self.dt_s
                clock.sleep_until(t_next)
        finally:
            # Also when a fault ends the run: the report says how far it got.
            self.stats.ticks = k
            self.stats.non_finite_events = self.safety.non_finite_events
            self.stats.tick_us = Percentiles.of(self._tick_us)
            self.stats.stage_us = self.timer.summary()
        return self.stats

    def _account(self, result: SafetyResult) -> None:
        self.stats.limit_clamps += result.n_limit_clamped
        self.stats.speed_caps += result.n_speed_capped
