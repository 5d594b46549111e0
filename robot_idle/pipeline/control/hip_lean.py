"""The hip strategy's lean, one tick, compiled (hip_strategy.py says what it does and why).

The two-axis loop was some 60 float operations and attribute reads in Python, the largest single piece of the
quiet stance's controller tick. Here it is one kernel call on the axes' fixed figures (a table made once) and the
lean's state (kept in an array the kernel updates in place). Each expression is the Python one, operand for
operand and in the same order; min and max of several floats are numba's, which keep Python's choice among equal
or unordered values, so the floats are the same to the bit. The quiet tick calls it every tick, so it compiles in
the dry tick before the servos are powered (robot_idle/runtime/dry_tick.py), the pushing branch with it.
"""

from __future__ import annotations

import math

import numpy as np

from robot_idle.compiled import kernel
from robot_idle.pipeline.control.trunk_inertia import LeanAxis

# The axis table's columns, one row per lean axis (forward, left).
A_MAX, INERTIA, LAG, SPEED, SHIFT, REACH_LO, REACH_HI = range(7)
# The lean's state: rows lean and rate, a column per axis.
LEAN, RATE = 0, 1


def axis_table(axes: tuple[LeanAxis, LeanAxis], reach: list[tuple[float, float]]) -> np.ndarray:
    """The kernel's (2, 7) table of each axis's fixed figures and its reach (negative, positive)."""
    table = np.empty((2, 7))
    for i, (axis, (lo, hi)) in enumerate(zip(axes, reach, strict=True)):
        table[i] = (
            axis.max_acceleration_rad_s2,
            axis.inertia_kg_m2,
            axis.lag_s,
            axis.speed_rad_s,
            axis.pelvis_shift_m_per_rad,
            lo,
            hi,
        )
    return table


@kernel()
def lean_tick(
    table: np.ndarray,
    lean: np.ndarray,
    dt: float,
    pushing: bool,
    share: float,
    weight_n: float,
    omega: float,
    outside_m: float,
    toward_x: float,
    toward_y: float,
    target_forward: float,
    target_left: float,
) -> tuple[float, float, float, float]:
    """HipStrategy.update's loop: ``lean`` (LEAN, RATE rows) advanced by ``dt`` in place; returns the trunk's
    (roll, pitch) goal and the pelvis shift (x, y) that holds the CoM under the lean beyond the target."""
    goal = np.empty(2)
    for i in range(2):
        a_max = table[i, A_MAX]
        lo, hi = table[i, REACH_LO], table[i, REACH_HI]
        toward = toward_x if i == 0 else toward_y
        target = target_forward if i == 0 else target_left
        if pushing:
            accel = share * a_max * toward
        else:
            # Back to the posture, no faster than keeps the CMP shift within the capture point's depth.
            depth = max(-outside_m, 0.0)
            a_back = min(weight_n * depth / max(table[i, INERTIA], 1e-9), a_max)
            # Critically damped at the pendulum's pace.
            w = omega
            accel = w * w * (target - lean[LEAN, i]) - 2.0 * w * lean[RATE, i]
            accel = min(max(accel, -a_back), a_back)
        if not dt <= 0.0:  # a NaN steps on, as in Python
            # The rate within the servos' speed and braked (at the servos' most) so it stops inside its reach.
            value, rate = lean[LEAN, i], lean[RATE, i]
            rate += accel * dt
            up = math.sqrt(2.0 * a_max * max(hi - value, 0.0))
            down = math.sqrt(2.0 * a_max * max(value + lo, 0.0))
            speed = table[i, SPEED]
            rate = min(max(rate, -down, -speed), up, speed)
            lean[LEAN, i] = min(max(value + rate * dt, -lo), hi)
            lean[RATE, i] = rate
        lead = lean[LEAN, i] + lean[RATE, i] * table[i, LAG]
        goal[i] = min(max(lead, -lo), hi)
    return (
        -goal[1],
        goal[0],
        -table[0, SHIFT] * (lean[LEAN, 0] - target_forward),
        -table[1, SHIFT] * (lean[LEAN, 1] - target_left),
    )
