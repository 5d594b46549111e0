"""The IK's effector Jacobians against finite differences of forward kinematics, every effector.

``TrunkKinematics.relative_jacobians(support)`` claims, per effector and joint, the motion of
the effector relative to the support foot, in the trunk frame: linear v_e - v_s(p_e) and
angular w_e - w_s. From forward kinematics alone (``update``), that is

    linear  = R_s d/dq [R_s^T (p_e - p_s)]        (the effector's position seen from the foot)
    angular = R_s log(R_rel(q + h) R_rel(q - h)^T) / 2h,   R_rel = R_s^T R_e

with R_s, p_s the support foot's frame (fixed on the foot's body), all in the trunk frame.
"""

from __future__ import annotations

import numpy as np
import pytest
from ik_support import ROBOTS

from robot_idle.geometry.rotations import rotation_log
from robot_idle.geometry.side import Side
from robot_idle.pipeline.ik.effector_kinematics import EFFECTOR_NAMES, FOOT_OF_SIDE, TrunkKinematics
from robot_idle.pipeline.ik.settings import IKSettings
from robot_idle.pipeline.ik.tasks import TaskLayout
from robot_idle.robot.model import RobotModel

STEP_RAD = 1e-6
# Central differences: truncation ~h^2, rounding ~1e-16/h; both far below this.
TOLERANCE = 1e-7


def _relative(kin: TrunkKinematics, q: np.ndarray, support: Side) -> tuple[np.ndarray, np.ndarray]:
    """Each effector's position and rotation in the support foot's frame, by forward kinematics."""
    frames = kin.update(q)
    row = EFFECTOR_NAMES.index(FOOT_OF_SIDE[support])
    rot_s, pos_s = frames.rot[row], frames.pos_m[row]
    positions = (frames.pos_m - pos_s) @ rot_s  # R_s^T (p_e - p_s), one row per effector
    rotations = np.einsum("ji,ejk->eik", rot_s, frames.rot)  # R_s^T R_e
    return positions.copy(), rotations.copy()


def _numeric_jacobians(kin: TrunkKinematics, q: np.ndarray, support: Side) -> np.ndarray:
    """(6, 6, n) [linear; angular] in the trunk frame, from central differences of forward kinematics."""
    frames = kin.update(q)
    rot_s = frames.rot[EFFECTOR_NAMES.index(FOOT_OF_SIDE[support])].copy()
    jac = np.zeros((len(EFFECTOR_NAMES), 6, q.size))
    for j in range(q.size):
        step = np.zeros_like(q)
        step[j] = STEP_RAD
        pos_plus, rot_plus = _relative(kin, q + step, support)
        pos_minus, rot_minus = _relative(kin, q - step, support)
        for e in range(len(EFFECTOR_NAMES)):
            jac[e, :3, j] = rot_s @ (pos_plus[e] - pos_minus[e]) / (2 * STEP_RAD)
            turn = rotation_log(rot_plus[e] @ rot_minus[e].T)  # in the support foot's frame
            jac[e, 3:, j] = rot_s @ turn / (2 * STEP_RAD)
    return jac


def _configurations(robot: RobotModel, count: int) -> list[np.ndarray]:
    """The stance and random configurations well inside the joint limits (not on them: FK is smooth there too,
    but the step must not leave the range the model was built for)."""
    rng = np.random.default_rng(7)
    lower, upper = np.asarray(robot.lower_rad), np.asarray(robot.upper_rad)
    margin = 0.1 * (upper - lower)
    random = [rng.uniform(lower + margin, upper - margin) for _ in range(count)]
    return [np.asarray(robot.stance_rad, dtype=float), *random]


@pytest.fixture(scope="module", params=ROBOTS)
def robot(request: pytest.FixtureRequest) -> RobotModel:
    return RobotModel.load(request.param)


@pytest.mark.parametrize("support", list(Side))
def test_every_effector_jacobian_matches_finite_differences(robot: RobotModel, support: Side) -> None:
    kin = TrunkKinematics(robot)
    for q in _configurations(robot, 4):
        kin.update(q)
        analytic = kin.relative_jacobians(support).copy()
        numeric = _numeric_jacobians(kin, q, support)
        for e, name in enumerate(EFFECTOR_NAMES):
            for part, rows in (("position", slice(0, 3)), ("orientation", slice(3, 6))):
                error = np.abs(analytic[e, rows] - numeric[e, rows]).max()
                assert error < TOLERANCE, f"{robot.name} support {support.name}: {name} {part} off by {error:.2e}"
        # The support foot does not move relative to itself; every other effector moves with some joint.
        support_row = EFFECTOR_NAMES.index(FOOT_OF_SIDE[support])
        assert np.all(analytic[support_row] == 0.0)
        others = [e for e in range(len(EFFECTOR_NAMES)) if e != support_row]
        assert np.all(np.abs(analytic[others]).max(axis=(1, 2)) > 1e-3)


def test_the_comparison_sees_a_wrong_jacobian(robot: RobotModel) -> None:
    # The measure can fail: the other foot's Jacobians (a plausible mix-up) are far off.
    kin = TrunkKinematics(robot)
    q = _configurations(robot, 1)[1]
    kin.update(q)
    wrong = kin.relative_jacobians(Side.RIGHT).copy()
    numeric = _numeric_jacobians(kin, q, Side.LEFT)
    assert np.abs(wrong - numeric).max() > 1e-2


@pytest.mark.parametrize("support", list(Side))
@pytest.mark.parametrize("hand_rotations", [False, True])
def test_task_jacobian_is_the_full_jacobians_rows(robot: RobotModel, support: Side, hand_rotations: bool) -> None:
    # The solver asks only for its tasks' rows (computing only those); they must be exactly those
    # rows of the full relative Jacobians, whatever was computed for another layout before.
    kin = TrunkKinematics(robot)
    other = TaskLayout.build(support.other, True, True, IKSettings(), robot.present_effectors)
    layout = TaskLayout.build(support, hand_rotations, hand_rotations, IKSettings(), robot.present_effectors)
    for q in _configurations(robot, 3):
        kin.update(q)
        kin.task_jacobian(support.other, other.jacobian_rows)
        rows = kin.task_jacobian(support, layout.jacobian_rows)
        full = kin.relative_jacobians(support).reshape(-1, q.size)[layout.jacobian_rows]
        np.testing.assert_array_equal(rows, full)
        assert np.abs(rows).max() > 1e-3  # the comparison is not of zeros
