"""The IK's compiled kernels (pipeline/ik/kernels.py) against references on random poses.

- ``rotation_vector`` against MuJoCo's mju_mat2Quat + mju_quat2Vel (``rotation_log``): the same
  operations, so the same bits, on random rotations and the special cases (identity, half turns).
- ``task_errors`` against the errors written out with numpy matrix products and rotation_log.
- ``gauss_newton`` against the model assembled with numpy from ``task_jacobian``'s rows.
(The forward kinematics and Jacobians themselves: tests/test_tree_kinematics.py.)
Both on random configurations and random targets, each robot, each support side, with and
without hand rotations; to round-off (the sums run in another order than BLAS's).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from ik_support import ROBOTS

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.rotations import direction_error, rotation_log
from robot_idle.geometry.side import Side
from robot_idle.pipeline.ik.effector_kinematics import EFFECTOR_NAMES, FOOT_OF_SIDE, TrunkKinematics
from robot_idle.pipeline.ik.kernels import gauss_newton, rotation_vector, task_errors
from robot_idle.pipeline.ik.settings import IKSettings
from robot_idle.pipeline.ik.targets import IKTargets
from robot_idle.pipeline.ik.tasks import HEAD_ROW, TaskLayout, TickTargets
from robot_idle.robot.model import RobotModel

ROUND_OFF = 1e-12


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def _half_turn(axis: np.ndarray) -> np.ndarray:
    axis = axis / np.linalg.norm(axis)
    return 2.0 * np.outer(axis, axis) - np.eye(3)


def test_rotation_vector_is_mujocos_bit_for_bit() -> None:
    rng = np.random.default_rng(0)
    rotations = [_random_rotation(rng) for _ in range(2000)]
    rotations += [np.eye(3), _half_turn(np.array([1.0, 0, 0])), _half_turn(np.array([0, 1.0, 0]))]
    rotations += [_half_turn(np.array([0, 0, 1.0])), _half_turn(rng.normal(size=3))]
    # Near the identity (an IK that has converged) and near a half turn.
    for scale in (1e-3, 1e-9, 1e-15):
        axis = rng.normal(size=3) * scale
        rotations.append(_exp(axis))
        rotations.append(_exp(axis / np.linalg.norm(axis) * (math.pi - scale)))
    out = np.empty(3)
    for rot in rotations:
        angle = rotation_vector(rot, out)
        expected = rotation_log(rot)
        assert out.tolist() == expected.tolist()
        x, y, z = expected.tolist()
        assert angle == math.sqrt(x * x + y * y + z * z)


def _exp(vector: np.ndarray) -> np.ndarray:
    angle = float(np.linalg.norm(vector))
    if angle == 0.0:
        return np.eye(3)
    k = vector / angle
    cross = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * cross + (1 - math.cos(angle)) * cross @ cross


def test_direction_error_turns_current_onto_target() -> None:
    rng = np.random.default_rng(1)
    out = np.empty(3)
    for _ in range(200):
        current, target = (v / np.linalg.norm(v) for v in rng.normal(size=(2, 3)))
        angle = direction_error(current, target, np.array([0.0, 0.0, 1.0]), out)
        assert math.isclose(angle, math.acos(float(np.clip(current @ target, -1, 1))), abs_tol=1e-9)
        assert np.allclose(_exp(out) @ current, target, atol=1e-12)
    # Opposite: about the fallback made perpendicular, or the axis most across the line of sight.
    current = np.array([1.0, 0.0, 0.0])
    assert direction_error(current, -current, np.array([0.0, 0.0, 1.0]), out) == math.pi
    assert out.tolist() == [0.0, 0.0, math.pi]
    assert direction_error(current, -current, current, out) == math.pi
    assert np.allclose(_exp(out) @ current, -current) and abs(float(out @ current)) < 1e-15


def _case(robot: RobotModel, rng: np.random.Generator, support: Side, hand_rotations: bool):
    lower, upper = np.asarray(robot.lower_rad), np.asarray(robot.upper_rad)
    q = lower + (upper - lower) * rng.uniform(0.1, 0.9, size=robot.n_joints)
    kin = TrunkKinematics(robot)
    settings = IKSettings()
    layout = TaskLayout.build(support, hand_rotations, hand_rotations, settings, robot.present_effectors)
    anchor = Pose(rng.normal(size=3) * 0.1, _random_rotation(rng))

    def pose() -> Pose:
        return Pose(anchor.pos_m + rng.normal(size=3) * 0.2, _random_rotation(rng))

    targets = IKTargets(
        support=support,
        swing_foot=pose(),
        pelvis=pose(),
        left_hand_m=rng.normal(size=3),
        right_hand_m=rng.normal(size=3),
        gaze_dir=rng.normal(size=3),
        left_hand_rot=_random_rotation(rng) if hand_rotations else None,
        right_hand_rot=_random_rotation(rng) if hand_rotations else None,
    )
    frames = kin.update(q)
    tick = TickTargets(targets, anchor, layout)
    return q, kin, settings, layout, frames, tick


@pytest.mark.parametrize("robot_name", ROBOTS)
@pytest.mark.parametrize("support", list(Side))
@pytest.mark.parametrize("hand_rotations", [False, True])
def test_kernels_equal_the_numpy_reference(robot_name: str, support: Side, hand_rotations: bool) -> None:
    robot = RobotModel.load(robot_name)
    rng = np.random.default_rng(7)
    support_row = EFFECTOR_NAMES.index(FOOT_OF_SIDE[support])
    n = robot.n_joints
    for _ in range(20):
        q, kin, settings, layout, frames, tick = _case(robot, rng, support, hand_rotations)
        n_pos, n_rot = len(layout.pos_rows), len(layout.rot_rows)
        errors_rows, norms = np.empty((n_pos + n_rot + 1, 3)), np.empty(n_pos + n_rot + 1)
        task_errors(
            frames.rot,
            frames.pos_m,
            tick.points_and_directions,
            tick.rotations,
            support_row,
            layout.pos_rows,
            layout.rot_rows,
            HEAD_ROW,
            layout.gaze,
            errors_rows,
            norms,
        )
        position_norm, rotation_norm, gaze_norm = norms[:n_pos], norms[n_pos:-1], float(norms[-1])

        # Task errors, written out with numpy.
        rot_ts = frames.rot[support_row]
        in_trunk = rot_ts @ tick.points_and_directions
        position = in_trunk[:, :n_pos].T + (frames.pos_m[support_row] - frames.pos_m[layout.pos_rows])
        rotation = np.array(
            [rotation_log(rot_ts @ t @ frames.rot[r].T) for t, r in zip(tick.rotations, layout.rot_rows)]
        )
        gaze = np.empty(3)
        gaze_angle = direction_error(
            frames.rot[HEAD_ROW, :, 0].copy(), in_trunk[:, n_pos], in_trunk[:, n_pos + 1], gaze
        )
        assert np.abs(errors_rows[:n_pos] - position).max() < ROUND_OFF
        assert np.abs(errors_rows[n_pos:-1] - rotation).max() < ROUND_OFF
        assert np.abs(errors_rows[-1] - gaze).max() < ROUND_OFF and abs(gaze_norm - gaze_angle) < ROUND_OFF
        assert np.allclose(position_norm, np.linalg.norm(position, axis=1), rtol=0, atol=ROUND_OFF)
        assert np.allclose(rotation_norm, np.linalg.norm(rotation, axis=1), rtol=0, atol=ROUND_OFF)

        # The Gauss-Newton model, assembled with numpy from the task Jacobian's rows.
        rows = kin.task_jacobian(support, layout.jacobian_rows)
        los = frames.rot[HEAD_ROW, :, 0].copy()
        rows[-3:] -= np.outer(los, los @ rows[-3:])
        weighted = rows * layout.row_weights[:, None]
        max_p, max_o = settings.max_position_error_per_iteration_m, settings.max_orientation_error_per_iteration_rad
        scale_p = np.minimum(1.0, max_p / np.maximum(position_norm, 1e-300))
        scale_o = np.minimum(1.0, max_o / np.maximum(rotation_norm, 1e-300))
        clamped = np.concatenate(
            (
                (errors_rows[:n_pos] * scale_p[:, None]).ravel(),
                (errors_rows[n_pos:-1] * scale_o[:, None]).ravel(),
                errors_rows[-1] * min(1.0, max_o / max(gaze_norm, 1e-300)),
            )
        )
        curvature = rng.uniform(0, 1, size=n)
        stance = np.asarray(robot.stance_rad)
        hessian, gradient, diagonal = np.empty((n, n)), np.empty(n), np.empty(n)
        kin.update(q)  # the Jacobians below are taken at q
        jac = kin.task_jacobian(support, layout.jacobian_rows)
        gauss_newton(
            jac,
            layout.row_weights,
            los,
            layout.gaze,
            errors_rows,
            norms,
            n_pos,
            n_rot,
            max_p,
            max_o,
            curvature,
            0.01,
            0.3,
            q,
            stance,
            hessian,
            gradient,
            diagonal,
        )
        expected_h = weighted.T @ weighted
        scale = max(1.0, float(np.abs(expected_h).max()))
        assert np.abs(diagonal - np.diag(expected_h)).max() < ROUND_OFF * scale
        assert np.abs(hessian - (expected_h + np.diag(0.01 + curvature))).max() < ROUND_OFF * scale
        expected_g = 0.3 * (q - stance) - (clamped * layout.row_weights) @ weighted
        assert np.abs(gradient - expected_g).max() < ROUND_OFF * max(1.0, float(np.abs(expected_g).max()))
