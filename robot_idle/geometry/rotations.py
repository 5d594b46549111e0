"""Small rotation helpers for the IK (MuJoCo's own conversions, which handle the angle near pi)."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from robot_idle.compiled import kernel

# Largest deviation of R^T R from identity accepted as a rotation (controllers compose
# rotations in floating point; anything further off is not a rotation at all).
ROTATION_ORTHONORMAL_TOLERANCE = 1e-6


def rotation_log(rot: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Rotation vector (axis * angle, angle in [0, pi]) of a rotation matrix."""
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rot).reshape(9))
    vec = np.empty(3) if out is None else out
    mujoco.mju_quat2Vel(vec, quat, 1.0)
    return vec


def rotation_exp(vec: np.ndarray) -> np.ndarray:
    """Rotation matrix of a rotation vector (axis * angle): the inverse of rotation_log."""
    v = np.asarray(vec, dtype=float)
    angle = float(np.linalg.norm(v))
    if angle < 1e-12:
        return np.eye(3)
    quat = np.empty(4)
    mujoco.mju_axisAngle2Quat(quat, v / angle, angle)
    rot = np.empty(9)
    mujoco.mju_quat2Mat(rot, quat)
    return rot.reshape(3, 3)


def rotation_angle_rad(rot_a: np.ndarray, rot_b: np.ndarray) -> float:
    """Angle of the rotation between two orientations."""
    return float(np.linalg.norm(rotation_log(rot_a @ rot_b.T)))


def is_rotation(rot: np.ndarray) -> bool:
    """True for a finite, proper orthonormal 3x3 matrix (within floating-point composition error)."""
    array = np.asarray(rot, dtype=float)
    return array.shape == (3, 3) and bool(is_rotation_compiled(array))


@kernel()
def is_rotation_compiled(rot: np.ndarray) -> bool:
    """is_rotation for a (3, 3) float array, callable from other kernels."""
    a, b, c = rot[0, 0], rot[0, 1], rot[0, 2]
    d, e, f = rot[1, 0], rot[1, 1], rot[1, 2]
    g, h, i = rot[2, 0], rot[2, 1], rot[2, 2]
    for v in (a, b, c, d, e, f, g, h, i):
        if not math.isfinite(v):
            return False
    tol = ROTATION_ORTHONORMAL_TOLERANCE
    gram = (
        a * a + d * d + g * g - 1.0,
        b * b + e * e + h * h - 1.0,
        c * c + f * f + i * i - 1.0,
        a * b + d * e + g * h,
        a * c + d * f + g * i,
        b * c + e * f + h * i,
    )
    for v in gram:
        if abs(v) > tol:
            return False
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    return det > 0.0


@kernel(inline="always")
def direction_error(current: np.ndarray, target: np.ndarray, fallback_axis: np.ndarray, out: np.ndarray) -> float:
    """Rotation vector (into ``out``, (3,)) turning unit ``current`` onto unit ``target`` by the
    shortest path; returns its angle.

    When the two are opposite the shortest path is not unique; the rotation then turns about
    ``fallback_axis`` (made perpendicular to ``current``), so the choice is deterministic.
    Compiled (numba): the IK's task errors call it from their own kernel.
    """
    cx, cy, cz = current[0], current[1], current[2]
    tx, ty, tz = target[0], target[1], target[2]
    ax, ay, az = cy * tz - cz * ty, cz * tx - cx * tz, cx * ty - cy * tx
    sin = math.sqrt(ax * ax + ay * ay + az * az)
    cos = cx * tx + cy * ty + cz * tz
    angle = math.atan2(sin, cos)
    if sin > 1e-12:
        k = angle / sin
        out[0], out[1], out[2] = ax * k, ay * k, az * k
        return angle
    if cos > 0.0:
        out[0], out[1], out[2] = 0.0, 0.0, 0.0
        return 0.0
    fx, fy, fz = fallback_axis[0], fallback_axis[1], fallback_axis[2]
    along = fx * cx + fy * cy + fz * cz
    px, py, pz = fx - along * cx, fy - along * cy, fz - along * cz
    norm = math.sqrt(px * px + py * py + pz * pz)
    if norm < 1e-6:
        # The fallback is along the line of sight too: use the coordinate axis most across it
        # (for a unit vector its perpendicular part is at least sqrt(2/3) long).
        k = 0
        for i in (1, 2):
            if abs(current[i]) < abs(current[k]):
                k = i
        c = current[k]
        px, py, pz = (
            (1.0 if k == 0 else 0.0) - c * cx,
            (1.0 if k == 1 else 0.0) - c * cy,
            (1.0 if k == 2 else 0.0) - c * cz,
        )
        norm = math.sqrt(px * px + py * py + pz * pz)
    scale = math.pi / norm
    out[0], out[1], out[2] = px * scale, py * scale, pz * scale
    return math.pi
