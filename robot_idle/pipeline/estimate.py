"""BodyState from what the robot senses: joint encoders and the IMU.

The centre of mass comes from foot-anchored kinematics (the support sole is where the
plan put it; one forward-kinematics pass, estimate_kinematics.py); the trunk's tilt comes
from the IMU where there is one. Their difference is the support foot tipping, which
kinematics alone cannot see.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.estimate_kinematics import PlacedKinematics
from robot_idle.robot.model import RobotModel
from robot_idle.runtime.measured import Measured

GRAVITY_M_S2 = 9.81
FALLEN_TILT_RAD = math.radians(45.0)


@dataclass(frozen=True)
class BodyState:
    """The robot's state in the plan frame (ground-fixed, support sole anchored)."""

    t_s: float
    support: Side
    com_m: np.ndarray
    com_vel_m_s: np.ndarray
    capture_point_m: np.ndarray  # (2,) instantaneous capture point on the ground
    omega_rad_s: float  # LIPM natural frequency sqrt(g / z_com)
    trunk_tilt_rad: float  # from the IMU when present, else from kinematics
    kinematic_tilt_rad: float
    fallen: bool
    other_sole_m: np.ndarray | None = None  # where the non-support sole is, from the joint encoders
    # The trunk's heading from the IMU less the one kinematics gives with the support sole at its plan pose (rad,
    # zero at the first reading): how far the soles have turned on the ground away from the plan, which the
    # encoders cannot see (a sole pivoting on its edge, a foot set down turned off its aim). 0 without an IMU.
    heading_slip_rad: float = 0.0


class Estimator:
    """Turns Measured into BodyState, with the support sole anchored at its plan pose."""

    def __init__(self, robot: RobotModel, com_velocity_cutoff_hz: float = 12.0) -> None:
        self.robot = robot
        self.kinematics = PlacedKinematics(robot)
        self._cutoff_hz = com_velocity_cutoff_hz
        self._imu_in_trunk: np.ndarray | None = None
        self._imu_up_row: list[float] = [0.0, 0.0, 1.0]
        self._imu_forward_row: list[float] = [1.0, 0.0, 0.0]
        self._heading_offset: float | None = None  # the IMU's heading reference against the plan frame's
        self._last_com: np.ndarray | None = None
        self._last_t = 0.0
        self._com_vel = np.zeros(3)

    def reset(self) -> None:
        self._last_com = None
        self._com_vel = np.zeros(3)

    def update(self, measured: Measured, support: Side, support_pose: Pose) -> BodyState:
        com, kin_tilt, tilt, heading_slip = self.observe(measured, support, support_pose)
        if self._last_com is not None and measured.t_s > self._last_t:
            dt = measured.t_s - self._last_t
            raw = (com - self._last_com) / dt
            alpha = 1.0 - math.exp(-2.0 * math.pi * self._cutoff_hz * dt)
            self._com_vel = self._com_vel + alpha * (raw - self._com_vel)
        self._last_com = com
        self._last_t = measured.t_s
        height = max(1e-3, float(com[2] - support_pose.pos_m[2]))
        omega = math.sqrt(GRAVITY_M_S2 / height)
        capture = com[:2] + self._com_vel[:2] / omega
        # Straight into the instance (what the frozen dataclass's __init__ ends up doing, without
        # ten object.__setattr__ calls): this runs every tick.
        state = object.__new__(BodyState)
        state.__dict__.update(
            t_s=measured.t_s,
            support=support,
            com_m=com,
            com_vel_m_s=self._com_vel.copy(),
            capture_point_m=capture,
            omega_rad_s=omega,
            trunk_tilt_rad=tilt,
            kinematic_tilt_rad=kin_tilt,
            fallen=tilt > FALLEN_TILT_RAD,
            other_sole_m=self.kinematics.sole_position(support.other),
            heading_slip_rad=heading_slip,
        )
        return state

    def observe(self, measured: Measured, support: Side, support_pose: Pose) -> tuple[np.ndarray, float, float, float]:
        """Pose the kinematics on ``measured`` and read what this tick alone says: the centre of mass
        (plan frame, a fresh array), the kinematic and the sensed trunk tilt, the heading slip.
        ``update`` adds the filtered velocity (a subclass that filters another point skips it)."""
        kin = self.kinematics
        kin.solve(measured.q_rad, support, support_pose)
        if measured.imu is not None and self._imu_in_trunk is None:
            self._mount_imu()
        return (kin.com_m(), *self.tilts(measured))

    def _mount_imu(self) -> None:
        """Read the IMU's mount (its rotation in the trunk) from the posed kinematics, once."""
        self._imu_in_trunk = self.kinematics.imu_rotation_in_trunk()
        self._imu_up_row = self._imu_in_trunk[2].tolist()
        self._imu_forward_row = self._imu_in_trunk[0].tolist()

    def tilts(self, measured: Measured) -> tuple[float, float, float]:
        """From the posed kinematics and ``measured``'s IMU (its mount read): the kinematic and the
        sensed trunk tilt, the heading slip."""
        # The trunk rotation's entries as plain floats (the same values; numpy scalars cost more per operation).
        trunk_rot = self.kinematics.trunk_rotation().tolist()
        kin_tilt = math.acos(max(-1.0, min(1.0, trunk_rot[2][2])))
        if measured.imu is None:
            return kin_tilt, kin_tilt, 0.0
        # The trunk's tilt: entry (2, 2) of imu_world @ imu_in_trunk.T, the IMU's world rotation's
        # bottom row (MuJoCo's quaternion-to-matrix, mju_quat2Mat) against the mount's; plain floats.
        w, x, y, z = measured.imu.quat_wxyz.tolist()
        zx, zy, zz = 2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z
        mx, my, mz = self._imu_up_row
        tilt = math.acos(max(-1.0, min(1.0, zx * mx + zy * my + zz * mz)))
        return kin_tilt, tilt, self._heading_slip(w, x, y, z, trunk_rot[0][0], trunk_rot[1][0])

    def _heading_slip(self, w: float, x: float, y: float, z: float, trunk_xx: float, trunk_yx: float) -> float:
        """The trunk's heading seen by the IMU (quaternion w, x, y, z) less its heading in the plan frame (the
        trunk rotation's first column's x and y there).

        The trunk's forward axis in the world is the IMU's rotation applied to the mount's forward row (the first
        column of imu_world @ imu_in_trunk.T); its heading is that axis's direction over the ground. The IMU's own
        heading reference is arbitrary (a gyro's integral on hardware): it is tied to the plan frame at the first
        reading, so the result is the turn the soles have made on the ground since then."""
        fx, fy, fz = self._imu_forward_row
        # Rows 0 and 1 of the quaternion's rotation matrix (mju_quat2Mat) times the forward row.
        ax = (1 - 2 * (y * y + z * z)) * fx + 2 * (x * y - w * z) * fy + 2 * (x * z + w * y) * fz
        ay = 2 * (x * y + w * z) * fx + (1 - 2 * (x * x + z * z)) * fy + 2 * (y * z - w * x) * fz
        imu_heading = math.atan2(ay, ax)
        plan_heading = math.atan2(trunk_yx, trunk_xx)
        if self._heading_offset is None:
            self._heading_offset = plan_heading - imu_heading
        return math.remainder(imu_heading + self._heading_offset - plan_heading, 2.0 * math.pi)
