"""The mink baseline solves the same problem: the benchmark compares like with like."""

from __future__ import annotations

import numpy as np
import pytest
from ik_support import DEG, MM, ROBOTS, TICK_S, PoseOracle, perturbed_case, worst_errors
from mink_baseline import MinkWholeBodyIK  # benchmarks/ (on the test path, pyproject.toml); needs the bench extra

from robot_idle.errors import TargetError
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.ik.effector_kinematics import FOOT_OF_SIDE
from robot_idle.pipeline.ik.settings import IKSettings
from robot_idle.pipeline.ik.targets import IKTargets
from robot_idle.robot.model import RobotModel


@pytest.fixture(scope="module", params=ROBOTS)
def robot(request: pytest.FixtureRequest) -> RobotModel:
    return RobotModel.load(request.param)


@pytest.mark.parametrize("seed", range(3))
def test_mink_baseline_recovers_poses_from_a_perturbed_warm_start(robot: RobotModel, seed: int) -> None:
    case = perturbed_case(robot, seed)
    targets = case.targets
    ik = MinkWholeBodyIK(robot, IKSettings())
    ik.reset(case.start_rad, case.support, case.anchor)
    previous = ik.q_rad
    cap = IKSettings().speed_cap_scale * robot.max_speed_rad_s * TICK_S
    for _ in range(10):
        result = ik.solve(targets, TICK_S)
        assert np.all(result.q_rad >= robot.lower_rad) and np.all(result.q_rad <= robot.upper_rad)
        assert np.all(np.abs(result.q_rad - previous) <= cap + 1e-9)
        previous = result.q_rad
    position, angle = worst_errors(result)
    assert position < 1 * MM and angle < 1 * DEG, result.residuals
    # mink holds the support foot with a linearised constraint: close, though not exact.
    foot = result.achieved[FOOT_OF_SIDE[case.support]]
    assert np.linalg.norm(foot.pos_m - case.anchor.pos_m) < 0.1 * MM


def test_mink_baseline_rejects_non_finite_targets(robot: RobotModel) -> None:
    ik = MinkWholeBodyIK(robot, IKSettings())
    oracle = PoseOracle(robot)
    good = oracle.targets(robot.stance_rad, Side.LEFT, ik.support_anchor)
    bad = IKTargets(
        good.support,
        Pose(np.array([np.nan, 0.0, 0.0]), np.eye(3)),
        good.pelvis,
        good.left_hand_m,
        good.right_hand_m,
        good.gaze_dir,
    )
    with pytest.raises(TargetError, match="swing_foot"):
        ik.solve(bad, TICK_S)
