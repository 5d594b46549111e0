"""Frames as a body plus an offset: the same pose as a site at that place, without editing the MJCF."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import yaml

from robot_idle.geometry.side import Side
from robot_idle.robot.model import RobotModel
from robot_idle.simulation.mujoco_backend import MujocoSim

REPO = Path(__file__).resolve().parents[1]


def _default_with_body_frames(tmp_path: Path) -> Path:
    """The default robot with its left sole and head given as bodies plus offsets (the sites' own poses)."""
    data = yaml.safe_load((REPO / "sim/default/robot.yaml").read_text())
    data["mjcf"] = str(REPO / "sim/default/humanoid.xml")
    sole = {"body": "l_foot", "pos_m": [0.008, 0.004, -0.03]}
    data["feet"]["left"] = {**sole, "length_m": 0.10, "width_m": 0.064}
    data["effectors"]["left_foot"] = sole
    # A quarter turn about z, undone by the frame's own rotation: the frame must still look along +x
    # of the head body turned by the offset rotation.
    half = float(np.sqrt(0.5))
    data["effectors"]["head"] = {"body": "head", "pos_m": [0.03, 0.0, 0.035], "quat_wxyz": [half, 0.0, 0.0, half]}
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))  # joint order is the stack's order
    return path


def test_body_frame_with_offset_matches_the_site_it_replaces(tmp_path: Path, default_robot: RobotModel) -> None:
    robot = RobotModel.load(_default_with_body_frames(tmp_path))
    q = default_robot.stance_rad + 0.1  # any pose: the frames ride on their bodies
    ref, new = mujoco.MjData(default_robot.model), mujoco.MjData(robot.model)
    default_robot.set_joint_positions(ref, q)
    robot.set_joint_positions(new, q)
    mujoco.mj_kinematics(default_robot.model, ref)
    mujoco.mj_kinematics(robot.model, new)
    pos_ref, rot_ref = default_robot.feet[Side.LEFT].frame.pose(ref)
    pos_new, rot_new = robot.feet[Side.LEFT].frame.pose(new)
    assert np.allclose(pos_ref, pos_new, atol=1e-9) and np.allclose(rot_ref, rot_new, atol=1e-9)
    head_ref, head_rot_ref = default_robot.effector_frames["head"].pose(ref)
    head_new, head_rot_new = robot.effector_frames["head"].pose(new)
    assert np.allclose(head_ref, head_new, atol=1e-9)
    # Rotated a quarter turn about the head's z: the new x axis is the site's y axis.
    assert np.allclose(head_rot_new[:, 0], head_rot_ref[:, 1], atol=1e-6)


def test_simulated_model_carries_the_frames(tmp_path: Path) -> None:
    robot = RobotModel.load(_default_with_body_frames(tmp_path))
    sim = MujocoSim(robot)
    pos, rot = sim.robot.feet[Side.LEFT].frame.pose(sim.data)
    assert abs(pos[2]) < 1e-6 and rot[2, 2] > 0.9999  # placed on the ground by the body frame
    assert "robot_idle/feet.left" in sim.scene.xml  # the composed model (saved with recordings) has it too
