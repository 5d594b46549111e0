"""Foot-anchored kinematics for the estimator, with one forward-kinematics pass per tick.

The tree is posed with its trunk at the origin; the one rigid transform that puts the support
sole on its plan pose then moves whatever the estimator reads (the centre of mass, the trunk,
the other sole) into the plan frame. The same quantities as posing the model in the world
first (robot_idle/robot/body_kinematics.py, which does forward kinematics twice), equal up to
rounding. Forward kinematics and the placement are one compiled call (robot/tree_kinematics.py,
MuJoCo's chain of transforms): through MuJoCo's bindings (a whole-model mj_kinematics, then the
gathers and small products) they cost several times more.
"""

from __future__ import annotations

import numpy as np

from robot_idle.compiled import kernel, view_as
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.robot.model import Frame, RobotModel
from robot_idle.robot.tree_kinematics import N_FRAMES, N_ROBOT_JOINTS, KinematicTree, _forward, unpacked

# Rows of the placed poses: the trunk, then each sole (Side order), then the IMU's frame.
TRUNK, LEFT_SOLE, RIGHT_SOLE, IMU = range(4)
SOLE_ROW = {Side.LEFT: LEFT_SOLE, Side.RIGHT: RIGHT_SOLE}


def _work_size(n_joints: int, n_frames: int) -> int:
    """Floats of the kernel's work buffer, in ``_work_views`` order."""
    return 12 * n_frames + 6 * n_joints + 3 + 12 * (n_frames + 1) + 3


@kernel(inline="always")
def work_views(work: np.ndarray, n: int, nf: int) -> tuple:
    """frame_pos (nf, 3), frame_rot (nf, 3, 3), joint_anchor (n, 3), joint_axis (n, 3), com_trunk (3,),
    placed_pos (nf + 1, 3), placed_rot (nf + 1, 3, 3), placed_com (3,): views of ``work``."""
    w = 0
    frame_pos = view_as(work[w : w + 3 * nf], (nf, 3))
    w += 3 * nf
    frame_rot = view_as(work[w : w + 9 * nf], (nf, 3, 3))
    w += 9 * nf
    joint_anchor = view_as(work[w : w + 3 * n], (n, 3))
    w += 3 * n
    joint_axis = view_as(work[w : w + 3 * n], (n, 3))
    w += 3 * n
    com_trunk = work[w : w + 3]
    w += 3
    placed_pos = view_as(work[w : w + 3 * (nf + 1)], (nf + 1, 3))
    w += 3 * (nf + 1)
    placed_rot = view_as(work[w : w + 9 * (nf + 1)], (nf + 1, 3, 3))
    w += 9 * (nf + 1)
    placed_com = work[w : w + 3]
    return frame_pos, frame_rot, joint_anchor, joint_axis, com_trunk, placed_pos, placed_rot, placed_com


@kernel()
def place(
    floats: np.ndarray,
    ints: np.ndarray,
    q: np.ndarray,
    support_frame: int,
    anchor_pos: np.ndarray,
    anchor_rot: np.ndarray,
    work: np.ndarray,
) -> None:
    """Forward kinematics at ``q`` (trunk frame), then the trunk placed so that frame
    ``support_frame`` sits on the anchor: rows of ``placed_pos`` / ``placed_rot`` (in ``work``) are
    the trunk and each frame in the plan frame, ``placed_com`` the centre of mass."""
    tree = unpacked(floats, ints)
    (parent, body_pos, body_quat, body_ipos, body_iquat, mass_share, joint_first, joint_kind) = tree[:8]
    (joint_pos, joint_axis_local, joint_q, joint_q0, robot_joint, frame_body, frame_pos_local, frame_quat) = tree[8:]
    frame_pos, frame_rot, joint_anchor, joint_axis, com_trunk, placed_pos, placed_rot, placed_com = work_views(
        work, ints[N_ROBOT_JOINTS], ints[N_FRAMES]
    )
    _forward(
        parent,
        body_pos,
        body_quat,
        body_ipos,
        body_iquat,
        mass_share,
        joint_first,
        joint_kind,
        joint_pos,
        joint_axis_local,
        joint_q,
        joint_q0,
        robot_joint,
        frame_body,
        frame_pos_local,
        frame_quat,
        q,
        frame_pos,
        frame_rot,
        joint_anchor,
        joint_axis,
        com_trunk,
    )
    # rot = anchor_rot @ sole_rot.T, pos = anchor_pos - rot @ sole_pos: trunk frame -> plan frame.
    rot = placed_rot[0]
    sole_rot, sole_pos = frame_rot[support_frame], frame_pos[support_frame]
    for i in range(3):
        for k in range(3):
            rot[i, k] = (
                anchor_rot[i, 0] * sole_rot[k, 0]
                + anchor_rot[i, 1] * sole_rot[k, 1]
                + anchor_rot[i, 2] * sole_rot[k, 2]
            )
    pos = placed_pos[0]
    for i in range(3):
        pos[i] = anchor_pos[i] - (rot[i, 0] * sole_pos[0] + rot[i, 1] * sole_pos[1] + rot[i, 2] * sole_pos[2])
    for i in range(3):
        placed_com[i] = pos[i] + rot[i, 0] * com_trunk[0] + rot[i, 1] * com_trunk[1] + rot[i, 2] * com_trunk[2]
    for f in range(frame_pos.shape[0]):
        out_pos, out_rot, fp, fr = placed_pos[f + 1], placed_rot[f + 1], frame_pos[f], frame_rot[f]
        for i in range(3):
            out_pos[i] = pos[i] + rot[i, 0] * fp[0] + rot[i, 1] * fp[1] + rot[i, 2] * fp[2]
            for k in range(3):
                out_rot[i, k] = rot[i, 0] * fr[0, k] + rot[i, 1] * fr[1, k] + rot[i, 2] * fr[2, k]


def _frozen_pose(pos: np.ndarray, rot: np.ndarray) -> Pose:
    """A Pose of read-only arrays made here (finite, well-shaped), without re-checking them."""
    pos.setflags(write=False)
    rot.setflags(write=False)
    return Pose._trusted(pos, rot)


class PlacedKinematics:
    """Forward kinematics of ``robot`` with the ``support`` sole placed at a given plan pose."""

    def __init__(self, robot: RobotModel) -> None:
        self.robot = robot
        frames: list[Frame] = [robot.feet[Side.LEFT].frame, robot.feet[Side.RIGHT].frame, robot.imu_frame]
        tree = KinematicTree.of(robot, frames)
        # The kernel takes the tree packed (two arrays, not 16) and its outputs as one buffer.
        self._floats, self._ints = tree.floats, tree.ints
        n, nf = robot.n_joints, len(frames)
        self._work = np.zeros(_work_size(n, nf))
        # Views of the kernel's work buffer (the same layout as work_views).
        views = np.split(self._work, np.cumsum([3 * nf, 9 * nf, 3 * n, 3 * n, 3, 3 * (nf + 1), 9 * (nf + 1)]))
        self._frame_pos = views[0].reshape(nf, 3)
        self._frame_rot = views[1].reshape(nf, 3, 3)
        self._pos = views[5].reshape(nf + 1, 3)  # the trunk and each frame, plan frame (rows: TRUNK, ...)
        self._rot = views[6].reshape(nf + 1, 3, 3)
        self._rot[TRUNK] = np.eye(3)
        self._com = views[7]
        self._trunk_pose: Pose | None = None

    def solve(self, q_rad: np.ndarray, support: Side, support_pose: Pose) -> None:
        """Pose the model: joints ``q_rad``, ``support`` sole at ``support_pose``."""
        place(*self.place_arguments(q_rad, support, support_pose))

    def place_arguments(self, q_rad: np.ndarray, support: Side, support_pose: Pose) -> tuple:
        """``place``'s arguments for this pose, for a kernel that places the model and goes on in the
        same call (the tipping estimator's); the readers below then read that call's results."""
        self._trunk_pose = None
        return (
            self._floats,
            self._ints,
            np.asarray(q_rad, dtype=float),
            SOLE_ROW[support] - 1,
            support_pose.pos_m,
            support_pose.rot,
            self._work,
        )

    def com_m(self) -> np.ndarray:
        """The robot's centre of mass (plan frame)."""
        return self._com.copy()

    def trunk_pose(self) -> Pose:
        if self._trunk_pose is None:
            self._trunk_pose = _frozen_pose(self._pos[TRUNK].copy(), self._rot[TRUNK].copy())
        return self._trunk_pose

    def trunk_rotation(self) -> np.ndarray:
        """The trunk's rotation (plan frame) at the last pose, a view of the work buffer (read it
        before the next ``solve``; do not write it)."""
        return self._rot[TRUNK]

    def sole_pose(self, side: Side) -> Pose:
        row = SOLE_ROW[side]
        return _frozen_pose(self._pos[row].copy(), self._rot[row].copy())

    def sole_position(self, side: Side) -> np.ndarray:
        """The sole's position (plan frame), a fresh array."""
        return self._pos[SOLE_ROW[side]].copy()

    def imu_rotation_in_trunk(self) -> np.ndarray:
        """The IMU frame's rotation relative to the trunk at the last ``solve`` (fixed for a frame
        on the trunk's body)."""
        return self._frame_rot[IMU - 1].copy()
