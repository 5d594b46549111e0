"""The bus's servos seen in joint space: goals through the transmission, positions back.

The loop, the IK and the safety filter work on the robot's kinematic joints; a servo behind a
gear, a linkage or a differential turns by ``servo = M @ q + b`` (robot/transmission.py, read
from the MJCF). On the bus each joint's channel is its own servo, in servo radians, bounded by
the servo's range over the joint limits (``RobotModel.servo_lower_rad``/``servo_upper_rad``),
so no goal tick ever leaves it. Joint targets become servo goals here, and present positions
and velocities become joint ones again. A direct-drive robot passes through untouched.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robot_idle.robot.model import RobotModel
from robot_idle.robot.transmission import Transmission


@dataclass(frozen=True)
class JointSpace:
    """Joint radians <-> the servo radians of each joint's channel."""

    transmission: Transmission
    joint_lower_rad: np.ndarray
    joint_upper_rad: np.ndarray
    servo_lower_rad: np.ndarray
    servo_upper_rad: np.ndarray
    #: How far inside its limits a joint of a differential is held, so that rounding each of
    #: its servos to a whole tick cannot carry the joint past a limit (0 for a joint with a
    #: servo of its own: its tick is rounded inward already).
    margin_rad: np.ndarray

    @classmethod
    def direct(cls, lower_rad: np.ndarray, upper_rad: np.ndarray) -> JointSpace:
        """One servo per joint, 1:1."""
        n = len(lower_rad)
        lower, upper = np.asarray(lower_rad, dtype=float), np.asarray(upper_rad, dtype=float)
        return cls(Transmission(np.eye(n), np.zeros(n)), lower, upper, lower, upper, np.zeros(n))

    @classmethod
    def of_robot(cls, robot: RobotModel) -> JointSpace:
        """The robot's transmission, limits and servo ticks (the servos fitted, where a hardware file says)."""
        if robot.one_to_one:
            return cls.direct(robot.lower_rad, robot.upper_rad)
        matrix = robot.transmission.matrix
        inverse = np.linalg.inv(matrix)
        half_tick = np.array([0.5 * s.rad_per_tick for s in robot.servo_models])
        coupled = np.count_nonzero(np.abs(inverse) > 1e-12, axis=1) > 1
        margin = np.where(coupled, np.abs(inverse) @ half_tick, 0.0)
        return cls(
            robot.transmission,
            robot.lower_rad.copy(),
            robot.upper_rad.copy(),
            robot.servo_lower_rad.copy(),
            robot.servo_upper_rad.copy(),
            margin,
        )

    @property
    def identity(self) -> bool:
        return self.transmission.identity

    def servo_goals(self, q_rad: np.ndarray) -> np.ndarray:
        """The servo angles that put the joints at ``q_rad`` (held inside the joint limits)."""
        if self.identity:
            return q_rad
        q = np.clip(q_rad, self.joint_lower_rad + self.margin_rad, self.joint_upper_rad - self.margin_rad)
        return np.clip(self.transmission.servo_of(q), self.servo_lower_rad, self.servo_upper_rad)

    def joints(self, servo_rad: np.ndarray) -> np.ndarray:
        """The joint angles the servos' angles make."""
        return servo_rad if self.identity else self.transmission.joints_of(servo_rad)

    def joint_velocities(self, servo_rad_s: np.ndarray) -> np.ndarray:
        return servo_rad_s if self.identity else self.transmission.joint_velocity_of(servo_rad_s)
