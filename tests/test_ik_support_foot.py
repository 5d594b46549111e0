"""The support foot is the base: it stays on its anchor, across many ticks and across support changes."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from ik_support import ROBOTS, TICK_S, PoseOracle

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.rotations import rotation_angle_rad
from robot_idle.geometry.side import Side
from robot_idle.pipeline.ik.effector_kinematics import EFFECTOR_NAMES, FOOT_OF_SIDE
from robot_idle.pipeline.ik.settings import IKSettings
from robot_idle.pipeline.ik.solver import WholeBodyIK
from robot_idle.pipeline.ik.targets import IKTargets
from robot_idle.robot.model import RobotModel


@pytest.fixture(scope="module", params=ROBOTS)
def robot(request: pytest.FixtureRequest) -> RobotModel:
    return RobotModel.load(request.param)


def _moving_targets(base: IKTargets, k: int, reach_m: float) -> IKTargets:
    """Gesture-like motion around ``base``; ``reach_m`` scales it (large values leave the workspace)."""
    t = k * TICK_S
    wobble = np.array([np.sin(1.3 * t), np.sin(0.7 * t + 1.0), np.sin(1.9 * t + 2.0)])
    turn = 0.2 * np.sin(0.9 * t)
    c, s = np.cos(turn), np.sin(turn)
    yaw = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return IKTargets(
        support=base.support,
        swing_foot=Pose(base.swing_foot.pos_m + 0.3 * reach_m * wobble, yaw @ base.swing_foot.rot),
        pelvis=Pose(base.pelvis.pos_m + 0.2 * reach_m * wobble[[1, 2, 0]], base.pelvis.rot),
        left_hand_m=base.left_hand_m + reach_m * wobble,
        right_hand_m=base.right_hand_m - reach_m * wobble[[2, 0, 1]],
        gaze_dir=yaw @ base.gaze_dir + np.array([0.0, 0.0, 0.5 * np.sin(2.3 * t)]),
    )


@pytest.mark.parametrize("reach_m", [0.02, 0.5])
def test_support_foot_drift_under_a_tenth_of_a_millimetre_over_1000_solves(robot: RobotModel, reach_m: float) -> None:
    oracle = PoseOracle(robot)
    ik = WholeBodyIK(robot, IKSettings())
    anchor = Pose(np.array([0.1, -0.05, 0.0]), np.eye(3))
    ik.reset(robot.stance_rad, Side.RIGHT, anchor)
    base = oracle.targets(robot.stance_rad, Side.RIGHT, anchor)
    worst_m, worst_rad = 0.0, 0.0
    for k in range(1000):
        result = ik.solve(_moving_targets(base, k, reach_m), TICK_S)
        foot = result.achieved["right_foot"]
        worst_m = max(worst_m, float(np.linalg.norm(foot.pos_m - anchor.pos_m)))
        worst_rad = max(worst_rad, rotation_angle_rad(foot.rot, anchor.rot))
        assert result.residuals["right_foot"].within_tolerance
    assert worst_m < 1e-4
    assert worst_rad < 1e-6


def test_new_support_foot_stays_where_the_last_solution_put_it(robot: RobotModel) -> None:
    oracle = PoseOracle(robot)
    ik = WholeBodyIK(robot, IKSettings())
    ik.reset(robot.stance_rad, Side.LEFT, oracle.default_anchor)
    left_anchor = oracle.default_anchor
    base = oracle.targets(robot.stance_rad, Side.LEFT, left_anchor)
    # Step: move the right (swing) foot 3 cm forward, then put the weight on it.
    stepped = Pose(base.swing_foot.pos_m + np.array([0.03, 0.0, 0.0]), base.swing_foot.rot)
    for _ in range(20):
        result = ik.solve(
            IKTargets(Side.LEFT, stepped, base.pelvis, base.left_hand_m, base.right_hand_m, base.gaze_dir), TICK_S
        )
    right_where = result.achieved["right_foot"]
    assert np.linalg.norm(right_where.pos_m - stepped.pos_m) < 1e-3
    left_where = result.achieved["left_foot"]
    for k in range(200):
        # Now the right foot carries the weight and the left one swings up 2 cm.
        lifted = Pose(left_where.pos_m + np.array([0.0, 0.0, 0.02 * min(1.0, k / 50)]), left_where.rot)
        result = ik.solve(
            IKTargets(Side.RIGHT, lifted, base.pelvis, base.left_hand_m, base.right_hand_m, base.gaze_dir), TICK_S
        )
        assert result.support is Side.RIGHT
        assert np.linalg.norm(result.achieved["right_foot"].pos_m - right_where.pos_m) < 1e-9
    assert ik.support_anchor.pos_m == pytest.approx(right_where.pos_m, abs=1e-12)
    assert result.achieved["left_foot"].pos_m[2] == pytest.approx(left_where.pos_m[2] + 0.02, abs=1e-3)


def test_achieved_poses_match_mujoco_forward_kinematics(robot: RobotModel) -> None:
    """The achieved poses are those of a rigid robot at q_rad with the trunk placed in the world."""
    oracle = PoseOracle(robot)
    ik = WholeBodyIK(robot, IKSettings())
    anchor = Pose(np.array([0.2, 0.1, 0.03]), np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]))
    ik.reset(robot.stance_rad, Side.LEFT, anchor)
    q_true = oracle.well_conditioned(np.random.default_rng(3), Side.LEFT, around=robot.stance_rad, spread_rad=0.3)
    targets = oracle.targets(q_true, Side.LEFT, anchor)
    for _ in range(30):
        result = ik.solve(targets, TICK_S)
    # Place MuJoCo's floating base from the achieved pelvis site and run its own FK.
    model = robot.model
    data = mujoco.MjData(model)
    pelvis = robot.effector_frames["pelvis"]
    assert int(pelvis.kind) == int(mujoco.mjtObj.mjOBJ_SITE)
    site_rot = np.empty(9)
    mujoco.mju_quat2Mat(site_rot, model.site_quat[pelvis.id])
    trunk_rot = result.achieved["pelvis"].rot @ site_rot.reshape(3, 3).T
    trunk_pos = result.achieved["pelvis"].pos_m - trunk_rot @ model.site_pos[pelvis.id]
    free = robot.free_qpos_adr
    data.qpos[free : free + 3] = trunk_pos
    mujoco.mju_mat2Quat(data.qpos[free + 3 : free + 7], trunk_rot.reshape(9))
    data.qpos[robot.qpos_adr] = result.q_rad
    mujoco.mj_kinematics(model, data)
    for name in EFFECTOR_NAMES:
        pos, rot = robot.effector_frames[name].pose(data)
        assert np.allclose(pos, result.achieved[name].pos_m, atol=1e-12), name
        assert np.allclose(rot, result.achieved[name].rot, atol=1e-12), name
    assert np.allclose(result.achieved[FOOT_OF_SIDE[Side.LEFT]].pos_m, anchor.pos_m, atol=1e-12)


def test_reset_without_a_pose_uses_the_mjcf_trunk_pose(robot: RobotModel) -> None:
    ik = WholeBodyIK(robot, IKSettings())
    ik.reset(robot.stance_rad, Side.RIGHT)
    data = mujoco.MjData(robot.model)
    data.qpos[robot.qpos_adr] = robot.stance_rad
    mujoco.mj_kinematics(robot.model, data)
    pos, _ = robot.effector_frames["right_foot"].pose(data)
    assert np.allclose(ik.support_anchor.pos_m, pos, atol=1e-12)
