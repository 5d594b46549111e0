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
from robot_idle.pipeline.estimate_tilts import NO_IMU, NO_MOUNT, trunk_tilts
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
        fields = state.__dict__  # item by item: less than an update() with keywords
        fields["t_s"] = measured.t_s
        fields["support"] = support
        fields["com_m"] = com
        fields["com_vel_m_s"] = self._com_vel.copy()
        fields["capture_point_m"] = capture
        fields["omega_rad_s"] = omega
        fields["trunk_tilt_rad"] = tilt
        fields["kinematic_tilt_rad"] = kin_tilt
        fields["fallen"] = tilt > FALLEN_TILT_RAD
        fields["other_sole_m"] = self.kinematics.sole_position(support.other)
        fields["heading_slip_rad"] = heading_slip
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

    def tilts(self, measured: Measured) -> tuple[float, float, float]:
        """From the posed kinematics and ``measured``'s IMU (its mount read): the kinematic and the
        sensed trunk tilt, the heading slip (estimate_tilts.trunk_tilts, compiled)."""
        imu = measured.imu
        kin_tilt, tilt, imu_heading, plan_heading = trunk_tilts(
            self.kinematics.trunk_rotation(),
            imu.quat_wxyz if imu is not None else NO_IMU,
            self._imu_in_trunk if self._imu_in_trunk is not None else NO_MOUNT,
        )
        if imu is None:
            return kin_tilt, kin_tilt, 0.0
        return kin_tilt, tilt, self.heading_slip(imu_heading, plan_heading)

    def heading_slip(self, imu_heading: float, plan_heading: float) -> float:
        """The trunk's heading seen by the IMU less its heading in the plan frame (``trunk_tilts``' two headings).

        The IMU's own heading reference is arbitrary (a gyro's integral on hardware): it is tied to the plan frame
        at the first reading, so the result is the turn the soles have made on the ground since then."""
        if self._heading_offset is None:
            self._heading_offset = plan_heading - imu_heading
        return math.remainder(imu_heading + self._heading_offset - plan_heading, 2.0 * math.pi)
