"""Foot-anchored kinematics for the estimator, with one forward-kinematics pass per tick.

The model is posed with its trunk at the origin; the one rigid transform that puts the support
sole on its plan pose then moves whatever the estimator reads (the centre of mass, the trunk,
the other sole) into the plan frame. The same quantities as posing the model in the world
first (robot_idle/robot/body_kinematics.py, which does forward kinematics twice), equal up to
rounding.
"""

from __future__ import annotations

import mujoco
import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.robot.body_kinematics import mass_shares
from robot_idle.robot.model import Frame, RobotModel


def _frozen_pose(pos: np.ndarray, rot: np.ndarray) -> Pose:
    """A Pose of read-only arrays made here (finite, well-shaped), without re-checking them."""
    pos.setflags(write=False)
    rot.setflags(write=False)
    return Pose._trusted(pos, rot)


class PlacedKinematics:
    """Forward kinematics of ``robot`` with the ``support`` sole placed at a given plan pose."""

    def __init__(self, robot: RobotModel) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = mujoco.MjData(self.model)
        fq = robot.free_qpos_adr
        self.data.qpos[fq : fq + 3] = 0.0
        self.data.qpos[fq + 3 : fq + 7] = (1.0, 0.0, 0.0, 0.0)  # the trunk at the origin, for good
        self._qpos_adr = np.asarray(robot.qpos_adr)
        trunk = robot.trunk_body_id
        # Views into the data (trunk frame), resolved once.
        self._trunk_pos = self.data.xpos[trunk]
        self._trunk_rot = self.data.xmat[trunk].reshape(3, 3)
        self._soles = {side: self._frame_views(robot.feet[side].frame) for side in Side}
        self._mass_share = mass_shares(robot)
        self._rot = np.eye(3)  # trunk frame -> plan frame, from the last solve
        self._pos = np.zeros(3)
        self._trunk_pose: Pose | None = None

    def _frame_views(self, frame: Frame) -> tuple[np.ndarray, np.ndarray]:
        d = self.data
        if int(frame.kind) == int(mujoco.mjtObj.mjOBJ_SITE):
            return d.site_xpos[frame.id], d.site_xmat[frame.id].reshape(3, 3)
        return d.xpos[frame.id], d.xmat[frame.id].reshape(3, 3)

    def solve(self, q_rad: np.ndarray, support: Side, support_pose: Pose) -> None:
        """Pose the model: joints ``q_rad``, ``support`` sole at ``support_pose``."""
        self.data.qpos[self._qpos_adr] = q_rad
        mujoco.mj_kinematics(self.model, self.data)
        sole_pos, sole_rot = self._soles[support]
        self._rot = support_pose.rot @ sole_rot.T
        self._pos = support_pose.pos_m - self._rot @ sole_pos
        self._trunk_pose = None

    def com_m(self) -> np.ndarray:
        """The robot's centre of mass (plan frame)."""
        return self._rot @ (self._mass_share @ self.data.xipos) + self._pos

    def trunk_pose(self) -> Pose:
        if self._trunk_pose is None:
            self._trunk_pose = _frozen_pose(self._rot @ self._trunk_pos + self._pos, self._rot @ self._trunk_rot)
        return self._trunk_pose

    def sole_pose(self, side: Side) -> Pose:
        pos, rot = self._soles[side]
        return _frozen_pose(self._rot @ pos + self._pos, self._rot @ rot)

    def rotation_in_trunk(self, frame: Frame) -> np.ndarray:
        """A frame's rotation relative to the trunk (fixed for a frame on the trunk's body)."""
        _, rot = frame.pose(self.data)
        return self._trunk_rot.T @ rot
