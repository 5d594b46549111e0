"""The stance pelvis lowered over feet set apart fore and aft, so that each leg keeps its stance length.

After a step straight ahead the feet stand a step apart, and the stance pelvis (over the middle of the feet, at the
nominal height) is then further from each sole than in the stance. The knees are only slightly bent there: traced on
sim/default (0 deg, 1.24 N s, seed 2; docs/balance.md), the legs stood straight, the IK's knee goals jumped between
0 and 0.5 rad near that singularity, the robot rocked from sole to sole, turned about the vertical with each lift,
and a sole set down on its heel corner slid 3.8 mm. The drop that gives each leg back its stance hip-to-sole length
(the hip taken over its sole's stance place, the leg its vertical stance length) keeps the knees bent.

Only the offsets along the feet's heading count: with the sideways offsets too the pelvis also went down over the
sideways two-step's wide stance, and slips there went up (sim/default 270 deg 1.59 N s seed 2, 2.73 -> 3.14 mm).
And a slack is left out of the drop (balance.recovered_stance.leg_reach_slack_legs): a sideways two-step's feet
end a few centimetres apart fore and aft, a drop of 0.2-0.3 mm, and that alone moved its slip after by chance
(sim/tall 90 deg 3.25 N s seed 2: 2.95 -> 3.21 mm).
"""

from __future__ import annotations

import math

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.footsteps import halfway_yaw
from robot_idle.pipeline.control.nominal import NominalBody


class StanceReach:
    """``drop_m(feet, pelvis_xy)``: how far below its stance height the pelvis stands over ``feet``, less ``slack_m``."""

    def __init__(self, enabled: bool, nominal: NominalBody, leg_m: float, slack_m: float) -> None:
        self._enabled = enabled
        self._slack_m = slack_m
        mid_x = 0.5 * float(nominal.feet[Side.LEFT].pos_m[0] + nominal.feet[Side.RIGHT].pos_m[0])
        # Each hip over its own sole's stance place: how far that lies ahead of the feet's middle.
        self._hip_ahead_m = {side: float(nominal.feet[side].pos_m[0]) - mid_x for side in Side}
        self._leg_m = leg_m

    def drop_m(self, feet: dict[Side, Pose], pelvis_xy_m: np.ndarray) -> float:
        """The drop over ``feet`` with the pelvis at ``pelvis_xy_m``: 0 in the stance, and for a sole ``d`` ahead of or
        behind its hip, ``leg - sqrt(leg^2 - d^2)`` (the larger of the two legs'), less the slack."""
        if not self._enabled:
            return 0.0
        yaw = halfway_yaw(feet[Side.LEFT], feet[Side.RIGHT])
        c, s = math.cos(yaw), math.sin(yaw)
        px, py = float(pelvis_xy_m[0]), float(pelvis_xy_m[1])
        leg = self._leg_m
        drop = 0.0
        for side in Side:
            sole = feet[side].pos_m
            ahead = (float(sole[0]) - px) * c + (float(sole[1]) - py) * s - self._hip_ahead_m[side]
            d = min(abs(ahead), leg)
            drop = max(drop, leg - math.sqrt(leg * leg - d * d))
        return max(drop - self._slack_m, 0.0)
