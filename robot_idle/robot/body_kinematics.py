"""Foot-anchored forward kinematics on a private MjData: where the body is, given joint angles.

The stack never asks the simulator where the robot is. Like a real robot it places its
kinematic model so that the support sole sits where the plan says it is, and reads the
trunk, the centre of mass and the other effectors off that model.
"""

from __future__ import annotations

import mujoco
import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.robot.model import Frame, RobotModel


def _frozen_pose(pos: np.ndarray, rot: np.ndarray) -> Pose:
    """A Pose of read-only copies of MuJoCo's (finite, well-shaped) arrays, without re-checking them."""
    pos, rot = pos.copy(), rot.copy()
    pos.setflags(write=False)
    rot.setflags(write=False)
    return Pose._trusted(pos, rot)


def mass_shares(robot: RobotModel) -> np.ndarray:
    """(nbody,) each body's share of the robot's mass (zero outside the robot): the centre of
    mass is ``mass_shares(robot) @ data.xipos``, from forward kinematics alone."""
    model, trunk = robot.model, robot.trunk_body_id
    share = np.zeros(model.nbody)
    for body in range(model.nbody):
        b = body
        while b > 0 and b != trunk:
            b = int(model.body_parentid[b])
        if b == trunk:
            share[body] = model.body_mass[body]
    return share / share.sum()


class AnchoredKinematics:
    """Forward kinematics of ``robot`` with one sole held at a given world pose."""

    def __init__(self, robot: RobotModel) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = mujoco.MjData(self.model)
        fq = robot.free_qpos_adr
        self.data.qpos[fq + 3] = 1.0
        self._trunk = robot.trunk_body_id
        # Resolved once (this runs twice a tick): views of the free joint's qpos, the joints'
        # addresses, and each sole's position and rotation in the data.
        self._base_pos = self.data.qpos[fq : fq + 3]
        self._base_quat = self.data.qpos[fq + 3 : fq + 7]
        self._identity_quat = np.array([1.0, 0.0, 0.0, 0.0])
        self._qpos_adr = np.asarray(robot.qpos_adr)
        self._quat = np.zeros(4)
        self._soles = {side: self._frame_views(robot.feet[side].frame) for side in Side}

    def _frame_views(self, frame: Frame) -> tuple[np.ndarray, np.ndarray]:
        d = self.data
        if int(frame.kind) == int(mujoco.mjtObj.mjOBJ_SITE):
            return d.site_xpos[frame.id], d.site_xmat[frame.id].reshape(3, 3)
        return d.xpos[frame.id], d.xmat[frame.id].reshape(3, 3)

    def solve(self, q_rad: np.ndarray, support: Side, support_pose: Pose) -> None:
        """Pose the model: joints ``q_rad``, ``support`` sole at ``support_pose``."""
        m, d = self.model, self.data
        d.qpos[self._qpos_adr] = q_rad
        self._base_pos[:] = 0.0
        self._base_quat[:] = self._identity_quat
        mujoco.mj_kinematics(m, d)
        sole_pos, sole_rot = self._soles[support]  # views, read before the data changes again
        # Base transform T such that T * sole = support_pose (the base is at the origin now).
        rot = support_pose.rot @ sole_rot.T
        pos = support_pose.pos_m - rot @ sole_pos
        quat = self._quat
        mujoco.mju_mat2Quat(quat, rot.reshape(9))
        self._base_pos[:] = pos
        self._base_quat[:] = quat
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)

    def frame_pose(self, key: str) -> Pose:
        pos, rot = self.robot.effector_frames[key].pose(self.data)
        return Pose(pos, rot)

    def sole_pose(self, side: Side) -> Pose:
        pos, rot = self._soles[side]
        return _frozen_pose(pos, rot)

    def trunk_pose(self) -> Pose:
        d = self.data
        return _frozen_pose(d.xpos[self._trunk], d.xmat[self._trunk].reshape(3, 3))

    def com_m(self) -> np.ndarray:
        return self.data.subtree_com[self._trunk].copy()
