"""The trunk's tilts and headings from the posed kinematics and the IMU, compiled.

Every tick the estimator reads the trunk's tilt from kinematics and from the IMU, and both headings; in Python
floats that was about a third of the estimate stage. Here it is one kernel, which the tipping estimator's own
kernel takes in whole (tipped_state._tipped) and the plain estimator calls. The floats are the Python version's:
each expression operand for operand in the same order, numba's min and max keep Python's choice, and acos and
atan2 are the C library's in both.
"""

from __future__ import annotations

import math

import numpy as np

from robot_idle.compiled import kernel

NO_IMU = np.zeros(0)  # the kernels' "no IMU reading" (an empty quaternion)
NO_MOUNT = np.eye(3)  # the IMU's mount before it is read (not used without a reading)


@kernel(inline="always")
def trunk_tilts(
    trunk_rot: np.ndarray, imu_quat: np.ndarray, imu_in_trunk: np.ndarray
) -> tuple[float, float, float, float]:
    """(kinematic tilt, sensed tilt, IMU heading, plan heading), rad, of the trunk rotation ``trunk_rot`` (plan
    frame) and the IMU's quaternion ``imu_quat`` (w, x, y, z; empty: no IMU, the sensed tilt is the kinematic one
    and the headings 0) mounted at ``imu_in_trunk``.

    The sensed tilt is entry (2, 2) of imu_world @ imu_in_trunk.T: the IMU's world rotation's bottom row (MuJoCo's
    quaternion-to-matrix, mju_quat2Mat) against the mount's. The IMU's heading is the direction over the ground of
    the trunk's forward axis in the world (the IMU's rotation applied to the mount's forward row), the plan
    heading that of the trunk rotation's first column."""
    kin_tilt = math.acos(max(-1.0, min(1.0, trunk_rot[2, 2])))
    if imu_quat.shape[0] != 4:
        return kin_tilt, kin_tilt, 0.0, 0.0
    w, x, y, z = imu_quat[0], imu_quat[1], imu_quat[2], imu_quat[3]
    zx, zy, zz = 2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z
    mx, my, mz = imu_in_trunk[2, 0], imu_in_trunk[2, 1], imu_in_trunk[2, 2]
    tilt = math.acos(max(-1.0, min(1.0, zx * mx + zy * my + zz * mz)))
    fx, fy, fz = imu_in_trunk[0, 0], imu_in_trunk[0, 1], imu_in_trunk[0, 2]
    # Rows 0 and 1 of the quaternion's rotation matrix (mju_quat2Mat) times the forward row.
    ax = (1 - 2 * (y * y + z * z)) * fx + 2 * (x * y - w * z) * fy + 2 * (x * z + w * y) * fz
    ay = 2 * (x * y + w * z) * fx + (1 - 2 * (x * x + z * z)) * fy + 2 * (y * z - w * x) * fz
    return kin_tilt, tilt, math.atan2(ay, ax), math.atan2(trunk_rot[1, 0], trunk_rot[0, 0])
