"""The swing sole's pitch in a corrective step: one rule, from the stance sole's IMU tilt and the step's kind.

A corrective step's kind is decided at lift-off from where the capture point is against the stance sole
(``step_kind``). While the foot swings, the body tips with the stance sole, and a swing leg that follows it a
servo lag late carries the sole along: asked level, it struck the ground. So the swing sole is pitched against
the stance sole's tilt (``swing_pitch``):

- a step back: the body rolls onto its heels, and the swing sole is asked toe down by
  ``step.backward_toe_down_tilts`` of the tilt, level again by touchdown (its heel caught the ground behind the
  stance foot, sim/default, 180 deg, 1.0 N s);
- any step but a sideways one, the stance sole tipped toe down: the swing sole goes ``step.toe_lead`` of that
  tilt further toe up than level (the toe struck the ground mid-swing, sim/default, 0 deg, 1.2 N s);
- a step straight ahead: ``step.ahead_toe_lead`` instead, and the sole raised by ``step.ahead_heel_raise`` of
  the heel's drop that the turn causes (the heel of sim/tall's longer sole struck the ground);
- a sideways step: level (the sideways two-step holds its own frame: the counterweight, the body lead).

docs/history/balance.md has the traces and tables behind each.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum, auto

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.rotations import rotation_exp, rotation_log
from robot_idle.pipeline.control.balance_settings import StepSettings
from robot_idle.pipeline.control.placement import heading_of, relative_to
from robot_idle.robot.model import FootGeometry


class StepKind(Enum):
    """A corrective step's kind, decided at lift-off."""

    FORWARD = auto()  # forward or diagonal: none of the others
    AHEAD = auto()  # straight ahead: the capture point past the stance toe, within the sole's diagonal
    BACKWARD = auto()  # the capture point behind the stance sole
    SIDEWAYS = auto()  # a step of the sideways two-step recovery


def step_kind(sideways: bool, stance: Pose, sole: FootGeometry, mid_feet_m: np.ndarray, xi_m: np.ndarray) -> StepKind:
    """The kind of the step lifting off now, from the capture point ``xi_m`` against the stance sole (its plan pose
    ``stance`` and geometry ``sole``), with ``mid_feet_m`` the point between the feet.

    Straight ahead: the capture point is ahead of the stance sole's toe and, seen from between the feet, lies
    within the sole's own diagonal (width / length) of the stance heading. Pushed straight forward, the default
    robot's step at r_P 0.7 with the 0.5 toe lead left the capture point past the new toe before the weight reached
    it (1.2 N s fell); the forward-diagonal steps, at their one-step bound, lost 0.05 N s with the larger gain and
    lead (docs/history/balance.md, "The step straight ahead"), so only these get them."""
    if sideways:
        return StepKind.SIDEWAYS
    ahead = relative_to(stance, xi_m)
    if float(ahead[0]) < -0.5 * sole.length_m:
        return StepKind.BACKWARD
    if float(ahead[0]) <= 0.5 * sole.length_m:
        return StepKind.FORWARD
    rel = ahead - relative_to(stance, mid_feet_m)
    if rel[0] > 0.0 and abs(float(rel[1])) <= rel[0] * sole.width_m / sole.length_m:
        return StepKind.AHEAD
    return StepKind.FORWARD


@dataclass(frozen=True)
class SwingPitch:
    """The swing sole's pitch against the stance sole's tilt, as two turns in the frames they were measured in."""

    toe_down_rad: float = 0.0  # about the swing sole's own lateral axis, on its level-frame (gravity) pose
    toe_up_rad: float = 0.0  # about the stance sole's lateral axis, on the plan-frame pose (negative: toe up)
    lateral: np.ndarray | None = None  # that axis (plan frame); None: no toe-up turn
    raise_m: float = 0.0  # the swing sole raised this much in the plan frame

    def on_level(self, pose: Pose) -> Pose:
        """The swing sole's level-frame pose, turned toe down."""
        if self.toe_down_rad == 0.0:
            return pose
        c, s = math.cos(self.toe_down_rad), math.sin(self.toe_down_rad)
        return Pose(pose.pos_m, pose.rot @ np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]))

    def on_plan(self, pose: Pose) -> Pose:
        """The swing sole's plan-frame pose, turned toe up and raised."""
        if self.lateral is None:
            return pose
        return Pose(
            pose.pos_m + np.array([0.0, 0.0, self.raise_m]), rotation_exp(self.toe_up_rad * self.lateral) @ pose.rot
        )


LEVEL = SwingPitch()


def swing_pitch(
    kind: StepKind,
    level_rot: np.ndarray,
    stance_rot: np.ndarray,
    descent: float,
    swing_sole_length_m: float,
    settings: StepSettings,
) -> SwingPitch:
    """The swing sole's pitch in a step of ``kind``: ``level_rot`` the stance sole's tilt seen by the IMU (plan ->
    level frame, identity while the sole is flat), ``stance_rot`` its plan-frame orientation, ``descent`` how far
    the foot has come down toward touchdown (0 to 1)."""
    if kind is StepKind.SIDEWAYS:
        return LEVEL
    toe_down = 0.0
    if kind is StepKind.BACKWARD:
        # Level again by touchdown: a sole set down toe first has the CoP at its toe, far ahead of the capture
        # point behind it, which ran off past the new heel before the sole rolled flat.
        tilt = float(math.acos(max(-1.0, min(1.0, level_rot[2, 2]))))
        toe_down = (1.0 - descent) * (settings.backward_toe_down_tilts * tilt)
    lead = settings.ahead_toe_lead if kind is StepKind.AHEAD else settings.toe_lead
    if lead <= 0.0:
        return SwingPitch(toe_down_rad=toe_down)
    lateral = heading_of(stance_rot)[:, 1]
    # The tilt's pitch about the stance sole's lateral axis, as the turn that undoes it (negative: toe down).
    # Toe down only: the same lead against a heel-down tilt let sim/tall fall at 135 deg, 3.0 N s.
    pitch = float(rotation_log(level_rot.T) @ lateral)
    if pitch >= 0.0:
        return SwingPitch(toe_down_rad=toe_down)
    turn = lead * pitch
    raise_m = 0.0
    if kind is StepKind.AHEAD:
        # The toe-up turn about the ankle drops the heel by about half the sole's length times the turn; with the
        # larger lead the heel of sim/tall's longer sole then struck the ground before the foot was over its spot.
        # Raised by all of the drop, the default robot's forward step lost what the lead gave (docs/history/balance.md).
        raise_m = settings.ahead_heel_raise * 0.5 * swing_sole_length_m * math.sin(abs(turn))
    return SwingPitch(toe_down_rad=toe_down, toe_up_rad=turn, lateral=lateral, raise_m=raise_m)
