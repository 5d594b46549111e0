"""Round trip: configuration -> forward kinematics -> targets -> IK from another start recovers the poses."""

from __future__ import annotations

import numpy as np
import pytest
from ik_support import DEG, MM, ROBOTS, TICK_S, PoseOracle, perturbed_case, worst_errors

from robot_idle.geometry.side import Side
from robot_idle.pipeline.ik.effector_kinematics import FOOT_OF_SIDE
from robot_idle.pipeline.ik.settings import IKSettings
from robot_idle.pipeline.ik.solver import WholeBodyIK
from robot_idle.robot.model import RobotModel


@pytest.fixture(scope="module", params=ROBOTS)
def robot(request: pytest.FixtureRequest) -> RobotModel:
    return RobotModel.load(request.param)


@pytest.mark.parametrize("seed", range(12))
def test_recovers_poses_from_a_perturbed_warm_start(robot: RobotModel, seed: int) -> None:
    """Anywhere in the joint ranges: from a start 0.15 rad off per joint, a few ticks suffice
    (the servo speed cap, not the solver, sets how many)."""
    case = perturbed_case(robot, seed)
    targets = case.targets
    ik = WholeBodyIK(robot, IKSettings())
    ik.reset(case.start_rad, case.support, case.anchor)
    for _ in range(10):
        result = ik.solve(targets, TICK_S)
    position, angle = worst_errors(result)
    assert position < 1 * MM and angle < 1 * DEG, result.residuals
    assert all(r.within_tolerance and r.reachable and not r.saturated for r in result.residuals.values())


@pytest.mark.parametrize("seed", range(6))
def test_follows_a_smooth_move_from_the_stance(robot: RobotModel, seed: int) -> None:
    """As in the loop: targets move from the stance to a configuration 0.5 rad away per joint
    over one second; every tick warm-starts from the last; the end poses are recovered."""
    rng = np.random.default_rng(100 + seed)
    support = Side.LEFT if seed % 2 == 0 else Side.RIGHT
    oracle = PoseOracle(robot)
    q_true = oracle.well_conditioned(rng, support, around=robot.stance_rad, spread_rad=0.5)
    ik = WholeBodyIK(robot, IKSettings())
    ik.reset(robot.stance_rad, support, oracle.default_anchor)
    ticks = 100
    for k in range(ticks + 10):
        a = min(1.0, k / ticks)
        blend = a * a * (3.0 - 2.0 * a)
        q_target = robot.stance_rad + blend * (q_true - robot.stance_rad)
        result = ik.solve(oracle.targets(q_target, support, oracle.default_anchor), TICK_S)
    position, angle = worst_errors(result)
    assert position < 1 * MM and angle < 1 * DEG, result.residuals
    # The support foot never left its anchor.
    anchor = oracle.default_anchor
    assert np.linalg.norm(result.achieved[FOOT_OF_SIDE[support]].pos_m - anchor.pos_m) < 1e-9


def test_reachable_targets_end_within_the_solver_tolerance(robot: RobotModel) -> None:
    settings = IKSettings()
    oracle = PoseOracle(robot)
    q_true = oracle.well_conditioned(np.random.default_rng(7), Side.LEFT, around=robot.stance_rad, spread_rad=0.1)
    ik = WholeBodyIK(robot, settings)
    ik.reset(robot.stance_rad, Side.LEFT, oracle.default_anchor)
    targets = oracle.targets(q_true, Side.LEFT, oracle.default_anchor)
    for _ in range(15):
        result = ik.solve(targets, TICK_S)
    assert result.all_within_tolerance
    position, angle = worst_errors(result)
    assert position <= settings.position_tolerance_m and angle <= settings.orientation_tolerance_rad
    # Converged: the next tick needs no iteration at all and changes nothing.
    again = ik.solve(targets, TICK_S)
    assert again.iterations == 0
    assert np.array_equal(again.q_rad, result.q_rad)
