"""The step straight ahead: the stance body leaned with its sole's tilt, a longer reach, a longer stand after it.

Pushed straight forward (sim/default, 0 deg, 1.19-1.25 N s), the step straight ahead (swing_pitch.StepKind.AHEAD)
landed on its 0.45-leg limit while the body tipped 0.38-0.41 rad over the stance toe as one piece: the stance ankle,
a position servo, held the shank square to a sole that rolled onto its toe. After touchdown the old stance foot hung
20-60 mm up, toe down, the weight all on the new foot, and either the capture point ran on past the new toe or the
body rocked back over the hanging foot and fell sideways (docs/balance.md, "The forward edge").

Three settings, each only for a step straight ahead (``step.ahead_*``):

- the step may reach ``ahead_max_forward_legs`` (0.55 leg, the step back's own limit) instead of 0.45: the capture
  point at touchdown was 30-50 mm past the 0.45-leg spot (balance.py's ``_ahead_limits``);
- after its touchdown the robot stands on the new stance for ``ahead_transfer_pendulum_times`` (6 / omega) before
  another step may start: at the usual 2.25 / omega the next step lifted while the body still rocked on the new foot
  with the old one in the air, and stepped the front foot back under the rebound (balance.py's ``_transfer_s``);
- ``stance_lean`` (``ahead_stance_lean``, off by default): during the swing the pelvis goal is turned forward about
  the stance sole by a share of that sole's toe-down tilt (IMU), in the plan frame, so the stance ankle gives with
  the body instead of rolling the sole over its toe. At 0.2, with the two above, sim/default stood every fixed push
  at 1.19-1.24 N s on seeds 1-4, but sim/tall's swing toe then struck the ground mid-swing and it fell at 2.70-2.72
  N s, which it stands without the lean; so it stays off.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.rotations import rotation_exp, rotation_log
from robot_idle.pipeline.control.output import ControllerOutput
from robot_idle.pipeline.control.placement import heading_of
from robot_idle.pipeline.control.swing_pitch import StepKind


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
