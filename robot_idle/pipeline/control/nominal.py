"""The nominal body: where every effector is in the robot's stance, feet flat on level ground.

It is the plan frame's origin: the soles at z = 0, midway between them at x = y = 0, the
trunk's heading along +x. Hands and gaze are kept relative to the pelvis, so gestures and
the controller can move the pelvis and the hands follow.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.footsteps import halfway_yaw, yaw_matrix
from robot_idle.robot.body_kinematics import AnchoredKinematics
from robot_idle.robot.model import RobotModel


@dataclass(frozen=True)
class NominalBody:
    feet: dict[Side, Pose]
    pelvis: Pose
    left_hand_in_pelvis_m: np.ndarray
    right_hand_in_pelvis_m: np.ndarray
    gaze_in_pelvis: np.ndarray  # unit line of sight in the pelvis frame
    com_m: np.ndarray
    head_pos_m: np.ndarray  # the gaze frame's origin: about the robot's eye height

    @staticmethod
    def of(robot: RobotModel) -> NominalBody:
        kin = AnchoredKinematics(robot)
        kin.solve(robot.stance_rad, Side.LEFT, Pose.identity())
        left, right = kin.sole_pose(Side.LEFT), kin.sole_pose(Side.RIGHT)
        # Re-anchor so the soles' midpoint is the origin and the left sole stays level.
        mid = 0.5 * (left.pos_m + right.pos_m)
        shift = np.array([mid[0], mid[1], 0.0])
        kin.solve(robot.stance_rad, Side.LEFT, Pose(left.pos_m - shift, np.eye(3)))
        pelvis = kin.frame_pose("pelvis")
        rot_t = pelvis.rot.T

        def in_pelvis(key: str) -> np.ndarray:
            return rot_t @ (kin.frame_pose(key).pos_m - pelvis.pos_m)

        head = kin.frame_pose("head")
        return NominalBody(
            feet={side: kin.sole_pose(side) for side in Side},
            pelvis=pelvis,
            left_hand_in_pelvis_m=in_pelvis("left_hand"),
            right_hand_in_pelvis_m=in_pelvis("right_hand"),
            gaze_in_pelvis=rot_t @ head.rot[:, 0],
            com_m=kin.com_m(),
            head_pos_m=head.pos_m.copy(),
        )


def standing_on(origin: NominalBody, feet: dict[Side, Pose]) -> NominalBody:
    """``origin`` (the robot's nominal body, in the plan frame's origin) moved onto ``feet``: turned to the heading
    halfway between theirs, its middle between them, on their mean height."""
    left, right = feet[Side.LEFT], feet[Side.RIGHT]
    rot = yaw_matrix(halfway_yaw(left, right))
    mid = 0.5 * (left.pos_m[:2] + right.pos_m[:2])
    ground_z = 0.5 * float(left.pos_m[2] + right.pos_m[2])

    def moved(p: np.ndarray) -> np.ndarray:
        q = rot @ np.array([p[0], p[1], p[2]])
        return np.array([q[0] + mid[0], q[1] + mid[1], q[2] + ground_z])

    return NominalBody(
        feet=dict(feet),
        pelvis=Pose(moved(origin.pelvis.pos_m), rot @ origin.pelvis.rot),
        left_hand_in_pelvis_m=origin.left_hand_in_pelvis_m,
        right_hand_in_pelvis_m=origin.right_hand_in_pelvis_m,
        gaze_in_pelvis=origin.gaze_in_pelvis,
        com_m=moved(origin.com_m),
        head_pos_m=moved(origin.head_pos_m),
    )
