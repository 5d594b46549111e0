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
from robot_idle.robot.model import RobotModel


class AnchoredKinematics:
    """Forward kinematics of ``robot`` with one sole held at a given world pose."""

    def __init__(self, robot: RobotModel) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = mujoco.MjData(self.model)
        fq = robot.free_qpos_adr
        self.data.qpos[fq + 3] = 1.0
        self._trunk = robot.trunk_body_id

    def solve(self, q_rad: np.ndarray, support: Side, support_pose: Pose) -> None:
        """Pose the model: joints ``q_rad``, ``support`` sole at ``support_pose``."""
        r, m, d = self.robot, self.model, self.data
        fq = r.free_qpos_adr
        r.set_joint_positions(d, q_rad)
        d.qpos[fq : fq + 3] = 0.0
        d.qpos[fq + 3 : fq + 7] = [1.0, 0.0, 0.0, 0.0]
        mujoco.mj_kinematics(m, d)
        sole_pos, sole_rot = r.feet[support].frame.pose(d)
        # Base transform T such that T * sole = support_pose (the base is at the origin now).
        rot = support_pose.rot @ sole_rot.T
        pos = support_pose.pos_m - rot @ sole_pos
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, rot.flatten())
        d.qpos[fq : fq + 3] = pos
        d.qpos[fq + 3 : fq + 7] = quat
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)

    def frame_pose(self, key: str) -> Pose:
        pos, rot = self.robot.effector_frames[key].pose(self.data)
        return Pose(pos, rot)

    def sole_pose(self, side: Side) -> Pose:
        pos, rot = self.robot.feet[side].frame.pose(self.data)
        return Pose(pos, rot)

    def trunk_pose(self) -> Pose:
        d = self.data
        return Pose(d.xpos[self._trunk].copy(), d.xmat[self._trunk].reshape(3, 3).copy())

    def com_m(self) -> np.ndarray:
        return self.data.subtree_com[self._trunk].copy()
