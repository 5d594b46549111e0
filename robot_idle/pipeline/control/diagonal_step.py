"""A step that one step cannot finish goes in under the body, so the weight comes onto it.

Pushed forward and to one side, the foot the capture point heads toward carries the body and the other steps
forward beside it (the soles never cross). The step rule puts it at the stance width. Past the one-step bound
(finite-foot LIPM, Koolen et al. 2012: the capture point at touchdown outside both soles) that step landed with the
capture point just past the new sole's inner edge, between the feet (11 mm at 1.65 N s, 45 deg, on the default
robot). The body, tipped forward over the new sole, had lifted the old stance foot onto its toe; no sole then held
the capture point, the body rolled back toward the old foot while the capture point ran on ahead of it, and it fell
over that toe (docs/history/balance.md, "Forward and forward-diagonal edges on the default robot, traced").

So one-step capturability is checked on the step the rule would take: where the capture point will be at touchdown
(the CoP held at the stance sole's nearest point), against the hull of the stance sole and the sole set down where
the rule puts it. If that hull cannot hold it, the step goes in under the body instead, to the step in's width (the
sideways two-step's first step: the soles' inner edges a gap apart). The new sole then lies under the capture
point: the weight comes onto it while the old foot hangs, and the body rocks back onto both feet. A step nearer the
push's line also reaches further along it (the one-step bound at the step in's width is the larger). Applied to
every diagonal step, that width left a hole at 1.2 N s (45 deg fell); gated here, it changes only the steps past
the one-step bound of the rule's own step.
"""

from __future__ import annotations

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.pipeline.control.placement import relative_to
from robot_idle.pipeline.control.support import convex_hull, distance_outside, sole_corners
from robot_idle.robot.model import FootGeometry


def goes_in(
    stance: Pose,
    stance_foot: FootGeometry,
    landing: Pose,
    swing_foot: FootGeometry,
    capture_at_touchdown_m: np.ndarray,
) -> bool:
    """The step goes in under the body: one step from ``landing`` will not do, and the capture point at touchdown lies
    on the stance side of that landing spot (a narrower step brings the sole nearer it, not away)."""
    xi = np.asarray(capture_at_touchdown_m, dtype=float)[:2]
    out = float(relative_to(stance, landing.pos_m)[1])  # the landing spot's side of the stance sole (its heading frame)
    nearer = float(relative_to(stance, xi)[1]) * np.sign(out) < abs(out)
    return nearer and one_step_short(stance, stance_foot, landing, swing_foot, xi)


def one_step_short(
    stance: Pose,
    stance_foot: FootGeometry,
    landing: Pose,
    swing_foot: FootGeometry,
    capture_at_touchdown_m: np.ndarray,
) -> bool:
    """One-step capturability fails: the capture point at touchdown lies outside the hull of the stance sole and the
    swing sole at ``landing`` (no centre of pressure the two soles can give holds it)."""
    corners = np.vstack([sole_corners(stance, stance_foot), sole_corners(landing, swing_foot)])
    return distance_outside(np.asarray(capture_at_touchdown_m, dtype=float)[:2], convex_hull(corners)) > 0.0
