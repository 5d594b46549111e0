"""Continuity and stability: small target changes give small solution changes; out of reach the
solution settles on a best approximation and stays there (no chatter, no flips)."""

from __future__ import annotations

import numpy as np
import pytest
from ik_support import MM, ROBOTS, TICK_S, PoseOracle, worst_errors

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.ik.settings import IKSettings
from robot_idle.pipeline.ik.solver import WholeBodyIK
from robot_idle.pipeline.ik.targets import IKTargets
from robot_idle.robot.model import RobotModel


@pytest.fixture(scope="module", params=ROBOTS)
def robot(request: pytest.FixtureRequest) -> RobotModel:
    return RobotModel.load(request.param)


def _shifted(targets: IKTargets, delta_m: float, delta_rad: float) -> IKTargets:
    direction = np.array([0.6, -0.48, 0.64])
    c, s = np.cos(delta_rad), np.sin(delta_rad)
    tilt = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    return IKTargets(
        support=targets.support,
        swing_foot=Pose(targets.swing_foot.pos_m + delta_m * direction, tilt @ targets.swing_foot.rot),
        pelvis=Pose(targets.pelvis.pos_m - delta_m * direction, targets.pelvis.rot @ tilt),
        left_hand_m=targets.left_hand_m + delta_m * direction[[2, 0, 1]],
        right_hand_m=targets.right_hand_m + delta_m * direction[[1, 2, 0]],
        gaze_dir=tilt @ targets.gaze_dir,
    )


def _converged(
    robot: RobotModel, seed: int, min_singular_value: float = 0.003
) -> tuple[WholeBodyIK, PoseOracle, IKTargets]:
    oracle = PoseOracle(robot)
    q_true = oracle.well_conditioned(
        np.random.default_rng(seed),
        Side.LEFT,
        around=robot.stance_rad,
        spread_rad=0.3,
        min_singular_value=min_singular_value,
    )
    targets = oracle.targets(q_true, Side.LEFT, oracle.default_anchor)
    ik = WholeBodyIK(robot, IKSettings())
    ik.reset(q_true, Side.LEFT, oracle.default_anchor)
    return ik, oracle, targets


@pytest.mark.parametrize("seed", range(4))
def test_small_target_change_gives_a_proportionally_small_solution_change(robot: RobotModel, seed: int) -> None:
    """With tolerances tight enough to converge fully, the solution is a smooth function of the
    targets: changes are bounded by the Jacobian's conditioning and grow linearly."""
    ik, oracle, targets = _converged(robot, seed)
    tight = WholeBodyIK(robot, IKSettings(position_tolerance_m=1e-6, orientation_tolerance_rad=1e-5))
    q0 = ik.q_rad.copy()
    changes = []
    for scale in (1.0, 2.0, 4.0):
        tight.reset(q0, Side.LEFT, oracle.default_anchor)
        for _ in range(20):
            result = tight.solve(_shifted(targets, 0.0001 * scale, 0.0005 * scale), TICK_S)
        assert result.all_within_tolerance
        changes.append(result.q_rad - q0)
    # A 0.1 mm / 0.03 degree shift of every target (task-space size under 0.5 mm) moves the
    # joints by at most 0.5 mm over the smallest singular value of the task Jacobian.
    assert np.linalg.norm(changes[0]) < 0.0005 / oracle.smallest_singular_value(q0, Side.LEFT)
    # A redundant robot (the tall one has a torso yaw) also drifts slowly along its null space
    # toward the stance, which is not linear in the target change: allow for it.
    slack = 0.1 if robot.n_joints <= 20 else 0.25
    for scale, change in ((2.0, changes[1]), (4.0, changes[2])):
        assert np.linalg.norm(change - scale * changes[0]) < slack * np.linalg.norm(change)


def test_changes_below_tolerance_are_refined_at_most_once(robot: RobotModel) -> None:
    ik, _oracle, targets = _converged(robot, 9)
    q0 = ik.q_rad.copy()
    tolerance = ik.settings.position_tolerance_m
    # Far below the tolerance: nothing to do.
    result = ik.solve(_shifted(targets, 0.02 * tolerance, 0.0), TICK_S)
    assert result.iterations == 0
    assert np.array_equal(result.q_rad, q0)
    # Below the tolerance but not negligible: one refining step, no more.
    result = ik.solve(_shifted(targets, 0.5 * tolerance, 0.0), TICK_S)
    assert result.iterations == 1
    assert result.all_within_tolerance


def test_slowly_moving_targets_give_a_smooth_joint_trajectory(robot: RobotModel) -> None:
    # Well inside the workspace (no limb close to straight), so the whole path stays reachable.
    ik, _oracle, targets = _converged(robot, 11, min_singular_value=0.008)
    previous = ik.q_rad.copy()
    steps = []
    for k in range(300):
        # Starting at rest, at most 0.05 mm and 0.01 degree of target motion per 10 ms tick,
        # all of it reachable: tracked within a third of a millimetre every tick.
        blend = 0.5 * (1.0 - np.cos(0.02 * k))
        result = ik.solve(_shifted(targets, 0.005 * blend, 0.02 * blend), TICK_S)
        assert worst_errors(result)[0] < 0.3 * MM
        steps.append(result.q_rad - previous)
        previous = result.q_rad
    steps = np.array(steps)
    speed_cap = ik.settings.speed_cap_scale * robot.max_speed_rad_s * TICK_S
    assert np.all(np.abs(steps).max(axis=0) < 0.5 * speed_cap)  # it tracks without running into the cap
    # Joint accelerations stay small next to the joint speeds: no chatter. (The solver's
    # tolerance allows a dead band: a correction may start a fraction of an encoder step late.)
    encoder_step = float(np.max(robot.encoder_step_rad))
    assert np.abs(np.diff(steps, axis=0)).max() < 0.2 * np.abs(steps).max() + 0.5 * encoder_step


@pytest.mark.parametrize("far_m", [0.3, 5.0, 1e6])
def test_out_of_reach_targets_settle_and_stay(robot: RobotModel, far_m: float) -> None:
    ik, _oracle, targets = _converged(robot, 5)
    away = np.array([0.3, 0.8, 0.5]) / np.linalg.norm([0.3, 0.8, 0.5])
    unreachable = IKTargets(
        support=targets.support,
        swing_foot=Pose(targets.swing_foot.pos_m + far_m * away, targets.swing_foot.rot),
        pelvis=targets.pelvis,
        left_hand_m=targets.left_hand_m + far_m * away,
        right_hand_m=targets.right_hand_m - far_m * away,
        gaze_dir=-targets.gaze_dir,  # straight behind the head
    )
    history = [ik.solve(unreachable, TICK_S) for _ in range(400)]
    if far_m >= 1.0:  # far beyond the arms' length: known at once
        assert not history[0].residuals["left_hand"].reachable
        assert not history[0].residuals["right_hand"].reachable
        assert not history[0].residuals["right_foot"].reachable
    tail = np.diff(np.array([r.q_rad for r in history[-100:]]), axis=0)
    # Settled on its best approximation or creeping toward it, slowly and in one direction:
    # no chatter (a chattering joint alternates at the speed cap, about 0.05 rad per tick).
    assert np.abs(tail).max() < 2e-3
    assert np.abs(np.diff(tail, axis=0)).max() < 1e-4
    last = history[-1]
    for name in ("left_hand", "right_hand"):
        assert not last.residuals[name].reachable
        assert not last.residuals[name].within_tolerance
    assert not last.residuals["head"].reachable
    assert last.joints_at_limit  # the best approximation leans on some limits
    # A slightly different unreachable target: a slightly different best approximation.
    nudged = IKTargets(
        unreachable.support,
        unreachable.swing_foot,
        unreachable.pelvis,
        unreachable.left_hand_m + 0.001,
        unreachable.right_hand_m,
        unreachable.gaze_dir,
    )
    for _ in range(50):
        moved = ik.solve(nudged, TICK_S)
    assert np.max(np.abs(moved.q_rad - last.q_rad)) < 0.05


def test_pelvis_keeps_priority_over_unreachable_hands(robot: RobotModel) -> None:
    ik, _oracle, targets = _converged(robot, 2)
    hands_away = IKTargets(
        targets.support,
        targets.swing_foot,
        targets.pelvis,
        targets.left_hand_m + np.array([0.5, 0.5, 0.0]),
        targets.right_hand_m + np.array([0.5, -0.5, 0.0]),
        targets.gaze_dir,
    )
    for _ in range(300):
        result = ik.solve(hands_away, TICK_S)
    assert result.residuals["left_hand"].position_error_m > 0.2
    # Hands weigh far less than the pelvis and the swing foot: those stay within a millimetre.
    assert result.residuals["pelvis"].position_error_m < 1e-3
    assert result.residuals["pelvis"].angle_error_rad < np.radians(1)
    swing = "right_foot"
    assert result.residuals[swing].position_error_m < 1e-3


def test_targets_beyond_the_limbs_length_are_known_unreachable_at_once(robot: RobotModel) -> None:
    ik, _oracle, targets = _converged(robot, 3)
    up = np.array([0.0, 0.0, 1.0])
    right = np.array([0.0, -1.0, 0.0])  # the swing foot is the right one: out to its side
    far = IKTargets(
        targets.support,
        Pose(targets.swing_foot.pos_m + 0.6 * right, targets.swing_foot.rot),
        Pose(targets.pelvis.pos_m + 0.6 * up, targets.pelvis.rot),
        targets.left_hand_m + 0.6 * up,
        targets.right_hand_m - 0.6 * up,
        targets.gaze_dir,
    )
    result = ik.solve(far, TICK_S)
    for name in ("right_foot", "pelvis", "left_hand", "right_hand"):
        assert not result.residuals[name].reachable, name
    # A target a few centimetres off, well inside the limbs' reach, is still being worked on.
    near = IKTargets(
        targets.support,
        targets.swing_foot,
        targets.pelvis,
        targets.left_hand_m + np.array([0.0, 0.0, 0.02]),
        targets.right_hand_m,
        targets.gaze_dir,
    )
    ik2, _, _ = _converged(robot, 3)
    assert ik2.solve(near, TICK_S).residuals["left_hand"].reachable
