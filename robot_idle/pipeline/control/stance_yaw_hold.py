"""The stance sole's turn on the ground answered by its hip yaw: the pelvis goal's yaw turned against it.

A sole that carries the body on one heel corner (a point contact: the MJCF's contacts are condim 3, no torsional
grip) turns freely in yaw about that corner, and the ground's force there, beside and behind the body, turns the
whole robot about it; the sole's centre slides with the turn. On legs slow for their pendulum every forward landing
is such a phase: sim/tall's sole comes down heel first and the robot turned about that heel by 4.4 degrees (median)
while the sole rolled flat (docs/walking.md, sim/tall at 0.25 m/s).

The sole cannot turn about the leg's own axis without its heel corner sliding (the corner's friction, a few cm from
that axis, holds it), so a torque of the stance hip's yaw servo reacts on the ground there. The turn is read as the
estimator's heading slip (the trunk's heading from the IMU less the one the encoders give with the support sole at
its record: the support sole's own turn on the ground) since the support foot took over (a landing's own yaw error
is the anchor, not a turn), and the pelvis goal's yaw offset integrates it the other way. Measured (docs/walking.md,
sim/tall at 0.25 m/s: the stance sole's turn answered by its hip): over 16 seeds the largest slip is lower and no
seed falls, though on seed 0 the sliding phases turn no less (2.9 degrees median against 2.4): what it changes is
shown on the distribution, not yet per phase. Turned the same way as the sole (the pelvis goal following the body),
the hip drove the robot further round: sim/default at 0.3 m/s, the sole's reading went from -0.02 to -0.10 rad in
0.3 s with the offset at its bound, and 1-2 of 8 seeds fell.

The offset relaxes toward zero over ``leak_s`` (the heading comes back through soles that lie flat) and stays within
``max_rad``. With no gain it relaxes to zero and stays there: the pelvis goal is as without it."""

from __future__ import annotations

import math
from dataclasses import dataclass

from robot_idle.geometry.side import Side


@dataclass
class StanceYawHold:
    """The pelvis goal's yaw offset against the stance sole's turn (``update`` each tick)."""

    leak_s: float  # the offset's relaxation time constant toward zero (<= 0: none)
    max_rad: float
    offset: float = 0.0
    _support: Side | None = None
    _anchor: float = 0.0

    def update(self, support: Side, heading_slip_rad: float, dt_s: float, gain_per_s: float) -> float:
        """The offset after this tick. ``heading_slip_rad``: the estimator's; ``support``: the sole it anchors on;
        ``gain_per_s``: the integral gain in force (0: not holding; the reading is re-anchored and the offset
        relaxes)."""
        if support is not self._support or gain_per_s <= 0.0:
            self._support = support
            self._anchor = heading_slip_rad
        turn = math.remainder(heading_slip_rad - self._anchor, 2.0 * math.pi)
        if gain_per_s > 0.0:
            self.offset -= gain_per_s * dt_s * turn
        if self.leak_s > 0.0:
            self.offset -= self.offset * min(1.0, dt_s / self.leak_s)
        elif gain_per_s <= 0.0:
            self.offset = 0.0
        self.offset = min(max(self.offset, -self.max_rad), self.max_rad)
        return self.offset
