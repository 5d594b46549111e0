"""How the servos reach the joints: the servo matrix, read from the MJCF's actuators.

The stack (IK, safety filter, gestures) works on the kinematic joints; the actuators are
commanded in servo radians, ``servo = M @ q``. A servo on its joint is a diagonal entry
(its ``gear``: servo turns per joint turn, 1 for a direct drive); a servo on a fixed tendon
over several joints (two servos driving a differential pair: a waist, a wrist) is a row with
the tendon's coefficients times its gear. Each listed joint names one actuator, so M is
square; it must be invertible for the joints to be commanded at all.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np


@dataclass(frozen=True)
class TendonDrive:
    """An actuator on a fixed tendon: the joints it moves and how much per joint radian."""

    joints: tuple[int, ...]  # MuJoCo joint ids
    coefficients: tuple[float, ...]  # servo radians per joint radian, the gear included


def tendon_drive(model: mujoco.MjModel, aid: int) -> TendonDrive | None:
    """The joints a fixed-tendon actuator moves (None if it is not one)."""
    if int(model.actuator_trntype[aid]) != int(mujoco.mjtTrn.mjTRN_TENDON):
        return None
    tendon = int(model.actuator_trnid[aid, 0])
    start, count = int(model.tendon_adr[tendon]), int(model.tendon_num[tendon])
    joints, coefficients = [], []
    gear = float(model.actuator_gear[aid, 0])
    for w in range(start, start + count):
        if int(model.wrap_type[w]) != int(mujoco.mjtWrap.mjWRAP_JOINT):
            return None  # a spatial tendon: no fixed ratio
        joints.append(int(model.wrap_objid[w]))
        coefficients.append(gear * float(model.wrap_prm[w]))
    return TendonDrive(tuple(joints), tuple(coefficients))


def servo_matrix(model: mujoco.MjModel, joint_ids: np.ndarray, actuator_ids: np.ndarray) -> np.ndarray:
    """(n, n): servo radians of each listed joint's actuator per radian of each listed joint.

    Joints outside the list that a tendon moves are ignored here (validate.py refuses them)."""
    n = len(joint_ids)
    column = {int(j): i for i, j in enumerate(joint_ids)}
    matrix = np.zeros((n, n))
    for row, aid in enumerate(actuator_ids):
        drive = tendon_drive(model, int(aid))
        if drive is None:
            matrix[row, row] = float(model.actuator_gear[int(aid), 0])
            continue
        for j, c in zip(drive.joints, drive.coefficients):
            if j in column:
                matrix[row, column[j]] = c
    return matrix


def joint_speed_caps(matrix: np.ndarray, servo_speed_rad_s: np.ndarray) -> np.ndarray:
    """Per joint, a speed every combination of joint speeds up to it keeps each servo within
    its own speed: servo i moves sum_j |M_ij| * cap_j, so each joint takes the tightest share."""
    caps = np.full(matrix.shape[1], math.inf)
    for i in range(matrix.shape[0]):
        row = np.abs(matrix[i])
        total = float(row.sum())
        if total > 0:
            caps[row > 0] = np.minimum(caps[row > 0], servo_speed_rad_s[i] / total)
    return caps


def joint_steps(matrix: np.ndarray, servo_step_rad: np.ndarray) -> np.ndarray:
    """Per joint, the joint angle one encoder step of its own servo stands for."""
    diagonal_or_largest = np.array(
        [abs(matrix[j, j]) if matrix[j, j] != 0 else float(np.abs(matrix[:, j]).max()) for j in range(matrix.shape[1])]
    )
    return servo_step_rad / np.maximum(diagonal_or_largest, 1e-12)


def servo_range_of_box(matrix: np.ndarray, rows: list[int], lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """(len(rows), 2): the least and most each servo in ``rows`` is commanded over the joint box."""
    out = np.zeros((len(rows), 2))
    for k, i in enumerate(rows):
        row = matrix[i]
        out[k, 0] = float(np.sum(np.minimum(row * lower, row * upper)))
        out[k, 1] = float(np.sum(np.maximum(row * lower, row * upper)))
    return out
