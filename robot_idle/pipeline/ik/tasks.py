"""The whole-body IK's tasks for one tick: their layout, targets and errors.

Everything here is in the trunk frame of TrunkKinematics; targets are given in the world,
converted once per tick to the support foot's frame (which does not move while the solver
iterates), and from there to the trunk frame at each iteration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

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
        )


class TickTargets:
    """One tick's targets in the support foot's frame (constant while the trunk moves)."""

    __slots__ = ("points_and_directions", "rotations")

    def __init__(self, targets: IKTargets, anchor: Pose, layout: TaskLayout) -> None:
        rot_sw = anchor.rot.T
        position_of = {
            "pelvis": targets.pelvis.pos_m,
            "left_hand": targets.left_hand_m,
            "right_hand": targets.right_hand_m,
        }
        # Plain floats for the few 3-vectors (the same subtractions numpy would make).
        ax, ay, az = anchor.pos_m.tolist()
        points = [targets.swing_foot.pos_m.tolist()] + [position_of[name].tolist() for name in layout.pos_names[1:]]
        offsets = [[x - ax, y - ay, z - az] for x, y, z in points]
        if max(max(abs(x), abs(y), abs(z)) for x, y, z in offsets) > FARTHEST_TARGET_M:
            far_off = np.array(offsets)
            scale = np.abs(far_off).max(axis=1)
            far = scale > FARTHEST_TARGET_M
            unit = far_off[far] / scale[far, None]
            far_off[far] = unit * (FARTHEST_TARGET_M / np.sqrt(np.sum(unit * unit, axis=1)))[:, None]
            offsets = far_off.tolist()
        gx, gy, gz = targets.gaze_dir.tolist()
        big = max(abs(gx), abs(gy), abs(gz))  # non-zero: checked; scaled first so squares cannot overflow
        gx, gy, gz = gx / big, gy / big, gz / big
        norm = math.sqrt(gx * gx + gy * gy + gz * gz)
        # Columns: the position targets (one per position task); then the gaze direction and the
        # world's up; all in the support frame. One matrix so that each iteration moves them to
        # the trunk frame at once.
        columns = offsets + [[gx / norm, gy / norm, gz / norm], [0.0, 0.0, 1.0]]
        self.points_and_directions = rot_sw @ np.array(columns).T
        rotations = [targets.swing_foot.rot, targets.pelvis.rot]
        # The layout was chosen for these targets (the solver keys it on which hand rotations are given).
        if layout.left_rot:
            assert targets.left_hand_rot is not None
            rotations.append(targets.left_hand_rot)
        if layout.right_rot:
            assert targets.right_hand_rot is not None
            rotations.append(targets.right_hand_rot)
        self.rotations = rot_sw @ np.array(rotations)
