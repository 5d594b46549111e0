"""A foot a recovery's rocking holds in the air: never the IK's base, and a step with it swings from where it is.

Traced on sim/default (225 deg, 1.43-1.48 N s, seeds 1-2, commit 10e2bb8; docs/balance.md "The second step of a
recovery"): the first step (the free foot back and in) lands with the capture point 35-55 mm behind its heel. The
body turns back over that heel (trunk 0.5 rad) and the foot that carried the first step, 80 mm ahead of it, rises
40-45 mm with no weight on it for 0.4 s, then comes down again as the body rocks back. Two things went wrong there:

- the stand controller made that foot the IK's base by where the CoM was (1.45 N s, seed 1, at 1.70 s). The state
  is estimated from the base sole as if it were on the ground, so the body read as tipped by the foot's height,
  the capture point jumped 13 mm out of the soles, and a second step began at once;
- a second step taken with the foot still 21-28 mm up swung from its plan pose on the ground: its path (from the
  ground up to the clearance) drove it onto the floor 0.1 s into the swing, where the body's rocking put twice the
  weight on it and lifted the stance sole instead. The swing sole skimmed (true lift 0), landed 60-125 mm short of
  its aim, and the stance foot was carried 30-55 mm through the air (a fall, or 8.3 mm of slip after the recovery).

So a foot whose sole centre the encoders and IMU put over ``up_m`` (TippedBodyState.other_sole_m, twice the
early-contact height) with no corner on the ground (its tilt taken off over the sole's half diagonal) is not made
the base. The estimate of that lowest point was within 1.5 mm of the simulator's true lowest corner there (7.0 and
12.0 mm against 7.3 and 13.4). A sole tipped onto an edge that touches is down, and may be the base. A swing that takes off with it starts from where it is and is never asked lower than that height
until its descent. Nothing here is robot-specific: the threshold is the robot's own early-contact height (a share of
its leg).

What this does not do: on sim/default at 225 deg past 1.45 N s the rocking still brings the second step's foot down
onto the floor 0.1 s into its swing (the body turns forward onto it faster than the swing leg folds), and a step
taken at once while the foot is highest was tried and cost more than it gave (docs/balance.md).
"""

from __future__ import annotations

import math

from robot_idle.geometry.pose import Pose
from robot_idle.pipeline.control.tipped_state import TippedBodyState
from robot_idle.pipeline.estimate import BodyState
from robot_idle.robot.model import FootGeometry


def lowest_point_m(centre_height_m: float, tilt_rad: float, length_m: float, width_m: float) -> float:
    """A sole's lowest point over the ground from its centre's height and its tilt from level: the drop taken over
    the half diagonal, whichever way the sole is tipped (so at most as high as the true lowest corner)."""
    return centre_height_m - 0.5 * math.hypot(length_m, width_m) * math.sin(min(abs(tilt_rad), 0.5 * math.pi))


class AirborneFoot:
    """Whether the foot that is not the IK's base is off the ground, and how high a swing that took off with it is
    held."""

    def __init__(self, enabled: bool, up_m: float) -> None:
        self._enabled = enabled
        self._up_m = up_m
        self._floor_m = 0.0  # the current swing's take-off height over its landing ground (0: from the floor)

    def up(self, centre_m: float, lowest_m: float) -> bool:
        """A sole whose centre is ``centre_m`` over the ground, its lowest point ``lowest_m``, is in the air: the
        centre over ``up_m`` and no corner on the ground."""
        return self._enabled and centre_m > self._up_m and lowest_m > 0.0

    def other_up(self, state: BodyState, sole: FootGeometry) -> bool:
        """The sole that is not the IK's base (of geometry ``sole``) is in the air, by the encoders and IMU."""
        if not isinstance(state, TippedBodyState):
            return False
        centre = float(state.other_sole_m[2])
        return self.up(centre, lowest_point_m(centre, state.other_sole_tilt_rad, sole.length_m, sole.width_m))

    def take_off(self, state: BodyState, start: Pose, sole: FootGeometry, swings_other: bool) -> Pose:
        """Where a swing of the foot that is not the IK's base (``swings_other``) starts: its plan pose ``start``, or,
        in the air, where the encoders and IMU have it (the plan's heading kept)."""
        if not swings_other or not isinstance(state, TippedBodyState) or not self.other_up(state, sole):
            return start
        return Pose(state.other_sole_m.copy(), start.rot)

    def took_off(self, rise_m: float) -> None:
        """A swing began ``rise_m`` over its landing ground (0 for a foot lifted off the floor)."""
        self._floor_m = max(rise_m, 0.0)

    def held(self, height_m: float, ground_m: float) -> float:
        """The swing sole's height goal before its descent: never under where it took off."""
        return max(height_m, ground_m + self._floor_m)
