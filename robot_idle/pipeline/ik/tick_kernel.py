"""A whole IK tick as one compiled call: check the targets, move them to the support foot's frame,
the tick's box, the iterations (iteration.py) and the end of the tick (finish.py).

Everything it reads and writes but the targets and the fresh result array is a view of
the solver's buffers (buffers.py), so that one call from Python unboxes about twenty arrays.
Each step is the kernel the solver called from Python before, with the same arguments, so the
arithmetic is the same to the bit.
"""

from __future__ import annotations

import numpy as np

from robot_idle.compiled import kernel, view_as
from robot_idle.pipeline.ik import buffers as b
from robot_idle.pipeline.ik.buffers import view1, view2, view3, view4
from robot_idle.pipeline.ik.finish import finish
from robot_idle.pipeline.ik.iteration import CURRENT, ITERATIONS, iterate
from robot_idle.pipeline.ik.result import PACKED_COM, PACKED_RESIDUALS, PACKED_WORLD, RESIDUAL_COLUMNS
from robot_idle.pipeline.ik.tasks import FARTHEST_TARGET_M, HEAD_ROW, ROW, in_foot_frame
from robot_idle.pipeline.ik.validation import usable
from robot_idle.robot.tree_kinematics import unpacked

# A joint this close to a bound counts as sitting on it (far below one encoder step).
AT_BOUND_RAD = 1e-7
PELVIS_ROW = ROW["pelvis"]
UNUSABLE = -1  # what solve_tick returns when a target is unusable (nothing was changed)


@kernel()
def solve_tick(
    real: np.ndarray,
    whole: np.ndarray,
    flag: np.ndarray,
    index: np.ndarray,
    layout_real: np.ndarray,
    layout_whole: np.ndarray,
    side: int,
    support_row: int,
    dt: float,
    swing_pos: np.ndarray,
    pelvis_pos: np.ndarray,
    left_pos: np.ndarray,
    right_pos: np.ndarray,
    gaze_dir: np.ndarray,
    swing_rot: np.ndarray,
    pelvis_rot: np.ndarray,
    left_rot: np.ndarray,
    right_rot: np.ndarray,
    packed: np.ndarray,
    check: bool,
) -> tuple[int, int]:
    """One tick from the last solution (the current slot) toward the targets, its result into
    ``packed`` (result.PACKED_*); returns the iterations made and how many joints sit on a limit,
    or (UNUSABLE, 0), before anything changes, when a target is not finite, the gaze is zero or a
    rotation is not one (with ``check``). ``side`` indexes the per-support fields (solver.SIDES)."""
    if check and not usable(
        swing_pos, pelvis_pos, left_pos, right_pos, gaze_dir, swing_rot, pelvis_rot, left_rot, right_rot
    ):
        return UNUSABLE, 0
    # The layout (buffers.pack_layout) as the iteration kernels take it.
    n_pos, n_rot = layout_whole[b.N_POS], layout_whole[b.N_ROT]
    gaze = layout_whole[b.GAZE] != 0
    n_jac = 3 * (n_pos + n_rot) + (3 if gaze else 0)
    o = b.LAYOUT_HEAD
    pos_rows = layout_whole[o : o + n_pos]
    rot_rows = layout_whole[o + n_pos : o + n_pos + n_rot]
    o += n_pos + n_rot
    jacobian_rows = layout_whole[o : o + n_jac]
    pos_sources = layout_whole[o + n_jac : o + n_jac + n_pos]
    rot_sources = layout_whole[o + n_jac + n_pos : o + n_jac + n_pos + n_rot]
    row_weights = layout_real[:n_jac]
    weights_sq = layout_real[n_jac:]
    layout = (
        pos_rows,
        rot_rows,
        jacobian_rows,
        row_weights,
        weights_sq,
        n_pos,
        n_rot,
        gaze,
        layout_whole[b.LEFT_TASK],
        layout_whole[b.RIGHT_TASK],
        HEAD_ROW,
    )
    tree = unpacked(view1(real, index, b.TREE_FLOATS), view1(whole, index, b.TREE_INTS))
    anchor_pos, anchor_rot = view1(real, index, b.ANCHOR_POS), view2(real, index, b.ANCHOR_ROT)
    o = index[b.POINTS, 0]
    points = view_as(real[o : o + 3 * (n_pos + 2)], (3, n_pos + 2))
    o = index[b.ROTATIONS, 0]
    rotations = view_as(real[o : o + 9 * n_rot], (n_rot, 3, 3))
    in_foot_frame(
        anchor_pos,
        anchor_rot,
        swing_pos,
        pelvis_pos,
        left_pos,
        right_pos,
        gaze_dir,
        swing_rot,
        pelvis_rot,
        left_rot,
        right_rot,
        pos_sources,
        rot_sources,
        FARTHEST_TARGET_M,
        points,
        rotations,
    )
    # The tick's box: inside the limits, and no farther from the last solution than the cap.
    slot_q, state = view2(real, index, b.SLOT_Q), view1(real, index, b.STATE)
    q_tick, cap = view1(real, index, b.Q_TICK), view1(real, index, b.CAP)
    lower, upper, speed = view1(real, index, b.LOWER), view1(real, index, b.UPPER), view1(real, index, b.SPEED)
    low, high = view1(real, index, b.LOW), view1(real, index, b.HIGH)
    current = slot_q[int(state[CURRENT])]
    for j in range(current.shape[0]):
        q_tick[j] = current[j]
        cap[j] = speed[j] * dt
        low[j] = max(lower[j], q_tick[j] - cap[j])
        high[j] = min(upper[j], q_tick[j] + cap[j])
    slot_pos, slot_rot, slot_com = (
        view3(real, index, b.SLOT_POS),
        view4(real, index, b.SLOT_ROT),
        view2(real, index, b.SLOT_COM),
    )
    slot_errors, slot_norms = view3(real, index, b.SLOT_ERRORS), view2(real, index, b.SLOT_NORMS)
    first_norms = view1(real, index, b.FIRST_NORMS)
    iterate(
        tree,
        layout,
        view1(real, index, b.PARAMS),
        view1(real, index, b.STANCE),
        view2(real, index, b.HAND_CURVATURE),
        view1(real, index, b.NECK_CURVATURE),
        view1(real, index, b.SETTLED_STEP),
        view3(real, index, b.SIGN)[side],
        view1(flag, index, b.SLIDES),
        support_row,
        points,
        rotations,
        view1(real, index, b.QP_STEP),
        slot_q,
        slot_pos,
        slot_rot,
        slot_com,
        view3(real, index, b.SLOT_ANCHOR),
        view3(real, index, b.SLOT_AXIS),
        slot_errors,
        slot_norms,
        first_norms,
        low,
        high,
        state,
        view2(real, index, b.HESSIAN),
        view1(real, index, b.GRADIENT),
        view1(real, index, b.DIAGONAL),
        view2(real, index, b.DAMPED),
        view1(real, index, b.QP_UPPER),
        view1(real, index, b.QP_LOWER),
    )
    c = int(state[CURRENT])
    at_limit = view1(flag, index, b.AT_LIMIT)
    n = slot_q.shape[1]
    n_frames = slot_pos.shape[1]
    com_in_support = packed[n + PACKED_COM : n + PACKED_COM + 3]
    o = n + PACKED_WORLD
    world_pos = view_as(packed[o : o + 3 * n_frames], (n_frames, 3))
    world_rot = view_as(packed[o + 3 * n_frames : o + 12 * n_frames], (n_frames, 3, 3))
    errors, flags = view2(real, index, b.RESIDUALS), view2(flag, index, b.FLAGS)
    finish(
        slot_q[c],
        q_tick,
        cap,
        view1(real, index, b.AT_LOWER),
        view1(real, index, b.AT_UPPER),
        AT_BOUND_RAD,
        slot_pos[c],
        slot_rot[c],
        slot_com[c],
        support_row,
        anchor_pos,
        anchor_rot,
        slot_norms[c],
        first_norms,
        slot_errors[c],
        pos_rows,
        rot_rows,
        HEAD_ROW,
        view3(flag, index, b.MOVING)[side],
        view2(real, index, b.LIMB_CENTER),
        view1(real, index, b.LIMB_RADIUS),
        PELVIS_ROW,
        view2(real, index, b.PELVIS_CENTER)[side],
        view1(real, index, b.PELVIS_RADIUS)[side],
        points[:, 1],  # the pelvis target, in the support foot's frame
        view1(real, index, b.TOLERANCES),
        world_pos,
        world_rot,
        errors,
        flags,
        at_limit,
        com_in_support,
    )
    for j in range(n):
        packed[j] = slot_q[c, j]
    for f in range(n_frames):
        o = n + PACKED_RESIDUALS + RESIDUAL_COLUMNS * f
        packed[o], packed[o + 1] = errors[f, 0], errors[f, 1]
        for k in range(3):
            packed[o + 2 + k] = 1.0 if flags[f, k] else 0.0
    return int(state[ITERATIONS]), int(np.count_nonzero(at_limit))
