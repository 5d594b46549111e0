"""The IK's arrays laid end to end in three buffers, so that a tick's kernel call takes a few arrays.

numba checks and unboxes every array argument of a call from Python, about 0.25 us each; the
tick's kernels took some 150 arrays a tick between them (the tree, the two configurations, the
QP, the targets, the residuals...), a third of the IK's time. Here every one of them is a view of
one of three buffers (floats, integers, booleans), made once; the kernel (tick_kernel.py) makes
the same views from the buffer and an index of (offset, shape) rows, one per field, numbered by
the constants below. Python keeps the views (``IKBuffers.views``): writing one writes the buffer.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from robot_idle.compiled import kernel, view_as
from robot_idle.pipeline.ik.iteration import PARAMS_SIZE, STATE_SIZE
from robot_idle.pipeline.ik.tasks import TaskLayout
from robot_idle.robot.tree_kinematics import KinematicTree

# Fields of the float buffer: the tree's floats (tree_kinematics.KinematicTree.floats, unpacked
# by tree_kinematics.unpacked), the solver's constants, the support anchor, the tick's box, the
# two configurations' slots and the QP (iteration.py), the targets in the support foot's frame
# (tasks.in_foot_frame, room for the largest layout), each effector's residual (finish.py).
(
    TREE_FLOATS,
    PARAMS,
    STANCE,
    HAND_CURVATURE,
    NECK_CURVATURE,
    SETTLED_STEP,
    SIGN,
    LOWER,
    UPPER,
    AT_LOWER,
    AT_UPPER,
    SPEED,
    LIMB_CENTER,
    LIMB_RADIUS,
    PELVIS_CENTER,
    PELVIS_RADIUS,
    TOLERANCES,
    ANCHOR_POS,
    ANCHOR_ROT,
    Q_TICK,
    CAP,
    SLOT_Q,
    SLOT_POS,
    SLOT_ROT,
    SLOT_COM,
    SLOT_ANCHOR,
    SLOT_AXIS,
    SLOT_ERRORS,
    SLOT_NORMS,
    FIRST_NORMS,
    LOW,
    HIGH,
    STATE,
    HESSIAN,
    GRADIENT,
    DIAGONAL,
    DAMPED,
    QP_UPPER,
    QP_LOWER,
    QP_STEP,
    POINTS,
    ROTATIONS,
    RESIDUALS,
) = range(43)
# Fields of the integer buffer: the tree's integers (KinematicTree.ints).
TREE_INTS = 43
# Fields of the boolean buffer: which joints slide, the joints moving each frame relative to each
# support foot, each effector's flags (finish.py), the joints at a limit.
SLIDES, MOVING, FLAGS, AT_LIMIT = range(44, 48)
N_FIELDS = 48
MAX_DIMS = 4

# The layout's integer array: these counts, then pos_rows, rot_rows, jacobian_rows, pos_sources,
# rot_sources; its float array: row_weights, then the tasks' squared weights (gaze last).
N_POS, N_ROT, GAZE, LEFT_TASK, RIGHT_TASK = range(5)
LAYOUT_HEAD = 5


class IKBuffers:
    """The three buffers, their index, and a view per field (``views[FIELD]``)."""

    def __init__(
        self,
        real: Sequence[tuple[int, tuple[int, ...]]],
        whole: Sequence[tuple[int, tuple[int, ...]]],
        flag: Sequence[tuple[int, tuple[int, ...]]],
    ) -> None:
        self.index = np.zeros((N_FIELDS, 1 + MAX_DIMS), dtype=np.int64)
        self.views: dict[int, np.ndarray] = {}
        self.real = self._lay_out(real, np.float64)
        self.whole = self._lay_out(whole, np.int64)
        self.flag = self._lay_out(flag, np.bool_)

    def _lay_out(self, fields: Sequence[tuple[int, tuple[int, ...]]], dtype: type) -> np.ndarray:
        sizes = [int(np.prod(shape)) for _, shape in fields]
        buffer: np.ndarray = np.zeros(sum(sizes), dtype=dtype)
        offset = 0
        for (field, shape), size in zip(fields, sizes):
            self.index[field, 0] = offset
            self.index[field, 1 : 1 + len(shape)] = shape
            self.views[field] = buffer[offset : offset + size].reshape(shape)
            offset += size
        return buffer


def ik_buffers(tree: KinematicTree, n: int, n_frames: int, n_tasks: int, n_points: int, n_rots: int) -> IKBuffers:
    """The buffers of a WholeBodyIK: the packed ``tree`` (its values are copied in), ``n`` joints,
    ``n_frames`` effector frames, up to ``n_tasks`` task rows, ``n_points`` target columns and
    ``n_rots`` orientation targets; everything else zero."""
    per_joint = (STANCE, NECK_CURVATURE, SETTLED_STEP, LOWER, UPPER, AT_LOWER, AT_UPPER, SPEED, Q_TICK, CAP)
    qp = (FIRST_NORMS, LOW, HIGH, GRADIENT, DIAGONAL, QP_UPPER, QP_LOWER, QP_STEP)
    real = [
        (TREE_FLOATS, tree.floats.shape),
        (PARAMS, (PARAMS_SIZE,)),
        (HAND_CURVATURE, (2, n)),
        (SIGN, (2, n_frames, n)),
    ]
    real += [(field, (n,)) for field in per_joint]
    real += [(LIMB_CENTER, (n_frames, 3)), (LIMB_RADIUS, (n_frames,)), (PELVIS_CENTER, (2, 3)), (PELVIS_RADIUS, (2,))]
    real += [(TOLERANCES, (4,)), (ANCHOR_POS, (3,)), (ANCHOR_ROT, (3, 3))]
    real += [(SLOT_Q, (2, n)), (SLOT_POS, (2, n_frames, 3)), (SLOT_ROT, (2, n_frames, 3, 3)), (SLOT_COM, (2, 3))]
    real += [(SLOT_ANCHOR, (2, n, 3)), (SLOT_AXIS, (2, n, 3)), (SLOT_ERRORS, (2, n_tasks, 3))]
    real += [(SLOT_NORMS, (2, n_tasks)), (STATE, (STATE_SIZE,)), (HESSIAN, (n, n)), (DAMPED, (n, n))]
    real += [(field, (n_tasks if field == FIRST_NORMS else n,)) for field in qp]
    real += [(POINTS, (3 * n_points,)), (ROTATIONS, (9 * n_rots,)), (RESIDUALS, (n_frames, 2))]
    whole = [(TREE_INTS, tree.ints.shape)]
    flag = [(SLIDES, (n,)), (MOVING, (2, n_frames, n)), (FLAGS, (n_frames, 3)), (AT_LIMIT, (n,))]
    buffers = IKBuffers(real, whole, flag)
    buffers.views[TREE_FLOATS][...] = tree.floats
    buffers.views[TREE_INTS][...] = tree.ints
    return buffers


def pack_layout(layout: TaskLayout) -> tuple[np.ndarray, np.ndarray]:
    """A layout's (float, integer) arrays in the order above."""
    n_pos, n_rot = len(layout.pos_row_list), len(layout.rot_row_list)
    left = -1 if layout.left_hand_task is None else layout.left_hand_task
    right = -1 if layout.right_hand_task is None else layout.right_hand_task
    whole = np.concatenate(
        [
            np.array([n_pos, n_rot, int(layout.gaze), left, right], dtype=np.int64),
            layout.pos_rows,
            layout.rot_rows,
            layout.jacobian_rows,
            layout.pos_sources,
            layout.rot_sources,
        ]
    ).astype(np.int64)
    weights_sq = [*layout.pos_weights_sq, *layout.rot_weights_sq, layout.gaze_weight_sq]
    real = np.concatenate([layout.row_weights, np.array(weights_sq)]).astype(np.float64)
    return real, whole


@kernel(inline="always")
def view1(buffer: np.ndarray, index: np.ndarray, field: int) -> np.ndarray:
    o = index[field, 0]
    return buffer[o : o + index[field, 1]]


@kernel(inline="always")
def view2(buffer: np.ndarray, index: np.ndarray, field: int) -> np.ndarray:
    o, a, b = index[field, 0], index[field, 1], index[field, 2]
    return view_as(buffer[o : o + a * b], (a, b))


@kernel(inline="always")
def view3(buffer: np.ndarray, index: np.ndarray, field: int) -> np.ndarray:
    o, a, b, c = index[field, 0], index[field, 1], index[field, 2], index[field, 3]
    return view_as(buffer[o : o + a * b * c], (a, b, c))


@kernel(inline="always")
def view4(buffer: np.ndarray, index: np.ndarray, field: int) -> np.ndarray:
    o, a, b, c, d = index[field, 0], index[field, 1], index[field, 2], index[field, 3], index[field, 4]
    return view_as(buffer[o : o + a * b * c * d], (a, b, c, d))
