"""The tick's one-pass kinematics against posing the model in the world (AnchoredKinematics).

The estimator (PlacedKinematics) and the feedback (the IK's own centre of mass) each skip a
forward-kinematics pass by moving trunk-frame quantities with one rigid transform; both must
give what AnchoredKinematics gives (model posed with the support sole on its pose, MuJoCo's
subtree centre of mass), up to rounding, on every robot, either support foot, a tipped anchor.
"""

from __future__ import annotations

import numpy as np
import pytest
from ik_support import ROBOTS

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.compose import rpy_matrix
from robot_idle.pipeline.estimate_kinematics import PlacedKinematics
from robot_idle.pipeline.ik.settings import IKSettings
from robot_idle.pipeline.ik.solver import WholeBodyIK
from robot_idle.pipeline.ik.targets import IKTargets
from robot_idle.robot.body_kinematics import AnchoredKinematics
from robot_idle.robot.model import RobotModel

ROUNDING = 1e-12


@pytest.fixture(scope="module", params=ROBOTS)
def robot(request: pytest.FixtureRequest) -> RobotModel:
    return RobotModel.load(request.param)


def _samples(robot: RobotModel) -> list[tuple[np.ndarray, Side, Pose]]:
    rng = np.random.default_rng(3)
    lower, upper = np.asarray(robot.lower_rad), np.asarray(robot.upper_rad)
    out = []
    for k in range(6):
        q = rng.uniform(lower + 0.1 * (upper - lower), upper - 0.1 * (upper - lower))
        anchor = Pose(rng.normal(0.0, 0.05, 3), rpy_matrix(rng.normal(0.0, 0.2, 3)))
        out.append((q, Side.LEFT if k % 2 else Side.RIGHT, anchor))
    return out


def test_placed_kinematics_matches_the_world_posed_model(robot: RobotModel) -> None:
    placed, world = PlacedKinematics(robot), AnchoredKinematics(robot)
    for q, support, anchor in _samples(robot):
        placed.solve(q, support, anchor)
        world.solve(q, support, anchor)
        assert np.abs(placed.com_m() - world.com_m()).max() < ROUNDING
        for got, want in (
            (placed.trunk_pose(), world.trunk_pose()),
            *((placed.sole_pose(s), world.sole_pose(s)) for s in Side),
        ):
            assert np.abs(got.pos_m - want.pos_m).max() < ROUNDING
            assert np.abs(got.rot - want.rot).max() < ROUNDING
        # The support sole sits on its anchor (the measure would see a misplaced model).
        assert np.abs(placed.sole_pose(support).pos_m - anchor.pos_m).max() < ROUNDING
    assert np.abs(placed.com_m() - AnchoredKinematics(robot).com_m()).max() > 1e-3  # a model left unposed is far off


def test_ik_centre_of_mass_is_the_world_posed_models(robot: RobotModel) -> None:
    ik, world = WholeBodyIK(robot, IKSettings()), AnchoredKinematics(robot)
    for q, support, anchor in _samples(robot):
        ik.reset(q, support, anchor)
        result = ik.solve(_targets_at(ik, support), 0.01)
        world.solve(result.q_rad, support, anchor)
        placed = anchor.pos_m + anchor.rot @ result.com_in_support_m
        assert np.abs(placed - world.com_m()).max() < ROUNDING


def _targets_at(ik: WholeBodyIK, support: Side) -> IKTargets:
    """The present poses, with the pelvis asked to move a few mm (the IK takes a step)."""
    poses = ik.achieved
    swing = "right_foot" if support is Side.LEFT else "left_foot"
    pelvis = poses["pelvis"]
    return IKTargets(
        support=support,
        swing_foot=poses[swing],
        pelvis=Pose(pelvis.pos_m + np.array([0.004, -0.003, -0.002]), pelvis.rot),
        left_hand_m=poses["left_hand"].pos_m,
        right_hand_m=poses["right_hand"].pos_m,
        gaze_dir=poses["head"].rot[:, 0],
    )
