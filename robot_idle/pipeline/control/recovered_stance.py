"""After a recovery's last step: the loaded foot's plan place follows where the encoders put it.

A step's touchdown records the landed foot where its sole really is, but the recovery goes on after it: the body
rocks over the new stance, and that rocking lifts one sole or the other off the ground and sets it down again, still
moving, somewhere the plan does not know (sim/tall, 180 deg, 2.05 N s: the old stance foot was thrown up for 0.25 s
and came down 16 mm forward and 10 mm out; then the stepped foot was lifted for 0.15 s and came down 33 mm from its
record). The plan's foot-to-foot vector then disagrees with the real one by 10-15 mm, the stiff legs squeeze the
soles against each other (3-5 N each way, by ground truth) and the soles creep until the squeeze is gone (3 mm in
the 1.5 s after the recovery, and on). Here, for a while after each touchdown of a recovery, while both soles are
on the ground and flat (IMU-tipped estimate), the plan place of the foot that is not the estimate's base glides to
where the encoders have it (from the base sole's plan pose), so the legs stop pushing the soles apart.

The glide stops a dead band short of the encoders' place: at rest, with no squeeze, the plan and the encoders
differ by the servos' errors under load (about 0.3 mm in the tall robot's quiet stance), and following that too
would take the servo error the load needs away (the creep a glide-back fix of the quiet-stance shuffle caused,
docs/balance.md, Known limits). Only the controller's own senses are used: the joint encoders and the IMU.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pydantic

from robot_idle.config.loader import StrictModel
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.body_scale import BodyScale
from robot_idle.pipeline.control.tipped_state import TippedBodyState
from robot_idle.pipeline.estimate import BodyState


class RecoveredStanceSettings(StrictModel):
    """configs/behaviour.yaml ``balance.recovered_stance:``."""

    follow: bool = pydantic.Field(
        True,
        description="after each touchdown of a recovery, the foot that is not the estimate's base has its plan place "
        "follow where the encoders put it, while both soles are down and flat: the rocking after a step sets soles "
        "down where the plan does not know, and the legs squeeze them apart (docs/balance.md)",
    )
    window_pendulum_times: float = pydantic.Field(
        10.0, ge=0.0, le=100.0, description="for this long after each touchdown of a recovery (in 1/omega)"
    )
    glide_pendulum_times: float = pydantic.Field(
        1.0, gt=0.0, le=20.0, description="the plan place closes on the encoders' with this time constant (in 1/omega)"
    )
    dead_band_legs: float = pydantic.Field(
        0.005,
        ge=0.0,
        le=0.1,
        description="and stops this far (in leg lengths) short of it: the servos' own errors under load, not a squeeze",
    )
    keep_leg_reach: bool = pydantic.Field(
        True,
        description="the stance pelvis after steps goes down so that a leg whose sole stands ahead of or behind its hip "
        "keeps its stance hip-to-sole length: straight legs near their singularity rocked the robot from sole to sole "
        "(robot_idle/pipeline/control/stance_reach.py)",
    )
    leg_reach_slack_legs: float = pydantic.Field(
        0.01,
        ge=0.0,
        le=0.1,
        description="that drop less this (in leg lengths): the fraction of a millimetre a sideways two-step's feet "
        "apart fore and aft ask is not made",
    )
    flat_within_rad: float = pydantic.Field(
        0.05,
        ge=0.0,
        le=0.5,
        description="both soles count as down and flat with the base sole (IMU) and the other (encoders) within this "
        "of level and the other's sole height within balance.step.early_contact_legs",
    )


@dataclass(frozen=True)
class _Scale:
    window_s: float
    glide_s: float
    dead_band_m: float


class RecoveredStance:
    """``landed(t)`` at each touchdown of a recovery; ``follow(state, feet, dt)`` every tick after it."""

    def __init__(self, settings: RecoveredStanceSettings, body: BodyScale, on_ground_m: float) -> None:
        self.settings = settings
        t = body.pendulum_time_s
        self._scale = _Scale(
            window_s=settings.window_pendulum_times * t,
            glide_s=settings.glide_pendulum_times * t,
            dead_band_m=settings.dead_band_legs * body.leg_m,
        )
        self._on_ground_m = on_ground_m
        self._landed_s: float | None = None
        self.moved_m = 0.0  # how far the plan places were moved in all (the report)

    def landed(self, t_s: float) -> None:
        """A recovery's foot has come down: the rocking that follows may set soles down anywhere."""
        self._landed_s = t_s

    def follow(self, state: BodyState, feet: dict[Side, Pose], dt_s: float) -> None:
        """Moves ``feet[state.support.other]`` toward where the encoders have it (in place: the one set of feet)."""
        if self._landed_s is None or not self.settings.follow or not isinstance(state, TippedBodyState):
            return
        if state.t_s - self._landed_s > self._scale.window_s:
            self._landed_s = None
            return
        if not self._both_down(state):
            return
        other = state.support.other
        plan = feet[other]
        gap = np.asarray(state.other_sole_m[:2], dtype=float) - plan.pos_m[:2]
        norm = float(np.linalg.norm(gap))
        excess = norm - self._scale.dead_band_m
        if excess <= 0.0:
            return
        share = 1.0 - math.exp(-dt_s / self._scale.glide_s)
        move = gap * (share * excess / norm)
        pos = plan.pos_m.copy()
        pos[:2] += move
        feet[other] = Pose(pos, plan.rot)
        self.moved_m += float(np.linalg.norm(move))

    def _both_down(self, state: TippedBodyState) -> bool:
        flat = self.settings.flat_within_rad
        return (
            float(state.other_sole_m[2]) < self._on_ground_m
            and state.sole_tilt_rad < flat
            and state.other_sole_tilt_rad < flat
        )
