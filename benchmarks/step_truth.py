"""Aimed against landed, from the simulator's ground truth (benchmark only: the controller senses servo positions and
the IMU, never this).

The controller records each step as it planned it (``balance.step_records``: swing foot, lift-off time, planned
touchdown, where it took off from and where it aimed, in its own plan frame). ``SoleTrack`` samples the true sole
sites and their normal forces every tick; ``measure_steps`` pairs the two:

- touchdown: the first tick after lift-off at which the swing sole, having been off the ground (its normal force
  under ``AIRBORNE_SHARE`` of the weight), carries ``LOADED_SHARE`` of it again; a sole that never came off has no
  touchdown of its own (the controller's is used, and ``dragged`` says so);
- landed position error: the true displacement of the swing sole from lift-off to touchdown against the displacement
  the plan aimed (aimed - start). Both are differences, so neither the plan frame's offset from the world nor a stance
  sole that slides moves them (the controller's own figure, kinematics anchored on the stance sole, counts the stance
  sole's slide as a landing error); along and across the push direction;
- landing time error: true touchdown - the plan's touchdown time;
- lift: the swing sole's highest point over its lift-off height, against the clearance the plan asked (the
  counterweight's for the free foot lifted out first in an ``out_then_in`` two-step, the step's for any other).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.capturability import Recovery
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim

AIRBORNE_SHARE = 0.02  # of the weight: a sole carrying less is off the ground
LOADED_SHARE = 0.15  # of the weight: a sole carrying more has landed


class SoleTrack:
    """A tick observer: the true sole positions and normal forces, every tick."""

    def __init__(self) -> None:
        self.sim: MujocoSim | None = None
        self.t_s: list[float] = []
        self.pos_m: dict[Side, list[np.ndarray]] = {s: [] for s in Side}
        self.force_n: dict[Side, list[float]] = {s: [] for s in Side}

    def on_tick(self, tick: TickRecord) -> None:
        if self.sim is None:
            return
        truth = self.sim.truth()
        self.t_s.append(truth.t_s)
        for side in Side:
            self.pos_m[side].append(np.asarray(truth.foot_pos_m[side], dtype=float).copy())
            self.force_n[side].append(float(truth.foot_normal_force_n[side]))

    def arrays(self) -> tuple[np.ndarray, dict[Side, np.ndarray], dict[Side, np.ndarray]]:
        return (
            np.asarray(self.t_s),
            {s: np.asarray(self.pos_m[s]).reshape(-1, 3) for s in Side},
            {s: np.asarray(self.force_n[s]) for s in Side},
        )


@dataclass(frozen=True)
class LandedStep:
    swing: Side
    along_mm: float  # landed - aimed, along the push
    across_mm: float  # landed - aimed, across it (to the push's left)
    late_s: float  # true touchdown - planned touchdown
    lift_mm: float  # the sole's highest point over its lift-off height
    aimed_lift_mm: float
    dragged: bool  # the sole never came off the ground

    @property
    def error_mm(self) -> float:
        return math.hypot(self.along_mm, self.across_mm)


def measure_steps(
    records: list[dict[str, object]],
    t_s: np.ndarray,
    pos_m: dict[Side, np.ndarray],
    force_n: dict[Side, np.ndarray],
    weight_n: float,
    direction_deg: float,
    lift_m: float,
    counterweight_lift_m: float,
) -> list[LandedStep]:
    """Each recorded step (``StepRecord.as_dict``) against the true sole track (``SoleTrack.arrays``); the plan
    asks ``lift_m`` of clearance, ``counterweight_lift_m`` of the first step of a recovery taken out first."""
    a = math.radians(direction_deg)
    along_u = np.array([math.cos(a), math.sin(a)])
    across_u = np.array([-along_u[1], along_u[0]])
    out: list[LandedStep] = []
    for r in records:
        side = Side(str(r["swing"]))
        lift_s = float(r["lift_s"])  # type: ignore[arg-type]
        planned_s = float(r["touchdown_s"]) - float(r["late_s"])  # type: ignore[arg-type]
        start = int(np.searchsorted(t_s, lift_s - 1e-9))
        if start >= len(t_s):
            continue
        force = force_n[side][start:]
        up = np.flatnonzero(force < AIRBORNE_SHARE * weight_n)
        touchdown: int | None = None
        if len(up):
            down = np.flatnonzero(force[up[0] :] >= LOADED_SHARE * weight_n)
            if len(down):
                touchdown = start + int(up[0] + down[0])
        dragged = touchdown is None
        if touchdown is None:
            touchdown = min(int(np.searchsorted(t_s, float(r["touchdown_s"]) - 1e-9)), len(t_s) - 1)  # type: ignore[arg-type]
        track = pos_m[side]
        moved = track[touchdown, :2] - track[start, :2]
        aimed = np.asarray(r["aimed_m"], dtype=float) - np.asarray(r["start_m"], dtype=float)
        miss = moved - aimed[:2]
        lift = float(np.max(track[start : touchdown + 1, 2]) - track[start, 2])
        counterweight = bool(r["step_in"]) and r["recovery"] == Recovery.OUT_THEN_IN.value
        out.append(
            LandedStep(
                swing=side,
                along_mm=1000.0 * float(miss @ along_u),
                across_mm=1000.0 * float(miss @ across_u),
                late_s=float(t_s[touchdown]) - planned_s,
                lift_mm=1000.0 * lift,
                aimed_lift_mm=1000.0 * (counterweight_lift_m if counterweight else lift_m),
                dragged=dragged,
            )
        )
    return out


def summary(steps: list[LandedStep]) -> dict[str, object]:
    """The worst landed error (and its along / across parts), the mean time error, the lowest lift share."""
    if not steps:
        return {}
    worst = max(steps, key=lambda s: s.error_mm)
    return {
        "truth_error_mm_max": round(worst.error_mm, 1),
        "truth_along_mm": round(worst.along_mm, 1),
        "truth_across_mm": round(worst.across_mm, 1),
        "truth_late_s_mean": round(float(np.mean([s.late_s for s in steps])), 3),
        "lift_share_min": round(min(s.lift_mm / max(s.aimed_lift_mm, 1e-9) for s in steps), 2),
        "dragged": sum(s.dragged for s in steps),
    }
