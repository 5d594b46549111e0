"""The swing foot's path: lift, carry, set down, on a minimum-jerk clock.

The foot rises first and lands last: horizontal travel runs while the foot is up,
height on a smooth plateau that is zero with zero slope at lift-off and touchdown, so the sole
neither scuffs on the way out nor slaps on the way in.
"""

from __future__ import annotations

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.profiles import cruise_step, smootherstep

# Horizontal travel happens between these fractions of the swing.
CARRY_START = 0.1
CARRY_END = 0.75
# The foot rises over the first part, stays up while it travels, and comes down at the end.
RISE_END = 0.3
FALL_START = 0.7


def lift_profile(s: float, rise_end: float = RISE_END, fall_start: float = FALL_START) -> float:
    """0 at both ends with zero slope, 1 while the foot travels."""
    s = min(max(s, 0.0), 1.0)
    if s < rise_end:
        return smootherstep(s / rise_end)
    if s > fall_start:
        return smootherstep((1.0 - s) / (1.0 - fall_start))
    return 1.0


def lift_profile_rise(s: float) -> float:
    """0 at lift-off with zero slope, 1 from RISE_END on (the descent is timed separately)."""
    return smootherstep(min(max(s, 0.0), 1.0) / RISE_END)


def swing_pose(
    start: Pose,
    target: Pose,
    fraction: float,
    lift_m: float,
    touchdown_depth_m: float,
    carry: tuple[float, float] = (CARRY_START, CARRY_END),
    lift: tuple[float, float] = (RISE_END, FALL_START),
    carry_ramp: float = 0.2,
    cruise_share: float = 0.0,
) -> Pose:
    """The swing foot's target at ``fraction`` (0..1) of the swing from ``start`` to ``target``.

    ``carry``: the fractions between which the foot travels; ``lift``: it is fully up between these;
    ``cruise_share`` (0..1) of the travel follows ``cruise_step`` (a cruising speed between speed ramps of
    ``carry_ramp`` of the carry each: a peak speed 1 / (1 - ramp) times the mean, for legs whose servos' top
    speed is the limit), the rest smootherstep (1.875 times the mean)."""
    u = (fraction - carry[0]) / (carry[1] - carry[0])
    carry_s = smootherstep(u)
    if cruise_share > 0.0:
        carry_s += cruise_share * (cruise_step(u, carry_ramp) - carry_s)
    pos = start.pos_m + carry_s * (target.pos_m - start.pos_m)
    # Below the ground by the end: a foot that meets the floor a little early still lands.
    height = lift_m * lift_profile(fraction, *lift) - touchdown_depth_m * smootherstep(fraction)
    pos = pos + np.array([0.0, 0.0, height])
    c = float(carry_s)
    rot = target.rot if c >= 1.0 else (start.rot if c <= 0.0 else _blend_yaw(start.rot, target.rot, c))
    return Pose.taking(pos, rot)


def _blend_yaw(a: np.ndarray, b: np.ndarray, t: float) -> np.ndarray:
    """Rotation part between ``a`` and ``b`` (small angles: normalised linear blend)."""
    m = (1.0 - t) * a + t * b
    u, _, vt = np.linalg.svd(m)
    return u @ vt
