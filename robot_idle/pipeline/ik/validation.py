"""Checks that make a bad IK input a TargetError naming the effector, before any arithmetic."""

from __future__ import annotations

import math

import numpy as np

from robot_idle.compiled import kernel
from robot_idle.errors import TargetError
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.rotations import ROTATION_ORTHONORMAL_TOLERANCE, is_rotation, is_rotation_compiled
from robot_idle.geometry.side import Side
from robot_idle.pipeline.ik.targets import IKTargets


def _shown(array: np.ndarray) -> str:
    return np.array2string(np.asarray(array).ravel(), precision=4, separator=", ", max_line_width=200)


def check_finite(what: str, array: np.ndarray) -> None:
    if not all(map(math.isfinite, np.asarray(array).ravel().tolist())):
        raise TargetError(f"IK target {what} is not finite: {_shown(array)}; the loop holds the last good solution")


def check_rotation(what: str, rot: np.ndarray) -> None:
    if not is_rotation(rot):
        check_finite(what, rot)
        raise TargetError(
            f"IK target {what} is not a rotation matrix (needs R^T R = I within "
            f"{ROTATION_ORTHONORMAL_TOLERANCE:g} and det(R) = +1): {_shown(rot)}"
        )


def check_direction(what: str, direction: np.ndarray) -> None:
    check_finite(what, direction)
    if not any(direction.tolist()):
        raise TargetError(f"IK target {what} is the zero vector; give a direction of any non-zero length")


_IDENTITY = np.eye(3)  # stands in for a hand rotation not asked for


@kernel()
def usable(
    swing_pos: np.ndarray,
    pelvis_pos: np.ndarray,
    left_pos: np.ndarray,
    right_pos: np.ndarray,
    gaze: np.ndarray,
    swing_rot: np.ndarray,
    pelvis_rot: np.ndarray,
    left_rot: np.ndarray,
    right_rot: np.ndarray,
) -> bool:
    """Every position finite, the gaze finite and non-zero, every rotation a rotation."""
    for vector in (swing_pos, pelvis_pos, left_pos, right_pos, gaze):
        for i in range(3):
            if not math.isfinite(vector[i]):
                return False
    if gaze[0] == 0.0 and gaze[1] == 0.0 and gaze[2] == 0.0:
        return False
    return (
        is_rotation_compiled(swing_rot)
        and is_rotation_compiled(pelvis_rot)
        and is_rotation_compiled(left_rot)
        and is_rotation_compiled(right_rot)
    )


def check_targets(targets: IKTargets, foot_names: dict[Side, str]) -> None:
    """Raise TargetError naming the first unusable target; return silently when all are usable."""
    if not isinstance(targets.support, Side):
        raise TargetError(f"IK targets support must be Side.LEFT or Side.RIGHT, got {targets.support!r}")
    # Every tick: all of it in one compiled call; only a target that fails is checked field by
    # field, in the order below, for the message.
    if usable(
        targets.swing_foot.pos_m,
        targets.pelvis.pos_m,
        targets.left_hand_m,
        targets.right_hand_m,
        targets.gaze_dir,
        targets.swing_foot.rot,
        targets.pelvis.rot,
        _IDENTITY if targets.left_hand_rot is None else targets.left_hand_rot,
        _IDENTITY if targets.right_hand_rot is None else targets.right_hand_rot,
    ):
        return
    swing = f"swing_foot ({foot_names[targets.support.other]})"
    check_finite(f"{swing} pos_m", targets.swing_foot.pos_m)
    check_rotation(f"{swing} rot", targets.swing_foot.rot)
    check_finite("pelvis pos_m", targets.pelvis.pos_m)
    check_rotation("pelvis rot", targets.pelvis.rot)
    check_finite("left_hand_m", targets.left_hand_m)
    check_finite("right_hand_m", targets.right_hand_m)
    if targets.left_hand_rot is not None:
        check_rotation("left_hand_rot", targets.left_hand_rot)
    if targets.right_hand_rot is not None:
        check_rotation("right_hand_rot", targets.right_hand_rot)
    check_direction("gaze_dir (head)", targets.gaze_dir)


def check_anchor(pose: Pose | None) -> None:
    if pose is not None:
        check_finite("reset support_foot_pose pos_m", pose.pos_m)
        check_rotation("reset support_foot_pose rot", pose.rot)


def check_dt(dt_s: float) -> float:
    try:
        value = float(dt_s)
    except (TypeError, ValueError):
        value = math.nan
    if not (math.isfinite(value) and value > 0.0):
        raise TargetError(f"IK dt_s must be a positive finite tick length in seconds, got {dt_s!r}")
    return value


def check_joint_vector(what: str, q_rad: np.ndarray, n: int) -> np.ndarray:
    q = np.asarray(q_rad, dtype=float)
    if q.shape != (n,):
        raise TargetError(f"IK {what} must hold {n} joint angles (RobotModel.joint_names order), got shape {q.shape}")
    if not np.all(np.isfinite(q)):
        raise TargetError(f"IK {what} is not finite: {_shown(q)}")
    return q
