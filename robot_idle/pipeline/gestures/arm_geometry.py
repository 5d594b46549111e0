"""Where each hand is relative to its shoulder at the stance, for GestureLimits.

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


def shoulder_to_hand_at_stance(robot: RobotModel) -> tuple[_Triple, _Triple]:
    """Left and right hand minus shoulder, in the pelvis frame, with the robot in its stance."""
    model = robot.model
    kin = AnchoredKinematics(robot)
    kin.solve(robot.stance_rad, Side.LEFT, Pose.identity())
    pelvis = kin.frame_pose("pelvis")
    frames = {key: robot.effector_frames[key] for key in ("left_hand", "right_hand")}
    chains = {key: _ancestors(model, frame.body_id(model)) for key, frame in frames.items()}
    common = set(chains["left_hand"]) & set(chains["right_hand"])
    vectors = []
    for key, chain in chains.items():
        below = [b for b in chain if b not in common]  # hand ... shoulder-side body
        with_joint = [b for b in below if int(model.body_jntnum[b]) > 0]
        if not with_joint:
            raise ModelError(f"effectors.{key}: no joint between the hand and the body both hands hang from")
        shoulder_body = with_joint[-1]
        shoulder = kin.data.xanchor[int(model.body_jntadr[shoulder_body])]
        hand = frames[key].pose(kin.data)[0]
        vector = pelvis.rot.T @ (hand - shoulder)
        vectors.append((float(vector[0]), float(vector[1]), float(vector[2])))
    if any(np.linalg.norm(v) < 1e-6 for v in vectors):
        raise ModelError("effectors: a hand frame sits on its shoulder joint; arm gestures need an arm")
    return vectors[0], vectors[1]
