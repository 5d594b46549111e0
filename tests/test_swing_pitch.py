"""The swing sole's pitch rule (robot_idle/pipeline/control/swing_pitch.py), on the shipped settings and the default
robot's sole: the step's kind from the capture point at lift-off, and the pitch from the stance sole's tilt."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot_idle.app.settings import load_settings
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.rotations import rotation_exp
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.swing_pitch import LEVEL, StepKind, step_kind, swing_pitch
from robot_idle.robot.model import RobotModel

STEP = load_settings(None).balance.step
SOLE = RobotModel.load("default").feet[Side.LEFT]
TILT_RAD = 0.2
YAW_RAD = 0.4  # the stance sole turned on the ground: the lateral axis is its own, not the world's


def _stance(yaw_rad: float = YAW_RAD) -> Pose:
    return Pose(np.array([0.1, 0.05, 0.0]), rotation_exp(np.array([0.0, 0.0, yaw_rad])))


def _tipped(stance: Pose, toe_down_rad: float) -> np.ndarray:
    """level_rot (plan -> level) of a stance sole tipped ``toe_down_rad`` about its lateral axis (negative: heel down)."""
    lateral = stance.rot[:, 1]
    return rotation_exp(toe_down_rad * lateral)


def _toe_up_rad(rot: np.ndarray) -> float:
    """How far the sole's toe points up from level."""
    return math.asin(float(rot[:, 0] @ np.array([0.0, 0.0, 1.0])))


def _point(stance: Pose, ahead_m: float, left_m: float) -> np.ndarray:
    return stance.pos_m + stance.rot @ np.array([ahead_m, left_m, 0.0])


def test_the_step_kind_comes_from_the_capture_point_against_the_stance_sole() -> None:
    stance = _stance()
    half = 0.5 * SOLE.length_m
    mid = _point(stance, 0.0, -0.05)  # the right foot beside it
    assert step_kind(False, stance, SOLE, mid, _point(stance, -1.1 * half, 0.0)) is StepKind.BACKWARD
    assert step_kind(False, stance, SOLE, mid, _point(stance, -0.9 * half, 0.0)) is StepKind.FORWARD
    assert step_kind(False, stance, SOLE, mid, _point(stance, 0.9 * half, 0.0)) is StepKind.FORWARD
    # Past the toe and within the sole's diagonal of the heading, seen from between the feet: straight ahead.
    ahead = 1.5 * half
    diagonal = ahead * SOLE.width_m / SOLE.length_m
    assert step_kind(False, stance, SOLE, mid, _point(stance, ahead, -0.05 + 0.9 * diagonal)) is StepKind.AHEAD
    assert step_kind(False, stance, SOLE, mid, _point(stance, ahead, -0.05 + 1.1 * diagonal)) is StepKind.FORWARD
    assert step_kind(True, stance, SOLE, mid, _point(stance, ahead, -0.05)) is StepKind.SIDEWAYS


@pytest.mark.parametrize(("kind", "lead"), [(StepKind.FORWARD, STEP.toe_lead), (StepKind.AHEAD, STEP.ahead_toe_lead)])
def test_a_toe_down_stance_pitches_the_swing_sole_toe_up_beyond_level(kind: StepKind, lead: float) -> None:
    stance = _stance()
    pitch = swing_pitch(kind, _tipped(stance, TILT_RAD), stance.rot, 0.0, SOLE.length_m, STEP)
    assert pitch.toe_down_rad == 0.0
    assert pitch.toe_up_rad == pytest.approx(-lead * TILT_RAD, abs=1e-9)
    level_sole = Pose(np.zeros(3), stance.rot)
    up = pitch.on_plan(level_sole)
    assert _toe_up_rad(up.rot) == pytest.approx(lead * TILT_RAD, abs=1e-9)
    # Turned about the stance sole's own lateral axis: its heading stays the stance's.
    assert float(up.rot[:, 1] @ stance.rot[:, 1]) == pytest.approx(1.0, abs=1e-9)
    raise_m = STEP.ahead_heel_raise * 0.5 * SOLE.length_m * math.sin(lead * TILT_RAD) if kind is StepKind.AHEAD else 0.0
    assert pitch.raise_m == pytest.approx(raise_m, abs=1e-12)
    assert float(up.pos_m[2]) == pytest.approx(raise_m, abs=1e-12)


@pytest.mark.parametrize("kind", [StepKind.FORWARD, StepKind.AHEAD])
def test_a_heel_down_or_flat_stance_leaves_a_forward_swing_sole_level(kind: StepKind) -> None:
    stance = _stance()
    for tilt in (-TILT_RAD, 0.0):
        pitch = swing_pitch(kind, _tipped(stance, tilt), stance.rot, 0.0, SOLE.length_m, STEP)
        assert pitch == LEVEL


def test_a_step_back_goes_toe_down_by_the_tilt_and_level_again_by_touchdown() -> None:
    stance = _stance()
    heel_down = _tipped(stance, -TILT_RAD)
    for descent in (0.0, 0.5, 1.0):
        pitch = swing_pitch(StepKind.BACKWARD, heel_down, stance.rot, descent, SOLE.length_m, STEP)
        want = (1.0 - descent) * STEP.backward_toe_down_tilts * TILT_RAD
        assert pitch.toe_down_rad == pytest.approx(want, abs=1e-9)
        assert pitch.lateral is None  # heel down: no toe-up turn on top
        sole = pitch.on_level(Pose(np.zeros(3), stance.rot))
        assert _toe_up_rad(sole.rot) == pytest.approx(-want, abs=1e-9)


def test_a_sideways_step_keeps_the_swing_sole_level() -> None:
    stance = _stance()
    for tilt in (-TILT_RAD, TILT_RAD):
        assert swing_pitch(StepKind.SIDEWAYS, _tipped(stance, tilt), stance.rot, 0.0, SOLE.length_m, STEP) == LEVEL
