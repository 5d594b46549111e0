"""The stance pelvis lowered over feet a step apart fore and aft (robot_idle/pipeline/control/stance_reach.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.body_scale import BodyScale
from robot_idle.pipeline.control.footsteps import yaw_matrix
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.stance_reach import StanceReach
from robot_idle.robot.model import RobotModel


def _moved(feet: dict[Side, Pose], side: Side, shift_m: tuple[float, float]) -> dict[Side, Pose]:
    moved = dict(feet)
    pose = feet[side]
    moved[side] = Pose(pose.pos_m + np.array([shift_m[0], shift_m[1], 0.0]), pose.rot)
    return moved


@pytest.fixture(scope="module")
def reach(default_robot: RobotModel) -> tuple[StanceReach, NominalBody, float]:
    nominal = NominalBody.of(default_robot)
    leg = BodyScale.of(default_robot, nominal).leg_m
    return StanceReach(True, nominal, leg, 0.0), nominal, leg


def test_no_drop_in_the_stance(reach: tuple[StanceReach, NominalBody, float]) -> None:
    stance, nominal, _ = reach
    assert stance.drop_m(dict(nominal.feet), np.zeros(2)) == pytest.approx(0.0, abs=1e-12)


def test_a_sole_ahead_keeps_its_leg_length(reach: tuple[StanceReach, NominalBody, float]) -> None:
    stance, nominal, leg = reach
    ahead = 0.3 * leg
    feet = _moved(dict(nominal.feet), Side.RIGHT, (ahead, 0.0))
    # The pelvis over the middle of the feet: each sole half the step from its hip.
    pelvis = np.array([0.5 * ahead, 0.0])
    half = 0.5 * ahead
    assert stance.drop_m(feet, pelvis) == pytest.approx(leg - math.sqrt(leg * leg - half * half))


def test_a_turned_stance_measures_along_its_heading(reach: tuple[StanceReach, NominalBody, float]) -> None:
    stance, nominal, leg = reach
    yaw = 0.6
    turn = yaw_matrix(yaw)
    feet = {side: Pose(turn @ pose.pos_m, turn @ pose.rot) for side, pose in nominal.feet.items()}
    assert stance.drop_m(feet, np.zeros(2)) == pytest.approx(0.0, abs=1e-12)
    # A sole set wider (across the heading) is no drop; one set ahead (along it) is.
    across = turn[:2, 1] * (0.2 * leg)
    wide = _moved(feet, Side.LEFT, (float(across[0]), float(across[1])))
    assert stance.drop_m(wide, np.zeros(2)) == pytest.approx(0.0, abs=1e-12)
    along = turn[:2, 0] * (0.2 * leg)
    ahead = _moved(feet, Side.LEFT, (float(along[0]), float(along[1])))
    d = 0.2 * leg
    assert stance.drop_m(ahead, np.zeros(2)) == pytest.approx(leg - math.sqrt(leg * leg - d * d))


def test_switched_off(default_robot: RobotModel) -> None:
    nominal = NominalBody.of(default_robot)
    feet = _moved(dict(nominal.feet), Side.RIGHT, (0.1, 0.0))
    assert StanceReach(False, nominal, 0.2, 0.0).drop_m(feet, np.zeros(2)) == 0.0


def test_the_slack_is_left_out(reach: tuple[StanceReach, NominalBody, float]) -> None:
    full, nominal, leg = reach
    feet = _moved(dict(nominal.feet), Side.RIGHT, (0.3 * leg, 0.0))
    pelvis = np.array([0.15 * leg, 0.0])
    drop = full.drop_m(feet, pelvis)
    slack = 0.25 * drop
    assert StanceReach(True, nominal, leg, slack).drop_m(feet, pelvis) == pytest.approx(drop - slack)
    assert StanceReach(True, nominal, leg, 2.0 * drop).drop_m(feet, pelvis) == 0.0
