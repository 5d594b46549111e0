"""How often the host stopped the emulator's process: stretches of wall time in which none of its
threads ran (a paused or swapping host, or a loaded one that left the process unscheduled).

The coupled physics catches such a stretch up afterwards, as it catches up any lag: the world of a
real robot runs on while its host stalls, on the goals last sent, and the servos' bus watchdog
(emulator/servo.py) sees the silence. A stretch is told from a slow step by the process's CPU
clock (every thread's): a thread that ran meanwhile (the host's controller sharing the process,
the bus) is lag, not a stall. A run on the emulator can say so when its robot fell on the host.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

# A stretch of at least this much wall time with no CPU for the process is a stall: a control tick
# of 100 Hz, or 5 physics steps of 2 ms. Shorter gaps (the scheduler's own) are not counted.
MIN_STALL_S = 0.01


@dataclass(frozen=True)
class HostStalls:
    """How often, and how long in all, the emulator's process was stopped."""

    count: int = 0
    total_s: float = 0.0
    worst_s: float = 0.0


class StallCounter:
    """``mark(wait_s)`` once per physics step, with the wait the caller asks for next.

    Between two marks, wall time less the asked wait less the process's CPU time is time that no
    thread of the process was run in; a stretch of ``min_stall_s`` or more is counted.
    """

    def __init__(
        self,
        min_stall_s: float = MIN_STALL_S,
        wall: Callable[[], float] = time.monotonic,
        cpu: Callable[[], float] = time.process_time,
    ) -> None:
        self._min_stall_s = min_stall_s
        self._wall, self._cpu = wall, cpu
        self._last_wall, self._last_cpu = wall(), cpu()
        self._waiting_s = 0.0
        self.stalls = HostStalls()

    def mark(self, wait_s: float = 0.0) -> HostStalls:
        wall, cpu = self._wall(), self._cpu()
        unrun = (wall - self._last_wall) - self._waiting_s - (cpu - self._last_cpu)
        if unrun >= self._min_stall_s:
            s = self.stalls
            self.stalls = HostStalls(s.count + 1, s.total_s + unrun, max(s.worst_s, unrun))
        self._last_wall, self._last_cpu = wall, cpu
        self._waiting_s = max(wait_s, 0.0)
        return self.stalls
