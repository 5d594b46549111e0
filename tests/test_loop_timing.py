"""The loop on a long run and a slow host: bounded timing memory, late ticks skipped not queued."""

from __future__ import annotations

import gc
import math
import time
import tracemalloc

import numpy as np

from robot_idle.runtime.backend import Backend
from robot_idle.runtime.behaviour import Behaviour
from robot_idle.runtime.clock import Clock, MonotonicClock
from robot_idle.runtime.loop import Loop
from robot_idle.runtime.measured import Measured
from robot_idle.runtime.safety import SafetyFilter
from robot_idle.runtime.timing import RELATIVE_PRECISION, StageTimer, StreamingPercentiles

N_JOINTS = 3
DT_S = 0.01


class ManualClock(Clock):
    """Time moves only when told: a sleep jumps to its deadline, a stall adds to it."""

    def __init__(self) -> None:
        self.t_s = 0.0

    def now(self) -> float:
        return self.t_s

    def sleep_until(self, t_s: float) -> None:
        self.t_s = max(self.t_s, t_s)


class StillRobot(Backend):
    def __init__(self, keep_read_times: bool = False) -> None:
        self._clock = ManualClock()
        self._keep = keep_read_times  # off for the memory test: the list would be the growth it sees
        self.read_times_s: list[float] = []

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(f"j{i}" for i in range(N_JOINTS))

    @property
    def clock(self) -> ManualClock:
        return self._clock

    def read(self) -> Measured:
        if self._keep:
            self.read_times_s.append(self._clock.t_s)
        return Measured(self._clock.t_s, np.zeros(N_JOINTS), np.zeros(N_JOINTS), None)

    def write(self, q_target_rad: np.ndarray) -> np.ndarray:
        return np.asarray(q_target_rad, dtype=float).copy()


class Staged(Behaviour):
    """Times two stages per tick, like the alive behaviour; tick ``stall_at`` takes ``stall_s``."""

    def __init__(self, clock: ManualClock, stall_at: int = -1, stall_s: float = 0.0) -> None:
        self.clock = clock
        self.stall_at = stall_at
        self.stall_s = stall_s
        self.ticks = 0

    def reset(self, measured: Measured) -> None:
        pass

    def cycle(self, measured: Measured, dt_s: float, timer: StageTimer) -> np.ndarray:
        with timer.stage("a"):
            q = np.zeros(N_JOINTS)
        with timer.stage("b"):
            if self.ticks == self.stall_at:
                self.clock.t_s += self.stall_s
        self.ticks += 1
        return q


def make_loop(stall_at: int = -1, stall_s: float = 0.0) -> tuple[Loop, StillRobot, Staged]:
    robot = StillRobot(keep_read_times=stall_at >= 0)
    behaviour = Staged(robot.clock, stall_at, stall_s)
    safety = SafetyFilter(np.full(N_JOINTS, -1.0), np.full(N_JOINTS, 1.0), np.full(N_JOINTS, 10.0), 0.01)
    return Loop(robot, behaviour, safety, 1.0 / DT_S), robot, behaviour


def _retained_bytes(loop: Loop, seconds: float) -> int:
    gc.collect()
    before = tracemalloc.take_snapshot().filter_traces([tracemalloc.Filter(True, "*robot_idle/runtime/*")])
    loop.run(seconds)
    gc.collect()
    after = tracemalloc.take_snapshot().filter_traces([tracemalloc.Filter(True, "*robot_idle/runtime/*")])
    return sum(stat.size_diff for stat in after.compare_to(before, "filename"))


def test_timing_memory_does_not_grow_with_the_number_of_ticks() -> None:
    # Kept samples (3 per tick here, 8 in the alive loop) would grow by ~100 bytes a tick: 500 kB here.
    loop, _, _ = make_loop()
    tracemalloc.start()
    try:
        loop.run(5.0)  # warm: every bin these durations use already holds a count
        grown = _retained_bytes(loop, 50.0)
    finally:
        tracemalloc.stop()
    assert loop.stats.ticks == 5000  # the second run's
    assert grown < 10_000, f"timing state grew by {grown} bytes over 5000 ticks"
    assert loop.tick_hist.n_bins == StreamingPercentiles().n_bins
    assert all(h.n_bins == loop.tick_hist.n_bins for h in loop.timer.histograms().values())
    assert set(loop.stats.stage_us) == {"read", "a", "b", "safety", "write"}


def test_streaming_percentiles_match_exact_ones_to_their_stated_precision() -> None:
    rng = np.random.default_rng(0)
    samples = np.concatenate([rng.lognormal(np.log(400.0), 0.4, 20_000), rng.uniform(2_000, 9_000, 300)])
    rng.shuffle(samples)
    hist = StreamingPercentiles()
    for s in samples:
        hist.add(float(s))
    assert hist.count == samples.size
    assert hist.max_us == samples.max() and hist.min_us == samples.min()  # exact
    for q in (1.0, 50.0, 90.0, 99.0, 99.9):
        exact = float(np.percentile(samples, q, method="lower"))
        assert math.isclose(hist.percentile(q), exact, rel_tol=RELATIVE_PRECISION * 1.0001), q
    summary = hist.summary()
    assert summary.max == samples.max()
    assert math.isclose(summary.p50, float(np.percentile(samples, 50)), rel_tol=0.01)


def test_streaming_percentiles_clamp_extremes_into_the_exact_range() -> None:
    hist = StreamingPercentiles()
    for us in (0.0, 1e-3, 5e9):
        hist.add(us)
    assert hist.percentile(0.0) == 0.0 and hist.percentile(100.0) == 5e9
    assert 0.0 <= hist.percentile(50.0) <= 5e9
    assert StreamingPercentiles().summary().as_dict() == {"p50": 0.0, "p99": 0.0, "max": 0.0}


def test_a_stalled_tick_is_counted_and_its_missed_slots_skipped_not_queued() -> None:
    # Tick 3 takes 3.5 periods: slots 4, 5 and 6 pass while it runs.
    loop, robot, behaviour = make_loop(stall_at=3, stall_s=3.5 * DT_S)
    stats = loop.run(0.2)
    slots = [round(t / DT_S, 6) for t in robot.read_times_s]
    # The first read is reset()'s; tick 0 reuses it. Then one read per tick, each at its own slot.
    assert slots[:5] == [0, 1, 2, 3, 7], slots[:6]
    assert all(b - a == 1 for a, b in zip(slots[4:], slots[5:], strict=False)), "ticks after the stall run back to back"
    assert stats.overruns == 1
    assert stats.skipped_slots == 3
    assert stats.ticks == 20 - 3 == behaviour.ticks


def test_repeated_stalls_each_count_and_the_run_still_ends_on_time() -> None:
    robot = StillRobot()

    class AlwaysSlow(Staged):
        def cycle(self, measured: Measured, dt_s: float, timer: StageTimer) -> np.ndarray:
            self.clock.t_s += 1.2 * dt_s  # every tick overruns its slot
            return super().cycle(measured, dt_s, timer)

    behaviour = AlwaysSlow(robot.clock)
    safety = SafetyFilter(np.full(N_JOINTS, -1.0), np.full(N_JOINTS, 1.0), np.full(N_JOINTS, 10.0), 0.01)
    stats = Loop(robot, behaviour, safety, 1.0 / DT_S).run(1.0)
    assert stats.overruns == stats.ticks
    assert stats.ticks + stats.skipped_slots == 100
    assert robot.clock.t_s <= 1.0 + 2.5 * DT_S  # no backlog run after the horizon


def test_the_hardware_clock_sleeps_in_the_kernel_not_in_a_spin(monkeypatch) -> None:
    """Issue 13's finding: the loop's wait for its slot slept to 1 ms before it and spun the rest
    on now() (about 1 ms of CPU a 10 ms tick). Every sleep it asks for now reaches the deadline:
    it never wakes early to spin."""
    clock = MonotonicClock()
    real_sleep = time.sleep
    asked: list[tuple[float, float]] = []  # (clock time when asked, seconds asked)

    def recorded(seconds: float) -> None:
        asked.append((clock.now(), seconds))
        real_sleep(seconds)

    monkeypatch.setattr(time, "sleep", recorded)
    deadline = clock.now() + 0.02
    clock.sleep_until(deadline)
    assert asked, "the clock did not sleep at all"
    early = [(t, s) for t, s in asked if t + s < deadline - 1e-4]
    assert not early, f"sleeps that wake before the deadline (then spin): {early}"
