"""What a robot senses in one tick: the only input the control stack gets from a backend."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ImuReading:
    """One IMU sample, in the IMU's own frame.

    quat_wxyz: orientation of the IMU frame in the world (w, x, y, z), gravity along -z.
    gyro_rad_s: angular velocity, IMU frame.
    acc_m_s2: specific force (what an accelerometer reads: +9.81 on z when level and still).
    """

    quat_wxyz: np.ndarray
    gyro_rad_s: np.ndarray
    acc_m_s2: np.ndarray

    @classmethod
    def trusted(cls, quat_wxyz: np.ndarray, gyro_rad_s: np.ndarray, acc_m_s2: np.ndarray) -> ImuReading:
        """The constructor's reading (it converts nothing) without a frozen dataclass's per-field setattr: a
        backend makes one every tick."""
        reading = object.__new__(cls)
        fields = reading.__dict__  # item by item: less than an update() with keywords
        fields["quat_wxyz"] = quat_wxyz
        fields["gyro_rad_s"] = gyro_rad_s
        fields["acc_m_s2"] = acc_m_s2
        return reading


@dataclass(frozen=True)
class Measured:
    """Joint encoders and IMU, as a hobby robot has them.

    Arrays are ordered as ``RobotModel.joint_names``. Positions are quantised to the
    encoder resolution by every backend (the simulator included). ``imu`` is None when
    the robot runs without one.
    """

    t_s: float
    q_rad: np.ndarray
    qd_rad_s: np.ndarray
    imu: ImuReading | None

    @classmethod
    def trusted(cls, t_s: float, q_rad: np.ndarray, qd_rad_s: np.ndarray, imu: ImuReading | None) -> Measured:
        """The constructor's reading (it converts nothing) without a frozen dataclass's per-field setattr: a
        backend makes one every tick."""
        measured = object.__new__(cls)
        fields = measured.__dict__  # item by item: less than an update() with keywords
        fields["t_s"] = t_s
        fields["q_rad"] = q_rad
        fields["qd_rad_s"] = qd_rad_s
        fields["imu"] = imu
        return measured
