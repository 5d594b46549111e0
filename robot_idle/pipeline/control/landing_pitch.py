"""The swing sole set down flatter on legs slow for their pendulum: its pitch goal led toe down through the descent.

The swing path asks for a level sole all the way down, but the servos do not follow together. On legs slow for
their pendulum the forward swing runs the hip and knee servos at their speed cap to the end, and they trail their
goals more than the ankle does, so the sole comes down turned by the difference. Measured on sim/tall at 0.25 m/s
(seed 0, leg servos 0.58 omega): at the timed touchdown the hip and knee trail their goals by 12 degrees each and
the ankle by 1-2, and the sole came down toe up by 3.5-5 degrees, heel first, moving forward at 0.5-0.7 m/s. Its
heel contacts have little grip in yaw: the landing's braking force, beside the body, turned the whole robot about
that heel by 4.4 degrees (median) in the 80-130 ms the sole took to roll flat, and the sole slid 5.8 mm (median)
there, every step; the rest of the loaded phase slid none. On sim/default (leg servos fast enough, 0.74 omega) the
sole comes down within 0.5-3 degrees of level with the foot nearly stopped, and its loaded phases slide 0.3-1.2 mm
there.

So walking forward the sole's goal is pitched toe down from where the swing path starts down, blended in to its
touchdown, by ``slow_leg_landing_pitch_rad`` x the forward swing shape's share (pace_share: the leg servos at
their cap through the swing) x the leg servos' speed shortfall for their pendulum (1 - the leg speed share; the
trunk lean's scale, walk.py): 0.06 rad (3.5 degrees) on sim/tall at 0.25 m/s, none on sim/default at any speed.

Not all of the turn is taken out, and it does not meet the 3 mm goal (docs/walking.md, 20 s at 0.25 m/s, seeds
0-15): led so, sim/tall's largest loaded-sole slip is 5.5-7.6 mm on the 14 seeds that walk (without the lead 6.7-12.0
mm), and 2 of 16 fall either way (seeds 3 and 8 with it, 1 and 2 without). Led by 5 degrees, 3 of 8 fell: the
landing's braking is part of the gait's pace, and without it the body ran ahead of its steps. Fed back from the
encoders through the descent, or learnt from the landings, it fell more often (1 to 7 of 8).
"""

from __future__ import annotations

import math

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.profiles import smootherstep


def descent_share(lead_fraction: float, fall_start_fraction: float) -> float:
    """0 until the swing path starts down (``fall_start_fraction`` of the swing), 1 at its touchdown, smooth."""
    if lead_fraction <= fall_start_fraction:
        return 0.0
    return float(smootherstep(min(1.0, (lead_fraction - fall_start_fraction) / (1.0 - fall_start_fraction))))


def landing_pitch_rad(slow_leg_landing_pitch_rad: float, pace_share: float, leg_speed_share: float) -> float:
    """The toe-down lead at touchdown: the setting x the forward swing shape's share x the leg servos' shortfall."""
    return slow_leg_landing_pitch_rad * min(1.0, max(0.0, pace_share)) * (1.0 - min(1.0, max(0.0, leg_speed_share)))


def pitched_down(goal: Pose, pitch_rad: float) -> Pose:
    """``goal`` turned by ``pitch_rad`` toe down about its own left axis (unchanged at 0)."""
    if pitch_rad == 0.0:
        return goal
    c, s = math.cos(pitch_rad), math.sin(pitch_rad)
    return Pose.taking(goal.pos_m, goal.rot @ np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]))
