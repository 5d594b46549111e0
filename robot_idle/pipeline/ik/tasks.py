"""The whole-body IK's tasks for one tick: their layout, targets and errors.

Everything here is in the trunk frame of TrunkKinematics; targets are given in the world,
converted once per tick to the support foot's frame (which does not move while the solver
iterates), and from there to the trunk frame at each iteration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robot_idle.compiled import kernel
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.ik.effector_kinematics import EFFECTOR_NAMES, FOOT_OF_SIDE
from robot_idle.pipeline.ik.settings import IKSettings
from robot_idle.pipeline.ik.targets import IKTargets

ROW = {name: i for i, name in enumerate(EFFECTOR_NAMES)}
HEAD_ROW = ROW["head"]
# Targets farther than this from the support foot are pulled in along their direction:
# just as unreachable, and the arithmetic stays far from overflow.
FARTHEST_TARGET_M = 1000.0


@dataclass(frozen=True)
class TaskLayout:
    """Which task rows a tick has: fixed for a support side, the hand orientations asked for,
    and the effectors the robot has (its description leaves out the limbs it lacks).

    Position tasks: swing foot, pelvis, and each hand the robot has. Orientation tasks: swing
    foot, pelvis, and a hand when its target gives a rotation. The gaze, when the robot has a
    head: three rows (rank two).
    """

    support: Side
    left_rot: bool
    right_rot: bool
    pos_names: tuple[str, ...]
    pos_rows: np.ndarray
    rot_names: tuple[str, ...]
    rot_rows: np.ndarray
    jacobian_rows: np.ndarray  # rows of the (6 frames * 6, n) relative Jacobian, in task order
    row_weights: np.ndarray
    pos_weights_sq: tuple[float, ...]
    rot_weights_sq: tuple[float, ...]
    gaze_weight_sq: float
    gaze: bool  # a head to aim
    left_hand_task: int | None  # index of each hand's position task in pos_names (None: no such hand)
    right_hand_task: int | None
    pos_row_list: tuple[int, ...]  # pos_rows and rot_rows as plain ints
    rot_row_list: tuple[int, ...]
    pos_sources: np.ndarray  # per position task, which target it takes (SWING, PELVIS, LEFT_HAND, RIGHT_HAND)
    rot_sources: np.ndarray  # per orientation task, the same

    @classmethod
    def build(
        cls,
        support: Side,
        left_rot: bool,
        right_rot: bool,
        settings: IKSettings,
        present: frozenset[str] = frozenset(EFFECTOR_NAMES),
    ) -> TaskLayout:
        swing = FOOT_OF_SIDE[support.other]
        hands = tuple(h for h in ("left_hand", "right_hand") if h in present)
        left_rot = left_rot and "left_hand" in present
        right_rot = right_rot and "right_hand" in present
        gaze = "head" in present
        pos_names = (swing, "pelvis") + hands
        weights_of = {
            swing: settings.swing_foot,
            "pelvis": settings.pelvis,
            "left_hand": settings.left_hand,
            "right_hand": settings.right_hand,
        }
        rot_names = (swing, "pelvis") + (("left_hand",) if left_rot else ()) + (("right_hand",) if right_rot else ())
        pos_rows = np.array([ROW[n] for n in pos_names], dtype=np.int64)
        rot_rows = np.array([ROW[n] for n in rot_names], dtype=np.int64)
        jacobian_rows = np.concatenate(
            [
                (6 * pos_rows[:, None] + np.arange(3)).ravel(),
                (6 * rot_rows[:, None] + 3 + np.arange(3)).ravel(),
                6 * HEAD_ROW + 3 + np.arange(3 if gaze else 0),
            ]
        )
        pos_weights = [weights_of[n].position_weight_per_m for n in pos_names]
        rot_weights = [weights_of[n].orientation_weight_per_rad for n in rot_names]
        gaze_weight = settings.head.direction_weight_per_rad
        row_weights = np.concatenate(
            [np.repeat(pos_weights, 3), np.repeat(rot_weights, 3), np.full(3 if gaze else 0, gaze_weight)]
        )
        return cls(
            support,
            left_rot,
            right_rot,
            pos_names,
            pos_rows,
            rot_names,
            rot_rows,
            jacobian_rows,
            row_weights,
            tuple(w * w for w in pos_weights),
            tuple(w * w for w in rot_weights),
            gaze_weight * gaze_weight if gaze else 0.0,
            gaze,
            pos_names.index("left_hand") if "left_hand" in pos_names else None,
            pos_names.index("right_hand") if "right_hand" in pos_names else None,
            tuple(pos_rows.tolist()),
            tuple(rot_rows.tolist()),
            np.array([SWING] + [_SOURCE[n] for n in pos_names[1:]], dtype=np.int64),
            np.array([SWING] + [_SOURCE[n] for n in rot_names[1:]], dtype=np.int64),
        )


# Where each task's target comes from (TaskLayout.pos_sources / rot_sources).
SWING, PELVIS, LEFT_HAND, RIGHT_HAND = range(4)
_SOURCE = {"pelvis": PELVIS, "left_hand": LEFT_HAND, "right_hand": RIGHT_HAND}
_NO_ROTATION = np.eye(3)  # stands in for a hand rotation the layout does not use


@kernel()
def in_foot_frame(
    anchor_pos: np.ndarray,
    anchor_rot: np.ndarray,
    swing_pos: np.ndarray,
    pelvis_pos: np.ndarray,
    left_pos: np.ndarray,
    right_pos: np.ndarray,
    gaze: np.ndarray,
    swing_rot: np.ndarray,
    pelvis_rot: np.ndarray,
    left_rot: np.ndarray,
    right_rot: np.ndarray,
    pos_sources: np.ndarray,
    rot_sources: np.ndarray,
    farthest: float,
    points_and_directions: np.ndarray,
    rotations: np.ndarray,
) -> None:
    n_pos = pos_sources.shape[0]
    columns = np.empty((n_pos + 2, 3))
    for t in range(n_pos):
        source = pos_sources[t]
        p = (
            swing_pos
            if source == SWING
            else pelvis_pos
            if source == PELVIS
            else left_pos
            if source == LEFT_HAND
            else right_pos
        )
        scale = 0.0
        for i in range(3):
            columns[t, i] = p[i] - anchor_pos[i]
            scale = max(scale, abs(columns[t, i]))
        if scale > farthest:
            unit2 = 0.0
            for i in range(3):
                columns[t, i] = columns[t, i] / scale
                unit2 += columns[t, i] * columns[t, i]
            pull = farthest / math.sqrt(unit2)
            for i in range(3):
                columns[t, i] = columns[t, i] * pull
    big = max(abs(gaze[0]), abs(gaze[1]), abs(gaze[2]))  # non-zero: checked; scaled first so squares cannot overflow
    gx, gy, gz = gaze[0] / big, gaze[1] / big, gaze[2] / big
    norm = math.sqrt(gx * gx + gy * gy + gz * gz)
    columns[n_pos, 0], columns[n_pos, 1], columns[n_pos, 2] = gx / norm, gy / norm, gz / norm
    columns[n_pos + 1, 0], columns[n_pos + 1, 1], columns[n_pos + 1, 2] = 0.0, 0.0, 1.0
    # Into the support foot's frame: anchor_rot.T @ each column, anchor_rot.T @ each rotation.
    for col in range(n_pos + 2):
        for i in range(3):
            points_and_directions[i, col] = (
                anchor_rot[0, i] * columns[col, 0]
                + anchor_rot[1, i] * columns[col, 1]
                + anchor_rot[2, i] * columns[col, 2]
            )
    for t in range(rot_sources.shape[0]):
        source = rot_sources[t]
        r = (
            swing_rot
            if source == SWING
            else pelvis_rot
            if source == PELVIS
            else left_rot
            if source == LEFT_HAND
            else right_rot
        )
        for i in range(3):
            for j in range(3):
                rotations[t, i, j] = (
                    anchor_rot[0, i] * r[0, j] + anchor_rot[1, i] * r[1, j] + anchor_rot[2, i] * r[2, j]
                )


class TickTargets:
    """One tick's targets in the support foot's frame (constant while the trunk moves).

    ``points_and_directions`` (3, n_pos + 2), columns: the position targets (one per position
    task, any farther than FARTHEST_TARGET_M from the support foot pulled in along its
    direction), the unit gaze direction and the world's up; ``rotations`` (n_rot, 3, 3): the
    orientation targets. One matrix so that each iteration moves them to the trunk frame at once.
    """

    __slots__ = ("points_and_directions", "rotations")

    def __init__(self, targets: IKTargets, anchor: Pose, layout: TaskLayout) -> None:
        self.points_and_directions = np.empty((3, len(layout.pos_row_list) + 2))
        self.rotations = np.empty((len(layout.rot_row_list), 3, 3))
        # The layout was chosen for these targets (the solver keys it on which hand rotations are given).
        in_foot_frame(
            anchor.pos_m,
            anchor.rot,
            targets.swing_foot.pos_m,
            targets.pelvis.pos_m,
            targets.left_hand_m,
            targets.right_hand_m,
            targets.gaze_dir,
            targets.swing_foot.rot,
            targets.pelvis.rot,
            targets.left_hand_rot if layout.left_rot and targets.left_hand_rot is not None else _NO_ROTATION,
            targets.right_hand_rot if layout.right_rot and targets.right_hand_rot is not None else _NO_ROTATION,
            layout.pos_sources,
            layout.rot_sources,
            FARTHEST_TARGET_M,
            self.points_and_directions,
            self.rotations,
        )
