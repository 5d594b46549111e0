"""One corrective step as the run's report keeps it: which foot, when, aimed against landed, and its recovery."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.capturability import Recovery


@dataclass(frozen=True)
class StepRecord:
    """One corrective step, aimed against landed (measured from the encoders and IMU)."""

    swing: Side
    step_in: bool  # the first step of a sideways two-step recovery
    recovery: Recovery  # the recovery it belongs to, as chosen from N-step capturability (capturability.py)
    lift_s: float
    planned_touchdown_s: float
    touchdown_s: float
    start_m: np.ndarray
    aimed_m: np.ndarray
    landed_m: np.ndarray

    @property
    def travel_m(self) -> float:
        return float(np.linalg.norm((self.landed_m - self.start_m)[:2]))

    @property
    def error_m(self) -> float:
        return float(np.linalg.norm((self.landed_m - self.aimed_m)[:2]))

    def as_dict(self) -> dict[str, object]:
        return {
            "swing": self.swing.value,
            "step_in": self.step_in,
            "recovery": self.recovery.value,
            "lift_s": round(self.lift_s, 3),
            "touchdown_s": round(self.touchdown_s, 3),
            "late_s": round(self.touchdown_s - self.planned_touchdown_s, 3),
            "travel_mm": round(1000 * self.travel_m, 1),
            "aim_error_mm": round(1000 * self.error_m, 1),
            "start_m": [round(float(v), 4) for v in self.start_m[:2]],
            "aimed_m": [round(float(v), 4) for v in self.aimed_m[:2]],
            "landed_m": [round(float(v), 4) for v in self.landed_m[:2]],
        }
