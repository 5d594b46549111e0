"""The fixed-rate loop: the one place that writes to a backend.

Every tick: read -> behaviour.cycle -> safety.filter -> write -> wait for the next slot.
Time is the backend's clock (simulated time in MuJoCo, monotonic time on hardware).
A tick that ends after its slot is an overrun: counted, and the slots it ran into are
skipped (counted as ``skipped_slots``), never queued: the next tick starts at the next
slot boundary still ahead, so a slow host runs fewer ticks, not a burst of late ones.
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
from robot_idle.runtime.collector import freeze_long_lived
from robot_idle.runtime.measured import Measured
from robot_idle.runtime.safety import SafetyFilter, SafetyResult
from robot_idle.runtime.timing import Percentiles, StageTimer, StreamingPercentiles


@dataclass(frozen=True)
class TickRecord:
    index: int
    t_s: float
    measured: Measured
    q_desired_rad: np.ndarray
    safety: SafetyResult
    q_sent_rad: np.ndarray
    compute_us: float = 0.0  # this tick's own wall time, read to write (what the tick percentiles count)

    @classmethod
    def trusted(
        cls,
        index: int,
        t_s: float,
        measured: Measured,
        q_desired_rad: np.ndarray,
        safety: SafetyResult,
        q_sent_rad: np.ndarray,
        compute_us: float,
    ) -> TickRecord:
        """The constructor's record (it converts nothing) without a frozen dataclass's per-field setattr: the
        loop makes one every tick."""
        record = object.__new__(cls)
        fields = record.__dict__  # item by item: less than an update() with keywords
        fields["index"] = index
        fields["t_s"] = t_s
        fields["measured"] = measured
        fields["q_desired_rad"] = q_desired_rad
        fields["safety"] = safety
        fields["q_sent_rad"] = q_sent_rad
        fields["compute_us"] = compute_us
        return record


class TickObserver(Protocol):
    def on_tick(self, tick: TickRecord) -> None: ...


@dataclass
class LoopStats:
    ticks: int = 0
    overruns: int = 0  # ticks that ended after their slot
    skipped_slots: int = 0  # slots no tick ran in because of an overrun
    non_finite_events: int = 0
    held_ticks: int = 0
    limit_clamps: int = 0
    speed_caps: int = 0
    last_error: str = ""
    tick_us: Percentiles = field(default_factory=lambda: Percentiles(0.0, 0.0, 0.0))
    #: Wall time from one tick's start to the next's (10 ms at 100 Hz when the loop keeps up).
    period_us: Percentiles = field(default_factory=lambda: Percentiles(0.0, 0.0, 0.0))
    #: Share of the loop's wall time spent asleep until the next slot (the rest: ticks, reads, writes).
    waited_fraction: float = 0.0
    #: CPU time of the whole process while the loop ran (its threads included: watchdog feeder, IMU).
    process_cpu_s: float = 0.0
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
        # Fixed-size: a run of hours must not grow (samples are not kept).
        self.tick_hist = StreamingPercentiles()
        self.period_hist = StreamingPercentiles()

    def run(self, seconds: float | None, stop_requested: Callable[[], bool] = lambda: False) -> LoopStats:
        """Run until ``seconds`` of backend time have passed or ``stop_requested()`` is true."""
        clock = self.backend.clock
        freeze_long_lived()  # full collections would walk the whole model and stall the ticks
        first = self.backend.read()
        self.safety.reset(first.q_rad)
        self.behaviour.reset(first)
        t0 = clock.now()
        n_slots = None if seconds is None else int(round(seconds / self.dt_s))
        k = 0
        slot = 0
        # Locals: the loop reads each of these several times a tick.
        backend, behaviour, safety, stats, dt_s = self.backend, self.behaviour, self.safety, self.stats, self.dt_s
        observers, timer = self.observers, self.timer
        # The loop's own stages timed inline (a `with timer.stage(...)` is two more calls each, every tick).
        read_hist, write_hist, safety_hist = timer.histograms_of("read", "write", "safety")
        tick_hist, period_hist = self.tick_hist, self.period_hist
        perf_counter_ns = time.perf_counter_ns
        loop_start = previous_start = perf_counter_ns()
        cpu_start = time.process_time()
        waited_ns = 0
        try:
            while (n_slots is None or slot < n_slots) and not stop_requested():
                start = perf_counter_ns()
                if k:
                    period_hist.add((start - previous_start) / 1000.0)
                previous_start = start
                if k == 0:
                    measured = first
                else:
                    began = perf_counter_ns()
                    measured = backend.read()
                    read_hist.add((perf_counter_ns() - began) / 1000.0)
                behaviour.poll_config()
                try:
                    q_desired = behaviour.cycle(measured, dt_s, timer)
                except TargetError as exc:
                    # A stage refused its input: hold the last good targets, and say why in the report.
                    stats.held_ticks += 1
                    stats.last_error = str(exc)
                    q_desired = safety.last_rad
                began = perf_counter_ns()
                result = safety.filter(q_desired, dt_s)
                filtered = perf_counter_ns()
                safety_hist.add((filtered - began) / 1000.0)
                sent = backend.write(result.q_rad)
                written = perf_counter_ns()
                write_hist.add((written - filtered) / 1000.0)
                compute_us = (written - start) / 1000.0
                tick_hist.add(compute_us)
                stats.limit_clamps += result.n_limit_clamped
                stats.speed_caps += result.n_speed_capped
                record = TickRecord.trusted(k, measured.t_s, measured, q_desired, result, sent, compute_us)
                for observer in observers:
                    observer.on_tick(record)
                k += 1
                slot += 1
                t_next = t0 + slot * dt_s
                if clock.now() > t_next:
                    # Late: skip the missed slots rather than run ticks back to back.
                    stats.overruns += 1
                    late_slot = int(math.floor((clock.now() - t0) / dt_s)) + 1
                    stats.skipped_slots += late_slot - slot
                    slot = late_slot
                    t_next = t0 + slot * dt_s
                asleep = perf_counter_ns()
                clock.sleep_until(t_next)
                waited_ns += perf_counter_ns() - asleep
        finally:
            # Also when a fault ends the run: the report says how far it got.
            self.stats.ticks = k
            self.stats.non_finite_events = self.safety.non_finite_events
            self.stats.tick_us = self.tick_hist.summary()
            self.stats.period_us = self.period_hist.summary()
            self.stats.waited_fraction = waited_ns / max(time.perf_counter_ns() - loop_start, 1)
            self.stats.process_cpu_s = time.process_time() - cpu_start
            self.stats.stage_us = self.timer.summary()
        return self.stats
