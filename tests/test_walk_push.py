"""Pushes while walking (regression floors, not the benchmark): a 0.1 s trunk push at 0.2 m/s on sim/default.

How large a push the gait survives depends on where in the step it lands, so each floor is checked at every
push time ``benchmarks/walk.py --cases push`` uses (six, through one stride from 4 s), and set at 0.9 of the
worst of them as measured (docs/walking.md, the push table and its commit).
"""

from __future__ import annotations

import pytest

from robot_idle.app.simulate import SimOptions
from robot_idle.app.walk_measure import measure_walk
from robot_idle.simulation.mujoco_backend import Push

SPEED_M_S = 0.2
# The benchmark's push times: 4 s plus k / 6 of a stride (two steps of the measured 0.31 s period).
PUSH_TIMES_S = tuple(round(4.0 + k * 2 * 0.31 / 6, 3) for k in range(6))
# direction (deg, 0 = forward, 90 = left, 180 = backward) -> 0.9 x the worst survived impulse over those times (N s).
# Measured with the held lift-off (docs/walking.md, Pushes while walking): the bisection's worst is 0.688 N s forward,
# 0.625 left, 0.438 backward (at 4.413 s), but the survival edge is not monotone: by fixed impulses 0.6 forward falls
# at 4.413 s and 0.56 left at 4 s, while 0.56 forward and 0.5 left are survived at every time. So the floors are 0.9
# of those: 0.50 forward, 0.45 left, 0.39 backward. Right mirrors left.
FLOORS_NS = {0.0: 0.50, 90.0: 0.45, 180.0: 0.39}


@pytest.mark.parametrize("direction_deg", sorted(FLOORS_NS))
def test_walking_survives_a_push_at_every_phase_of_the_stride(direction_deg: float) -> None:
    impulse = FLOORS_NS[direction_deg]
    fell = []
    for t in PUSH_TIMES_S:
        push = Push(t_s=t, direction_deg=direction_deg, impulse_ns=impulse)
        m = measure_walk(SimOptions(seconds=t + 4.0, pushes=(push,)), (SPEED_M_S, 0.0, 0.0)).measurement
        if m.fell:
            fell.append((t, m.fall_s))
    assert not fell, f"{impulse} N s at {direction_deg} deg: fell for pushes at (t, fall) {fell}"
