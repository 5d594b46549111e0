"""A point moved on a minimum-jerk profile: the balance controller's pelvis target between its goals."""

from __future__ import annotations

import numpy as np

from robot_idle.profiles import smootherstep


class Blend:
    """A minimum-jerk move of a point from where it is to a goal over a duration."""

    def __init__(self, start: np.ndarray) -> None:
        self.start = start.copy()
        self.goal = start.copy()
        self.t0 = 0.0
        self.duration_s = 1.0

    def to(self, goal: np.ndarray, t_s: float, duration_s: float, now: np.ndarray) -> None:
        """From ``now`` at ``t_s`` to ``goal`` over ``duration_s`` (at least 1 ms)."""
        self.start, self.goal, self.t0, self.duration_s = _held(now), _held(goal), t_s, max(duration_s, 1e-3)

    def hold(self, point: np.ndarray, t_s: float) -> None:
        """At ``point`` (read-only: taken as it is) from ``t_s`` on: ``to(point, t_s, 1e-3, point)``."""
        self.start = self.goal = point
        self.t0, self.duration_s = t_s, 1e-3

    def at(self, t_s: float) -> np.ndarray:
        """Where the point is at ``t_s``."""
        return self.start + smootherstep((t_s - self.t0) / self.duration_s) * (self.goal - self.start)


def _held(point: np.ndarray) -> np.ndarray:
    """``point`` kept as it is if read-only (a Pose's: quiet stance hands one over every tick), else a copy."""
    return point if not point.flags.writeable else point.copy()
