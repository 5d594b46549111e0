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
        self.start, self.goal, self.t0, self.duration_s = now.copy(), goal.copy(), t_s, max(duration_s, 1e-3)

    def at(self, t_s: float) -> np.ndarray:
        """Where the point is at ``t_s``."""
        return self.start + smootherstep((t_s - self.t0) / self.duration_s) * (self.goal - self.start)
