"""Walking forward, the swing goal sent short of the foothold by as far as the feet have been landing past it.

The footholds and the capture-point plan over them are where the feet are *aimed*; the stance foot's centre of
pressure is where it *landed*. On legs slow for their pendulum the swing carries the foot past its aim: on sim/tall
at 0.25 m/s (seed 0, 3-8 s, leg servos 0.58 omega) each foot landed 21 mm (median; 16-23 mm, p10-p90) ahead of its
aim by the encoders, at 0.1 m/s 58 mm for a 37 mm aim. The next step is paced from the aim (``forward_landing_share``,
below), so the speed stays the command's, but every step begins on a foot 21 mm further ahead
than the plan put it: the model's capture point started each step 9 mm behind the landed sole's centre where its
plan had it 11 mm ahead, the body trails its model by a servo lag on top, and the true capture point began each step
42 mm behind the sole's centre (the heel at -65 mm); the seeds that fell lost that last margin until the body stalled
behind the heel (docs/walking.md).

So walking forward on such legs the overshoot is learnt from the landings and part of it taken out of the goal
the swing leg is sent to, not out of the plan: each landing measures how far past the goal it was sent to it came
(along the foothold's heading, by the encoders), the estimate moves ``gain`` of the way to it, held between 0 and
``max_m`` (a landing short of its aim walking forward is a low swing caught on the floor, not a lag to lead: never
aimed further for it), and the swing path ends ``share`` of it short of the foothold.

Why half of it (``share`` 0.5), sim/tall at 0.25 m/s, 20 s, seeds 0-15 (docs/walking.md): none taken out (before),
2 of 16 fall, the others slide 5.5-7.6 mm (median 6.6); half, none fall, 4.2-7.2 mm (median 5.2), 0.255-0.272 m/s;
three quarters, 1 falls, 3.0-6.7 mm, up to 0.276 m/s; all of it (7 seeds), 4 fall, the others 3.0-4.6 mm at
0.272-0.279 m/s. The more the feet land under the plan, the less the soles slide, and the faster the body runs
ahead of its steps: the long landing was also the gait's brake. sim/default's legs are fast enough (leg speed share
1): nothing is learnt or led there (its 19 mm at 0.3 m/s taken out whole fell at 5.4 s), its gait is as before.
"""

from __future__ import annotations

import collections
import math
from dataclasses import dataclass, field

import numpy as np

from robot_idle.geometry.pose import Pose


def _heading(pose: Pose) -> np.ndarray:
    return np.array([float(pose.rot[0, 0]), float(pose.rot[1, 0])]) / max(
        math.hypot(float(pose.rot[0, 0]), float(pose.rot[1, 0])), 1e-9
    )


@dataclass
class LandingOvershoot:
    """The learnt forward overshoot of the landings (m, along the foothold's heading) and the goal short of it."""

    gain: float
    max_m: float
    share: float
    forward_m: float = 0.0
    # The latest forward landings: how far past its foothold (its aim) each landed, for the benchmarks and tests.
    past_foothold_m: collections.deque[float] = field(default_factory=lambda: collections.deque(maxlen=64))

    def goal(self, foothold: Pose, forward: bool) -> Pose:
        """Where to send the swing foot for ``foothold``: short of it by ``share`` of the learnt overshoot walking
        ``forward``."""
        if not forward or self.forward_m == 0.0 or self.share == 0.0:
            return foothold
        back = _heading(foothold) * (self.share * self.forward_m)
        return Pose.taking(foothold.pos_m - np.array([back[0], back[1], 0.0]), foothold.rot)

    def learn(self, landed_m: np.ndarray, foothold: Pose, forward: bool) -> None:
        """One landing at ``landed_m`` (ground plane) for ``foothold``, whose goal was ``goal(foothold, forward)``."""
        if not forward:
            return
        sent = self.goal(foothold, forward)
        heading, landed = _heading(foothold), np.asarray(landed_m, dtype=float)[:2]
        past = float(heading @ (landed - sent.pos_m[:2]))  # past the goal it was sent to
        self.past_foothold_m.append(float(heading @ (landed - foothold.pos_m[:2])))
        self.forward_m = min(max(self.forward_m + self.gain * (past - self.forward_m), 0.0), self.max_m)


def forward_landing_share(landed: Pose, aimed: Pose, pace_share: float, leg_speed_share: float) -> float:
    """Walking forward, the share of the stance foot's landing error the next step takes out: the forward
    shape's (``pace_share``), and all of a landing long of its aim on legs slow for their pendulum
    (``leg_speed_share`` under 1).

    A short landing in the rest shape is a low swing caught on the floor (walk.py ``_planned_step``). A long one on
    slow legs is the swing path's lead for the lagging servos carrying the foot past its aim: on sim/tall (leg
    servos 0.58 omega) at 0.1 m/s every foot landed 58 mm ahead of the stance foot for a 37 mm aim, the gait
    kept the extra 21 mm each step and walked 0.17 m/s; at 0.15 / 0.2 m/s the same overrun (0.25-0.34 m/s)
    braked on the next footholds, pitched the trunk back and fell (3.4-7 s). Fast legs (sim/default) land on
    their aim: their share stays the forward shape's."""
    if leg_speed_share >= 1.0:
        return pace_share
    long_by = float(_heading(aimed) @ (landed.pos_m[:2] - aimed.pos_m[:2]))
    return 1.0 if long_by > 0.0 else pace_share
