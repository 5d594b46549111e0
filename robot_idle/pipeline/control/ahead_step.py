"""The step straight ahead's stance lean: the stance ankle gives with the body, ramped in early in the swing.

Pushed straight forward at its edge (sim/default, 0 deg, 1.19-1.25 N s), the body tipped 0.38-0.41 rad over the
stance toe as one piece during the step straight ahead (swing_pitch.StepKind.AHEAD): the stance ankle, a position
servo, held the shank square to a sole that rolled onto its toe (docs/balance.md, "The forward edge"). Turning the
pelvis goal forward about the stance sole by a share of that sole's toe-down tilt (IMU) lets the ankle give with the
body instead, and the sole rolls less far over its toe.

Turned on from lift-off, it cost sim/tall its forward edge: traced at 2.70 N s, the swing hip (already 0.2-0.25 rad
behind its goal) had the pelvis's extra turn to make up as well, the swing sole, carried along with the pelvis a servo
lag late, went 1 mm lower, and its toe, which clears the ground by only 2-3 mm in this step, struck it half way
(100 N) and the foot landed 30 mm short. Raising the swing sole instead (by the toe's drop that the trunk's tip
causes, or turning the swing target with the lean) cleared sim/tall's toe, but sim/default's foot, which meets the
ground toe first a few ticks before the planned touchdown, then came down 20-80 ms later with the capture point past
the new toe (docs/balance.md, "The stance lean from early in the swing"). So the lean ramps in over the swing: none
up to ``ahead_stance_lean_from`` of the swing time, all of it from ``ahead_stance_lean_full`` (0.15 and 0.3). Ramped
in so, sim/tall's forward pushes stand as without the lean (11 of 15 at 2.60-2.74 N s, seeds 1-3) and sim/default's
stand 35 of 36 at 1.19-1.25 N s (seeds 1-4; 28 without the lean). Later ramps (0.2-0.5, 0.4-0.6) let
sim/default fall again at 1.215-1.22 N s, rocking back sideways over the hanging rear foot after the touchdown."""

from __future__ import annotations

import dataclasses

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.rotations import rotation_exp, rotation_log
from robot_idle.pipeline.control.balance_settings import StepSettings
from robot_idle.pipeline.control.output import ControllerOutput
from robot_idle.pipeline.control.placement import heading_of
from robot_idle.pipeline.control.swing_pitch import StepKind


def lean_share(swing_fraction: float, settings: StepSettings) -> float:
    """The share of the stance sole's toe-down tilt the pelvis turns by, ``swing_fraction`` (lift-off 0, the planned
    touchdown 1) into the swing: ``ahead_stance_lean`` ramped in linearly between ``ahead_stance_lean_from`` and
    ``ahead_stance_lean_full``."""
    start, full = settings.ahead_stance_lean_from, settings.ahead_stance_lean_full
    if full <= start:
        ramp = 1.0 if swing_fraction >= start else 0.0
    else:
        ramp = min(max((swing_fraction - start) / (full - start), 0.0), 1.0)
    return settings.ahead_stance_lean * ramp


def stance_lean(
    out: ControllerOutput, kind: StepKind, level_rot: np.ndarray, stance: Pose, share: float
) -> ControllerOutput:
    """``out`` with its pelvis turned forward about the stance sole's centre by ``share`` of that sole's toe-down
    tilt, in a step straight ahead; unchanged otherwise.

    ``level_rot`` maps the plan frame (the stance sole's, which tips with it) into the level frame, as
    TippedBodyState has it; ``stance`` is the stance sole's plan pose. A heel-down tilt leaves the pelvis as it is:
    the step straight ahead only tips forward."""
    if kind is not StepKind.AHEAD or share <= 0.0:
        return out
    lateral = heading_of(stance.rot)[:, 1]
    pitch = float(rotation_log(level_rot.T) @ lateral)  # negative: toe down (the turn that undoes the tilt)
    if pitch >= 0.0:
        return out
    turn = rotation_exp(share * -pitch * lateral)
    pivot = stance.pos_m
    pos = pivot + turn @ (out.pelvis.pos_m - pivot)
    return dataclasses.replace(
        out,
        pelvis=Pose(pos, turn @ out.pelvis.rot),
        com_desired_m=out.com_desired_m + (pos - out.pelvis.pos_m),
    )
