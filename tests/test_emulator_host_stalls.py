"""The coupling's count of host stalls: wall time in which no thread of the emulator's process ran."""

from __future__ import annotations

import pytest

from robot_idle.emulator.host_stalls import MIN_STALL_S, HostStalls, StallCounter


class Script:
    """A clock read from a list (one value a call), for the wall and CPU clocks of one scripted run."""

    def __init__(self, values: list[float]) -> None:
        self.values = list(values)

    def __call__(self) -> float:
        return self.values.pop(0)


def test_a_stretch_with_no_cpu_is_a_stall_and_a_busy_or_asked_wait_is_not() -> None:
    # Each mark: (wall, process CPU). A 2 ms step with 0.5 ms of CPU and a 1.5 ms wait asked, then the same
    # step on which the host stopped the process for 0.3 s, then 0.3 s in which a thread of the process ran
    # (the controller sharing it: the physics waited on it, that is lag), then a 0.3 s wait asked for.
    wall = [0.0, 0.002, 0.304, 0.604, 0.904]
    cpu = [0.0, 0.0005, 0.0010, 0.3010, 0.3010]
    counter = StallCounter(wall=Script(wall), cpu=Script(cpu))
    assert counter.mark(0.0015) == HostStalls()
    stalls = counter.mark(0.0)
    assert stalls.count == 1 and stalls.worst_s == pytest.approx(0.302 - 0.0015 - 0.0005)
    assert counter.mark(0.3) == stalls  # busy, not stopped
    assert counter.mark(0.0) == stalls  # the wait it asked for
    assert stalls.total_s == stalls.worst_s


def test_the_schedulers_own_gaps_are_not_counted() -> None:
    gap = 0.9 * MIN_STALL_S
    counter = StallCounter(wall=Script([0.0, gap, 2 * gap]), cpu=Script([0.0, 0.0, 0.0]))
    assert counter.mark() == HostStalls() and counter.mark() == HostStalls()
