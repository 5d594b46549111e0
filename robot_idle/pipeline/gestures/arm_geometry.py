"""Where each hand is relative to its shoulder at the stance, and which joints turn the head, for GestureLimits.

Found from the model alone, for any robot: the shoulder is the first joint of the
branch that leads to that hand only (below the lowest body both hands hang from), so
a waist or a torso in between does not count as a shoulder.
"""

from __future__ import annotations

import numpy as np

from robot_idle.errors import ModelError
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.robot.body_kinematics import AnchoredKinematics
from robot_idle.robot.model import RobotModel

_Triple = tuple[float, float, float]


def _ancestors(model: object, body: int) -> list[int]:
    chain = [body]
    while body != 0:
        body = int(model.body_parentid[body])  # type: ignore[attr-defined]
        chain.append(body)
    return chain


def shoulder_to_hand_at_stance(robot: RobotModel) -> tuple[_Triple | None, _Triple | None]:
    """Left and right hand minus shoulder, in the pelvis frame, with the robot in its stance
    (None for a hand the robot does not have)."""
    model = robot.model
    kin = AnchoredKinematics(robot)
    kin.solve(robot.stance_rad, Side.LEFT, Pose.identity())
    pelvis = kin.frame_pose("pelvis")
    keys = [key for key in ("left_hand", "right_hand") if key in robot.present_effectors]
    frames = {key: robot.effector_frames[key] for key in keys}
    chains = {key: _ancestors(model, frame.body_id(model)) for key, frame in frames.items()}
    # The arms part below the lowest body both hang from; with one arm, below the trunk.
    common = set(_ancestors(model, robot.trunk_body_id))
    if len(chains) == 2:
        common = set(chains["left_hand"]) & set(chains["right_hand"])
    vectors: dict[str, _Triple] = {}
    for key, chain in chains.items():
        below = [b for b in chain if b not in common]  # hand ... shoulder-side body
        with_joint = [b for b in below if int(model.body_jntnum[b]) > 0]
        if not with_joint:
            raise ModelError(f"effectors.{key}: no joint between the hand and the trunk (an arm needs one)")
        shoulder_body = with_joint[-1]
        shoulder = kin.data.xanchor[int(model.body_jntadr[shoulder_body])]
        hand = frames[key].pose(kin.data)[0]
        vector = pelvis.rot.T @ (hand - shoulder)
        if np.linalg.norm(vector) < 1e-6:
            raise ModelError(f"effectors.{key}: the hand frame sits on its shoulder joint; arm gestures need an arm")
        vectors[key] = (float(vector[0]), float(vector[1]), float(vector[2]))
    return vectors.get("left_hand"), vectors.get("right_hand")


def neck_joints(robot: RobotModel) -> tuple[int, ...]:
    """Indices (in the robot's joint order) of the joints between the trunk and the head frame,
    none for a robot without a head."""
    if "head" not in robot.present_effectors:
        return ()
    model = robot.model
    chain = _ancestors(model, robot.effector_frames["head"].body_id(model))
    above_trunk = chain[: chain.index(robot.trunk_body_id)] if robot.trunk_body_id in chain else chain
    bodies = set(above_trunk)
    return tuple(i for i, j in enumerate(robot.joint_ids) if int(model.jnt_bodyid[j]) in bodies)
