"""The IK's base sole, lifted by a recovery's rocking, levelled in pitch before it comes down again.

Traced on sim/tall (sideways two-step, 90 deg, 3.25 N s, seed 3, commit 4d4d7ed; docs/balance.md "The base sole
levelled in the air"): the second step's foot lands at 6.9 x the body's weight and throws the body back, so the
sole that carried that step, still the IK's base, rises 27 mm. Its leg's pitch servos trail their goals through
the crouch's return (knee 0.13 rad more bent than asked, ankle 0.07 rad the other way), and the sole hangs 0.08 rad
toe up. It comes down on its heel corner at 3.9 x the weight, and while it rolls flat the body turns 0.05 rad
about that corner, which carries the sole's centre 3.05 mm: the slip after the recovery. Every sideways push on
sim/tall that slipped 3 mm or more (seeds 1-9) came down so, toe up by 0.08-0.09 rad.

The base sole's tilt is what the IMU-tipped estimate measures (``TippedBodyState.level_rot``: plan to level,
the base sole's tilt seen by the IMU against the encoders), and that the base is in the air is the other sole,
on the ground, read below the base's ground (``other_sole_m`` under ``up_m``). While so, the base leg's ankle
pitch goal is turned by ``gain`` x the pitch that would level that sole. The IK cannot do it: it holds its base
sole at the plan pose and places everything else from there. Nothing here names a joint: the ankle is the first
pitch hinge up from the sole (robot/leg_hinges.py), its axis sign read from the model.
"""

from __future__ import annotations

import mujoco
import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.rotations import rotation_log
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.placement import heading_of
from robot_idle.pipeline.control.stance_kinematics import StanceKinematics
from robot_idle.pipeline.control.tipped_state import TippedBodyState
from robot_idle.pipeline.estimate import BodyState
from robot_idle.robot.leg_hinges import pitch_hinges
from robot_idle.robot.model import RobotModel

_LATERAL = np.array([0.0, 1.0, 0.0])


class AirborneBase:
    """The base leg's ankle pitch goal offset that levels the base sole while the rocking holds it in the air."""

    def __init__(self, ankles: dict[Side, tuple[int, float]], gain: float, up_m: float) -> None:
        self._ankles = ankles  # per side: the ankle pitch joint (the stack's order) and its axis' sign along +y
        self._gain = gain
        self._up_m = up_m

    @staticmethod
    def of(robot: RobotModel, nominal: NominalBody, gain: float, up_m: float) -> AirborneBase | None:
        """For ``robot`` (its ankles read at the stance ``nominal``); None with ``gain`` 0 or no ankle pitch hinge."""
        if gain <= 0.0:
            return None
        data: mujoco.MjData = StanceKinematics.of(robot, nominal).data
        ankles: dict[Side, tuple[int, float]] = {}
        for side in Side:
            hinges = pitch_hinges(robot, robot.model, data, side)
            if not hinges:
                return None
            joint = robot.joint_ids[hinges[0]]
            ankles[side] = (hinges[0], float(np.sign(float(np.dot(data.xaxis[joint], _LATERAL)))))
        return AirborneBase(ankles, gain, up_m)

    def base_up(self, state: BodyState) -> bool:
        """The base sole is in the air by the encoders and IMU: the other sole reads more than ``up_m`` below it."""
        return isinstance(state, TippedBodyState) and float(state.other_sole_m[2]) < -self._up_m

    def offset(self, q_rad: np.ndarray, state: BodyState, base: Side, base_pose: Pose) -> np.ndarray:
        """``q_rad`` with the base leg's ankle pitch turned to level the base sole, while that sole is in the air."""
        if not isinstance(state, TippedBodyState) or not self.base_up(state):
            return q_rad
        lateral = heading_of(base_pose.rot)[:, 1]
        pitch = float(rotation_log(state.level_rot.T) @ lateral)  # the turn about the sole's lateral axis to level
        joint, sign = self._ankles[base]
        out = q_rad.copy()
        out[joint] += self._gain * sign * pitch
        return out
