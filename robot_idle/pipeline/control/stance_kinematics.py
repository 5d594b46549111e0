"""The robot at its stance, as the controller's scales read it once: the kinematics and each leg's joints.

BodyScale, TrunkInertia and the crossing-step check measure the legs in the same pose (the stance, the left sole
at its nominal place) and walk the same chains; this is that one set-up.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import mujoco

from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.robot.body_kinematics import AnchoredKinematics
from robot_idle.robot.model import RobotModel


@dataclass(frozen=True)
class StanceKinematics:
    data: mujoco.MjData  # the stance's kinematics, the left sole at its nominal pose
    joint_index: dict[int, int]  # a MuJoCo joint id of the robot's own joints -> its index in robot.joint_ids
    leg_bodies: dict[Side, tuple[int, ...]]  # each sole's body and its parents up to the trunk's child, sole first

    @staticmethod
    def of(robot: RobotModel, nominal: NominalBody) -> StanceKinematics:
        kin = AnchoredKinematics(robot)
        kin.solve(robot.stance_rad, Side.LEFT, nominal.feet[Side.LEFT])
        model = robot.model
        legs: dict[Side, tuple[int, ...]] = {}
        for side in Side:
            body = robot.feet[side].frame.body_id(model)
            path: list[int] = []
            while body != robot.trunk_body_id and body > 0:
                path.append(body)
                body = int(model.body_parentid[body])
            legs[side] = tuple(path)
        return StanceKinematics(kin.data, {int(j): i for i, j in enumerate(robot.joint_ids)}, legs)

    def joints_on(self, model: mujoco.MjModel, bodies: Iterable[int]) -> list[int]:
        """The robot's own joints (MuJoCo ids) on ``bodies``, in their order, each body's in model order."""
        joints: list[int] = []
        for b in bodies:
            start, count = int(model.body_jntadr[b]), int(model.body_jntnum[b])
            joints.extend(j for j in range(start, start + count) if j in self.joint_index)
        return joints

    def leg_joints(self, model: mujoco.MjModel, side: Side) -> list[int]:
        """The leg's joints from the sole up: the last is the one nearest the trunk (the hip)."""
        return self.joints_on(model, self.leg_bodies[side])
