"""Where a corrective step lands: the capture point at touchdown, inside the step limits.

Everything in the heading frame of the stance sole (x forward, y left). The swing foot steps on its
own side of the stance foot (the soles cross only in a crossing step, which capturability.py offers
where the hip roll carries the leg across), so a capture point heading out over the stance foot's
outer edge otherwise needs two steps:
the swing foot first steps in under the body (``step_in``: its inner edge a gap from the stance
sole's), the weight moves onto it, and the other foot steps out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robot_idle.geometry.pose import Pose


@dataclass(frozen=True)
class StepLimits:
    """Relative to the stance sole, metres (from BalanceScale)."""

    gain: float  # r_P
    max_forward_m: float
    max_backward_m: float
    min_width_m: float  # the stance width: a normal step is at least this wide
    max_width_m: float
    in_width_m: float  # a step in under the body: sole centres this far apart sideways


@dataclass(frozen=True)
class Placement:
    target: Pose  # the swing sole's landing pose, level frame, on the ground
    clipped: bool  # the step limits cut the step short of the capture point


def heading_of(rot: np.ndarray) -> np.ndarray:
    yaw = math.atan2(rot[1, 0], rot[0, 0])
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def relative_to(stance: Pose, point_m: np.ndarray) -> np.ndarray:
    """``point_m`` (ground) in the stance sole's heading frame, (x, y)."""
    heading = heading_of(stance.rot)
    rel = heading.T @ np.array([point_m[0] - stance.pos_m[0], point_m[1] - stance.pos_m[1], 0.0])
    return rel[:2]


def place_step(
    stance: Pose,
    swing_side_sign: float,
    capture_at_touchdown_m: np.ndarray,
    limits: StepLimits,
    step_in: bool = False,
    step_out: bool = False,
    cross: bool = False,
) -> Placement:
    """The landing pose for the swing foot; ``swing_side_sign`` is +1 when it is the left foot. ``cross``: a crossing
    step (capturability.py offers it only where the hip roll carries the leg across), the swing sole on the stance
    sole's far side, their centres the step in's width apart."""
    heading = heading_of(stance.rot)
    rel = relative_to(stance, capture_at_touchdown_m)
    x = limits.gain * float(rel[0])
    if step_in:
        width = limits.in_width_m
        w_clip = width
    elif cross:
        width = -limits.in_width_m
        w_clip = width
    elif step_out:
        width = limits.max_width_m
        w_clip = width
    else:
        # Sideways: at least the stance width; wider when the capture point heads to the swing side.
        width = max(limits.min_width_m, swing_side_sign * float(rel[1]) * limits.gain + 0.5 * limits.min_width_m)
        w_clip = min(width, limits.max_width_m)
    x_clip = min(max(x, -limits.max_backward_m), limits.max_forward_m)
    pos = stance.pos_m + heading @ np.array([x_clip, swing_side_sign * w_clip, 0.0])
    pos[2] = stance.pos_m[2]
    return Placement(Pose(pos, heading), clipped=(x_clip != x or w_clip != width))
