"""The IK iteration's arithmetic as compiled kernels (numba, cached on disk after the first run).

On 3-20 element arrays each numpy call costs 1-3 us of Python and dispatch overhead, far more
than its arithmetic; these kernels do the task errors at a configuration and the Gauss-Newton
model of an iteration in one call each, as plain loops in IEEE double arithmetic (no fast-math:
no reassociation, no fused multiply-add contraction). The rotation error is MuJoCo's
mju_mat2Quat + mju_quat2Vel step by step (tests/test_ik_kernels.py checks them equal).

Layout of the error rows (``errors``, (n_pos + n_rot + 1, 3)): the position tasks, then the
orientation tasks, then the gaze (zero without a head). Jacobian rows follow the same order:
3 per position task, 3 per orientation task, 3 for the gaze when there is a head.
"""

from __future__ import annotations

import math

import numpy as np

from robot_idle.compiled import kernel
from robot_idle.geometry.rotations import direction_error

# MuJoCo's mjMINVAL: below it a norm counts as zero in mju_normalize3/4.
_MINVAL = 1e-15


@kernel(inline="always")
def rotation_vector(m: np.ndarray, out: np.ndarray) -> float:
    """Rotation vector of the rotation matrix ``m`` ((3, 3)) into ``out``; returns its angle.

    The same operations as MuJoCo's mju_mat2Quat, then mju_quat2Vel with dt = 1."""
    m0, m1, m2 = m[0, 0], m[0, 1], m[0, 2]
    m3, m4, m5 = m[1, 0], m[1, 1], m[1, 2]
    m6, m7, m8 = m[2, 0], m[2, 1], m[2, 2]
    if m0 + m4 + m8 > 0:
        w = 0.5 * math.sqrt(1 + m0 + m4 + m8)
        x = 0.25 * (m7 - m5) / w
        y = 0.25 * (m2 - m6) / w
        z = 0.25 * (m3 - m1) / w
    elif m0 > m4 and m0 > m8:
        x = 0.5 * math.sqrt(1 + m0 - m4 - m8)
        w = 0.25 * (m7 - m5) / x
        y = 0.25 * (m1 + m3) / x
        z = 0.25 * (m2 + m6) / x
    elif m4 > m8:
        y = 0.5 * math.sqrt(1 - m0 + m4 - m8)
        w = 0.25 * (m2 - m6) / y
        x = 0.25 * (m1 + m3) / y
        z = 0.25 * (m5 + m7) / y
    else:
        z = 0.5 * math.sqrt(1 - m0 - m4 + m8)
        w = 0.25 * (m3 - m1) / z
        x = 0.25 * (m2 + m6) / z
        y = 0.25 * (m5 + m7) / z
    # mju_normalize4
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    if norm < _MINVAL:
        w, x, y, z = 1.0, 0.0, 0.0, 0.0
    elif abs(norm - 1) > _MINVAL:
        inv = 1 / norm
        w, x, y, z = w * inv, x * inv, y * inv, z * inv
    # mju_quat2Vel: axis from mju_normalize3, angle 2 atan2(sin, cos), wrapped past pi
    sin_half = math.sqrt(x * x + y * y + z * z)
    if sin_half < _MINVAL:
        x, y, z = 1.0, 0.0, 0.0
    else:
        inv = 1 / sin_half
        x, y, z = x * inv, y * inv, z * inv
    speed = 2 * math.atan2(sin_half, w)
    if speed > math.pi:
        speed -= 2 * math.pi
    out[0], out[1], out[2] = x * speed, y * speed, z * speed
    return math.sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2])


@kernel()
def task_errors(
    rot: np.ndarray,
    pos: np.ndarray,
    points_and_directions: np.ndarray,
    target_rots: np.ndarray,
    support_row: int,
    pos_rows: np.ndarray,
    rot_rows: np.ndarray,
    head_row: int,
    gaze: bool,
    errors: np.ndarray,
    norms: np.ndarray,
) -> None:
    """Task errors in the trunk frame at the frames ``rot`` (6, 3, 3) / ``pos`` (6, 3).

    ``points_and_directions`` (3, n_pos + 2) and ``target_rots`` (n_rot, 3, 3) are the tick's
    targets in the support foot's frame (TickTargets); the support foot's frame row moves them
    into the trunk frame. Fills ``errors`` and their Euclidean ``norms``.
    """
    n_pos = pos_rows.shape[0]
    n_rot = rot_rows.shape[0]
    rs = rot[support_row]
    ps = pos[support_row]
    for t in range(n_pos):
        row = pos_rows[t]
        for i in range(3):
            in_trunk = rs[i, 0] * points_and_directions[0, t]
            in_trunk += rs[i, 1] * points_and_directions[1, t]
            in_trunk += rs[i, 2] * points_and_directions[2, t]
            errors[t, i] = in_trunk + (ps[i] - pos[row, i])
    target = np.empty((3, 3))
    error_rot = np.empty((3, 3))
    for t in range(n_rot):
        r = rot[rot_rows[t]]
        for i in range(3):
            for j in range(3):
                target[i, j] = (
                    rs[i, 0] * target_rots[t, 0, j] + rs[i, 1] * target_rots[t, 1, j] + rs[i, 2] * target_rots[t, 2, j]
                )
        for i in range(3):
            for j in range(3):
                error_rot[i, j] = target[i, 0] * r[j, 0] + target[i, 1] * r[j, 1] + target[i, 2] * r[j, 2]
        rotation_vector(error_rot, errors[n_pos + t])
    g = n_pos + n_rot
    if gaze:
        line_of_sight = np.empty(3)
        direction = np.empty(3)
        up = np.empty(3)
        for i in range(3):
            line_of_sight[i] = rot[head_row, i, 0]
            direction[i] = rs[i, 0] * points_and_directions[0, n_pos] + rs[i, 1] * points_and_directions[1, n_pos]
            direction[i] += rs[i, 2] * points_and_directions[2, n_pos]
            up[i] = rs[i, 0] * points_and_directions[0, n_pos + 1] + rs[i, 1] * points_and_directions[1, n_pos + 1]
            up[i] += rs[i, 2] * points_and_directions[2, n_pos + 1]
        norms[g] = direction_error(line_of_sight, direction, up, errors[g])
    else:
        errors[g, 0] = errors[g, 1] = errors[g, 2] = 0.0
        norms[g] = 0.0
    for t in range(g):
        x, y, z = errors[t, 0], errors[t, 1], errors[t, 2]
        norms[t] = math.sqrt(x * x + y * y + z * z)


@kernel()
def gauss_newton(
    jac: np.ndarray,
    row_weights: np.ndarray,
    line_of_sight: np.ndarray,
    gaze: bool,
    errors: np.ndarray,
    norms: np.ndarray,
    n_pos: int,
    n_rot: int,
    max_p: float,
    max_o: float,
    curvature: np.ndarray,
    regularisation: float,
    stance_weight_sq: float,
    q: np.ndarray,
    stance: np.ndarray,
    hessian: np.ndarray,
    gradient: np.ndarray,
    diagonal: np.ndarray,
) -> None:
    """The Gauss-Newton model of one iteration at q, into ``hessian``, ``gradient`` and
    ``diagonal`` (the Hessian's own diagonal, the scale of Marquardt's damping).

    ``jac`` is the task Jacobian (rows, joints), overwritten: the gaze rows lose their part
    along the line of sight (the roll about it is free), then each row is scaled by its weight.
    Each effector's error is clamped to the per-iteration maximum (``max_p``, ``max_o``).
    ``curvature`` (per joint) is added to the Hessian's diagonal with ``regularisation``.
    Each product sums over the rows in order.
    """
    n_rows, n_joints = jac.shape
    if gaze:
        g0 = n_rows - 3
        for j in range(n_joints):
            along = (
                line_of_sight[0] * jac[g0, j] + line_of_sight[1] * jac[g0 + 1, j] + line_of_sight[2] * jac[g0 + 2, j]
            )
            for i in range(3):
                jac[g0 + i, j] -= line_of_sight[i] * along
    for r in range(n_rows):
        w = row_weights[r]
        for j in range(n_joints):
            jac[r, j] *= w
    # The errors a step aims to remove, weighted like their rows, each effector's clamped.
    target = np.empty(n_rows)
    n_tasks = n_pos + n_rot + (1 if gaze else 0)
    for t in range(n_tasks):
        limit = max_p if t < n_pos else max_o
        scale = min(1.0, limit / max(norms[t], 1e-300)) if norms[t] > limit else 1.0
        for i in range(3):
            target[3 * t + i] = errors[t, i] * scale * row_weights[3 * t + i]
    # The upper triangle, four entries of a row at a time summed in registers: each still from 0.0
    # over the rows in order, twice as fast as adding each row into the matrix in memory.
    for a in range(n_joints):
        b = a
        while b + 4 <= n_joints:
            s0 = s1 = s2 = s3 = 0.0
            for r in range(n_rows):
                v = jac[r, a]
                s0 += v * jac[r, b]
                s1 += v * jac[r, b + 1]
                s2 += v * jac[r, b + 2]
                s3 += v * jac[r, b + 3]
            hessian[a, b], hessian[a, b + 1], hessian[a, b + 2], hessian[a, b + 3] = s0, s1, s2, s3
            b += 4
        while b < n_joints:
            s0 = 0.0
            for r in range(n_rows):
                s0 += jac[r, a] * jac[r, b]
            hessian[a, b] = s0
            b += 1
    projected = np.zeros(n_joints)
    for r in range(n_rows):
        t = target[r]
        for j in range(n_joints):
            projected[j] += t * jac[r, j]
    for a in range(n_joints):
        for b in range(a + 1, n_joints):
            hessian[b, a] = hessian[a, b]
    for j in range(n_joints):
        diagonal[j] = hessian[j, j]
        hessian[j, j] += regularisation + curvature[j]
        gradient[j] = stance_weight_sq * (q[j] - stance[j]) - projected[j]
