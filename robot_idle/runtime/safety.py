"""The last stage before a backend: joint limits (with margin), speed cap, NaN guard.

Whatever the stages before it produce, what reaches a backend is finite, inside the joint
limits less a margin, and no further from the previous target than the servo can travel
in one tick.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from robot_idle.compiled import kernel
from robot_idle.errors import BackendError, ConfigError


@dataclass(frozen=True)
class SafetyResult:
    """What the filter let through, and what it had to change."""

    q_rad: np.ndarray
    n_limit_clamped: int
    n_speed_capped: int
    rejected_non_finite: bool

    @classmethod
    def trusted(cls, q_rad: np.ndarray, n_limit_clamped: int, n_speed_capped: int) -> SafetyResult:
        """A let-through result (it converts nothing) without a frozen dataclass's per-field setattr: the
        filter makes one every tick."""
        result = object.__new__(cls)
        fields = result.__dict__  # item by item: less than an update() with keywords
        fields["q_rad"] = q_rad
        fields["n_limit_clamped"] = n_limit_clamped
        fields["n_speed_capped"] = n_speed_capped
        fields["rejected_non_finite"] = False
        return result


class SafetyFilter:
    """Clamp to limits, cap per-tick travel, hold the last good targets on NaN/inf."""

    def __init__(
        self,
        lower_rad: np.ndarray,
        upper_rad: np.ndarray,
        max_speed_rad_s: np.ndarray,
        margin_rad: float,
        speed_scale: float = 1.0,
        joint_names: Sequence[str] = (),
    ) -> None:
        lower = np.asarray(lower_rad, dtype=float)
        upper = np.asarray(upper_rad, dtype=float)
        narrow = np.flatnonzero(upper - lower <= 2 * margin_rad)
        if narrow.size:
            names = ", ".join(joint_names[int(i)] for i in narrow) if joint_names else f"joint index {narrow[0]}"
            raise ConfigError(
                "behaviour settings",
                "safety.limit_margin_rad",
                f"{margin_rad} rad leaves no range for {names}; lower it",
            )
        self.lower_rad = lower + margin_rad
        self.upper_rad = upper - margin_rad
        self._max_speed = np.asarray(max_speed_rad_s, dtype=float) * speed_scale
        self._max_speed.setflags(write=False)  # the per-tick travel below is worked out from it once per dt
        self._step_dt: float | None = None
        self._step = self._max_speed
        self._last: np.ndarray | None = None
        self.non_finite_events = 0

    def reset(self, q_rad: np.ndarray) -> None:
        """Start from the robot's present targets (clamped into the safe range)."""
        self._last = np.clip(np.asarray(q_rad, dtype=float), self.lower_rad, self.upper_rad)

    @property
    def max_speed_rad_s(self) -> np.ndarray:
        """Each joint's speed cap (rad/s, the speed scale applied; read-only)."""
        return self._max_speed

    @property
    def last_rad(self) -> np.ndarray:
        if self._last is None:
            raise BackendError("safety filter used before reset(q) gave it the robot's present position")
        return self._last.copy()

    def filter(self, q_rad: np.ndarray, dt_s: float) -> SafetyResult:
        last = self._last
        if last is None:
            raise BackendError("safety filter used before reset(q) gave it the robot's present position")
        q = np.asarray(q_rad, dtype=float)
        if q.shape != last.shape:
            self.non_finite_events += 1
            return SafetyResult(last.copy(), 0, 0, True)
        if dt_s != self._step_dt:  # the loop's dt is fixed: the travel per tick is the same product every tick
            self._step = self._max_speed * dt_s
            self._step_dt = dt_s
        capped = np.empty(last.shape)  # last is float64 (np.empty_like is a Python-level wrapper: twice the cost)
        n_limit, n_speed = _clamp_and_cap(q, self.lower_rad, self.upper_rad, self._step, last, capped)
        if n_limit < 0:  # a NaN or an infinity: hold the last good targets
            self.non_finite_events += 1
            return SafetyResult(last.copy(), 0, 0, True)
        self._last = capped
        return SafetyResult.trusted(capped.copy(), n_limit, n_speed)


@kernel()
def _clamp_and_cap(
    q: np.ndarray, lower: np.ndarray, upper: np.ndarray, step: np.ndarray, last: np.ndarray, out: np.ndarray
) -> tuple[int, int]:
    """``out`` = q clamped into [lower, upper], then to within ``step`` of ``last`` (np.minimum(np.maximum(...))
    both times, the same floats); returns how many joints each changed, or (-1, -1) with ``out`` untouched
    when ``q`` holds a NaN or an infinity."""
    for i in range(q.size):
        if not math.isfinite(q[i]):
            return -1, -1
    n_limit = 0
    n_speed = 0
    for i in range(q.size):
        clamped = min(max(q[i], lower[i]), upper[i])
        if clamped != q[i]:
            n_limit += 1
        capped = min(max(clamped, last[i] - step[i]), last[i] + step[i])
        if capped != clamped:
            n_speed += 1
        out[i] = capped
    return n_limit, n_speed
