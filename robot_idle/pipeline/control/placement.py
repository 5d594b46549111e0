"""Where a corrective step lands: the capture point at touchdown, inside the step limits.

Everything in the heading frame of the stance sole (x forward, y left). The swing foot may
only step on its own side of the stance foot: the hips cannot cross the legs, so a capture
point heading out over the stance foot's outer edge is not a stepping case.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.pipeline.control.balance_settings import StepSettings


@dataclass(frozen=True)
class Placement:
    target: Pose  # the swing sole's landing pose, level frame, on the ground
    clipped: bool  # the step limits cut the step short of the capture point


def heading_of(rot: np.ndarray) -> np.ndarray:
    yaw = math.atan2(rot[1, 0], rot[0, 0])
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def place_step(
    stance: Pose, swing_side_sign: float, capture_at_touchdown_m: np.ndarray, settings: StepSettings
) -> Placement:
    """The landing pose for the swing foot; ``swing_side_sign`` is +1 when it is the left foot."""
    heading = heading_of(stance.rot)
    rel = heading.T @ np.array(
        [capture_at_touchdown_m[0] - stance.pos_m[0], capture_at_touchdown_m[1] - stance.pos_m[1], 0.0]
    )
    x = settings.step_gain * float(rel[0])
    # Sideways: at least the stance width; wider when the capture point heads to the swing side.
    width = settings.min_width_m + max(
        0.0, swing_side_sign * float(rel[1]) * settings.step_gain - 0.5 * settings.min_width_m
    )
    x_clip = min(max(x, -settings.max_backward_m), settings.max_forward_m)
    w_clip = min(max(width, settings.min_width_m), settings.max_width_m)
    pos = stance.pos_m + heading @ np.array([x_clip, swing_side_sign * w_clip, 0.0])
    pos[2] = stance.pos_m[2]
    return Placement(Pose(pos, heading), clipped=(x_clip != x or w_clip != width))
