"""The end of an IK tick as one compiled call: the solution placed in the world and its residuals.

The same rules as before the kernel (solver.py's ``_finish`` in numpy and plain floats): the
trunk placed so that the support foot sits on its anchor, the effectors' world poses, per
effector its remaining position and angle error, whether it is within tolerance, still
reachable (target inside the limb's reach and this tick made progress), and saturated (a joint
moving it sits on a limit or had its step cut by the speed cap).
"""

from __future__ import annotations

import math

import numpy as np

from robot_idle.compiled import kernel

# Columns of ``flags``: within tolerance, reachable, saturated.
WITHIN, REACHABLE, SATURATED = range(3)


@kernel()
def finish(
    q: np.ndarray,
    q_tick: np.ndarray,
    cap: np.ndarray,
    at_lower: np.ndarray,
    at_upper: np.ndarray,
    at_bound: float,
    frame_pos: np.ndarray,
    frame_rot: np.ndarray,
    com: np.ndarray,
    support_row: int,
    anchor_pos: np.ndarray,
    anchor_rot: np.ndarray,
    norms: np.ndarray,
    first_norms: np.ndarray,
    position_errors: np.ndarray,
    pos_rows: np.ndarray,
    rot_rows: np.ndarray,
    head_row: int,
    moving: np.ndarray,
    limb_center: np.ndarray,
    limb_radius: np.ndarray,
    pelvis_row: int,
    pelvis_center: np.ndarray,
    pelvis_radius: float,
    pelvis_target: np.ndarray,
    tolerances: np.ndarray,
    world_pos: np.ndarray,
    world_rot: np.ndarray,
    errors: np.ndarray,
    flags: np.ndarray,
    at_limit: np.ndarray,
    com_in_support: np.ndarray,
) -> None:
    """Fill ``world_pos`` (6, 3) / ``world_rot`` (6, 3, 3), ``errors`` (6, 2: position, angle),
    ``flags`` (6, 3: WITHIN, REACHABLE, SATURATED), ``at_limit`` (n,) and ``com_in_support`` (3,).

    ``tolerances``: position, orientation, then the stall thresholds of each; ``pelvis_radius``
    < 0 when the support leg gives the pelvis no reach sphere."""
    tol_p, tol_o, stall_p, stall_o = tolerances[0], tolerances[1], tolerances[2], tolerances[3]
    n_frames, n = frame_pos.shape[0], q.shape[0]
    n_pos, n_rot = pos_rows.shape[0], rot_rows.shape[0]
    # The trunk's placement: rot_wt = anchor_rot @ foot_rot.T, pos_wt = anchor_pos - rot_wt @ foot_pos.
    foot_rot, foot_pos = frame_rot[support_row], frame_pos[support_row]
    rot_wt = np.empty((3, 3))
    pos_wt = np.empty(3)
    for i in range(3):
        for k in range(3):
            rot_wt[i, k] = (
                anchor_rot[i, 0] * foot_rot[k, 0]
                + anchor_rot[i, 1] * foot_rot[k, 1]
                + anchor_rot[i, 2] * foot_rot[k, 2]
            )
    for i in range(3):
        pos_wt[i] = anchor_pos[i] - (
            rot_wt[i, 0] * foot_pos[0] + rot_wt[i, 1] * foot_pos[1] + rot_wt[i, 2] * foot_pos[2]
        )
    for f in range(n_frames):
        for i in range(3):
            world_pos[f, i] = (
                frame_pos[f, 0] * rot_wt[i, 0] + frame_pos[f, 1] * rot_wt[i, 1] + frame_pos[f, 2] * rot_wt[i, 2]
            ) + pos_wt[i]
            for k in range(3):
                world_rot[f, i, k] = (
                    rot_wt[i, 0] * frame_rot[f, 0, k]
                    + rot_wt[i, 1] * frame_rot[f, 1, k]
                    + rot_wt[i, 2] * frame_rot[f, 2, k]
                )
    # The centre of mass in the support foot's frame.
    for i in range(3):
        com_in_support[i] = (
            (com[0] - foot_pos[0]) * foot_rot[0, i]
            + (com[1] - foot_pos[1]) * foot_rot[1, i]
            + (com[2] - foot_pos[2]) * foot_rot[2, i]
        )
    blocking = np.zeros(n, dtype=np.bool_)
    for j in range(n):
        at_limit[j] = q[j] <= at_lower[j] or q[j] >= at_upper[j]
        speed_capped = abs(q[j] - q_tick[j]) >= cap[j] - at_bound and not at_limit[j]
        blocking[j] = at_limit[j] or speed_capped
    progress_p = np.zeros(n_frames)
    progress_o = np.zeros(n_frames)
    errors[:, :] = 0.0
    for t in range(n_pos):
        row = pos_rows[t]
        errors[row, 0] = norms[t]
        progress_p[row] = first_norms[t] - norms[t]
    for t in range(n_rot):
        row = rot_rows[t]
        errors[row, 1] = norms[n_pos + t]
        progress_o[row] = first_norms[n_pos + t] - norms[n_pos + t]
    g = n_pos + n_rot
    errors[head_row, 1] = norms[g]
    progress_o[head_row] = first_norms[g] - norms[g]
    # The support foot's residual: how far it is from its anchor (zero up to round-off).
    dx = world_pos[support_row, 0] - anchor_pos[0]
    dy = world_pos[support_row, 1] - anchor_pos[1]
    dz = world_pos[support_row, 2] - anchor_pos[2]
    errors[support_row, 0] = math.sqrt(dx * dx + dy * dy + dz * dz)
    trace = 0.0
    for i in range(3):
        for k in range(3):
            trace += world_rot[support_row, i, k] * anchor_rot[i, k]
    errors[support_row, 1] = math.acos(max(-1.0, min(1.0, 0.5 * (trace - 1.0))))
    all_within = True
    for f in range(n_frames):
        flags[f, WITHIN] = errors[f, 0] <= tol_p and errors[f, 1] <= tol_o
        all_within = all_within and flags[f, WITHIN]
    out_of_reach = np.zeros(n_frames, dtype=np.bool_)
    blocked = np.zeros(n_frames, dtype=np.bool_)
    if not all_within:
        for f in range(n_frames):
            for j in range(n):
                if moving[f, j] and blocking[j]:
                    blocked[f] = True
        for t in range(n_pos):
            row = pos_rows[t]
            d2 = 0.0
            for i in range(3):
                d = frame_pos[row, i] + position_errors[t, i] - limb_center[row, i]  # the target, trunk frame
                d2 += d * d
            out_of_reach[row] = math.sqrt(d2) > limb_radius[row]
        if pelvis_radius >= 0.0:
            d2 = 0.0
            for i in range(3):
                d = pelvis_target[i] - pelvis_center[i]  # the support foot's frame
                d2 += d * d
            out_of_reach[pelvis_row] = math.sqrt(d2) > pelvis_radius
    for f in range(n_frames):
        within = flags[f, WITHIN]
        progressing = progress_p[f] > stall_p or progress_o[f] > stall_o
        flags[f, REACHABLE] = within or (not out_of_reach[f] and progressing)
        flags[f, SATURATED] = not within and blocked[f]
