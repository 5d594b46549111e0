"""The IK's compiled forward kinematics and Jacobians (robot/tree_kinematics.py) against
MuJoCo on random configurations, on the shipped robots and on the test robots (drafted by
``init``: URDF-like mirrored axes and turned feet, no arms, a waist joint, gears, linkages and
a passive sprung joint that the IK holds at its rest position).

Reference: mj_kinematics on an MjData with the trunk's free joint at the origin (the effector
frames, the joints' anchors, the centre of mass from the bodies' inertial frames) and
mj_jac/mj_jacSite/mj_jacBody for v_e - v_s(p_e) and w_e - w_s.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import mujoco
import numpy as np
import pytest

from robot_idle.cli import main
from robot_idle.geometry.side import Side
from robot_idle.pipeline.ik.effector_kinematics import EFFECTOR_NAMES, FOOT_OF_SIDE, TrunkKinematics
from robot_idle.robot.body_kinematics import mass_shares
from robot_idle.robot.model import RobotModel

TEST_ROBOTS = Path(__file__).resolve().parent / "data" / "robots"
ROUND_OFF = 1e-12


@pytest.fixture(scope="module")
def robots(tmp_path_factory: pytest.TempPathFactory) -> dict[str, RobotModel]:
    out = {name: RobotModel.load(name) for name in ("default", "tall")}
    for name in ("kid_unlimited", "legs_neck", "own_floor", "geared"):
        folder = tmp_path_factory.mktemp(name)
        shutil.copy(TEST_ROBOTS / name / "robot.xml", folder / "robot.xml")
        assert main(["init", str(folder / "robot.xml")]) == 0
        out[name] = RobotModel.load(folder / "robot.yaml")
    return out


class MujocoReference:
    """What TrunkKinematics computed through MuJoCo's own functions."""

    def __init__(self, robot: RobotModel) -> None:
        self.robot, self.model = robot, robot.model
        self.data = mujoco.MjData(self.model)
        free = robot.free_qpos_adr
        self.data.qpos[free : free + 7] = (0, 0, 0, 1, 0, 0, 0)
        self.frames = [robot.effector_frames[name] for name in EFFECTOR_NAMES]

    def pose(self, frame, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        if int(frame.kind) == int(mujoco.mjtObj.mjOBJ_SITE):
            return data.site_xpos[frame.id].copy(), data.site_xmat[frame.id].reshape(3, 3).copy()
        return data.xpos[frame.id].copy(), data.xmat[frame.id].reshape(3, 3).copy()

    def forward(self, q: np.ndarray):
        self.data.qpos[self.robot.qpos_adr] = q
        mujoco.mj_kinematics(self.model, self.data)
        poses = [self.pose(f, self.data) for f in self.frames]
        ids = self.robot.joint_ids
        com = mass_shares(self.robot) @ self.data.xipos
        return poses, self.data.xanchor[ids].copy(), com

    def relative_jacobians(self, support: Side) -> np.ndarray:
        model, data = self.model, self.data
        mujoco.mj_comPos(model, data)
        support_frame = self.robot.effector_frames[FOOT_OF_SIDE[support]]
        support_body = support_frame.body_id(model)
        nv = model.nv
        out = np.zeros((len(EFFECTOR_NAMES), 6, nv))
        support_rot = np.zeros((3, nv))
        mujoco.mj_jacBody(model, data, None, support_rot, support_body)
        for row, frame in enumerate(self.frames):
            jacp, jacr = np.zeros((3, nv)), np.zeros((3, nv))
            if int(frame.kind) == int(mujoco.mjtObj.mjOBJ_SITE):
                mujoco.mj_jacSite(model, data, jacp, jacr, frame.id)
            else:
                mujoco.mj_jacBody(model, data, jacp, jacr, frame.id)
            point = self.pose(frame, data)[0]
            support_lin = np.zeros((3, nv))
            mujoco.mj_jac(model, data, support_lin, None, point, support_body)
            out[row, :3] = jacp - support_lin
            out[row, 3:] = jacr - support_rot
        return out[:, :, self.robot.dof_adr]


@pytest.mark.parametrize("name", ["default", "tall", "kid_unlimited", "legs_neck", "own_floor", "geared"])
def test_compiled_kinematics_equal_mujocos(robots: dict[str, RobotModel], name: str) -> None:
    robot = robots[name]
    kin, reference = TrunkKinematics(robot), MujocoReference(robot)
    lower, upper = np.asarray(robot.lower_rad), np.asarray(robot.upper_rad)
    rng = np.random.default_rng(11)
    spread = 0.0
    for k in range(40):
        q = (
            np.asarray(robot.stance_rad, dtype=float)
            if k == 0
            else lower + (upper - lower) * rng.uniform(size=lower.size)
        )
        frames = kin.update(q)
        poses, anchors, com = reference.forward(q)  # the axes: through the Jacobians
        for row, (pos, rot) in enumerate(poses):
            assert np.abs(frames.pos_m[row] - pos).max() < ROUND_OFF, EFFECTOR_NAMES[row]
            assert np.abs(frames.rot[row] - rot).max() < ROUND_OFF, EFFECTOR_NAMES[row]
        assert np.abs(kin.joint_anchors() - anchors).max() < ROUND_OFF
        assert np.abs(frames.com_m - com).max() < ROUND_OFF
        for support in Side:
            expected = reference.relative_jacobians(support)
            assert np.abs(kin.relative_jacobians(support) - expected).max() < ROUND_OFF
        spread = max(spread, float(np.abs(frames.pos_m - poses[0][0]).max()))
    assert spread > 0.05  # the configurations moved the frames: the comparison is not of a rest pose
