"""Fall detection on a real robot: tick observers that raise ``RobotFell`` (the safe stop, exit 7).

A fallen robot that keeps gesturing flails its servos against the floor. ``FallGuard`` is
independent of the behaviour: it compares the IMU's up axis with its attitude in the first
tick (the robot started standing) and raises once the tilt has stayed past the threshold for
the confirmation time. ``ControllerFallStop`` turns the balance controller's own early
detection (tilt, trunk height, capture point beyond any reachable step) into the same stop, so
the stop does not wait for the robot to lie on the floor, and a robot already lying at start
(whose start-up attitude ``FallGuard`` takes as upright) is stopped too. The hardware run then
moves to its rest pose and applies its torque policy. Without an IMU there is nothing to see
and the run says so at start.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import mujoco
import numpy as np

from robot_idle.errors import RobotFell
from robot_idle.runtime.loop import TickRecord


def _up_axis(quat_wxyz: np.ndarray) -> np.ndarray:
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, np.asarray(quat_wxyz, dtype=float))
    return rot.reshape(3, 3).T @ np.array([0.0, 0.0, 1.0])  # world up, in the IMU frame


class FallGuard:
    def __init__(self, tilt_deg: float = 45.0, confirm_s: float = 0.3) -> None:
        self.tilt_rad = math.radians(tilt_deg)
        self.confirm_s = confirm_s
        self._reference: np.ndarray | None = None
        self._since_s: float | None = None
        self.max_tilt_rad = 0.0

    def on_tick(self, tick: TickRecord) -> None:
        imu = tick.measured.imu
        if imu is None or not np.all(np.isfinite(imu.quat_wxyz)):
            return
        up = _up_axis(imu.quat_wxyz)
        if self._reference is None:
            self._reference = up
            return
        tilt = math.acos(max(-1.0, min(1.0, float(up @ self._reference))))
        self.max_tilt_rad = max(self.max_tilt_rad, tilt)
        if tilt <= self.tilt_rad:
            self._since_s = None
            return
        if self._since_s is None:
            self._since_s = tick.t_s
        if tick.t_s - self._since_s >= self.confirm_s:
            raise RobotFell(
                f"the robot fell: trunk tilted {math.degrees(tilt):.0f} deg from its start-up attitude for "
                f"{tick.t_s - self._since_s:.2f} s (safety.fall_tilt_deg {math.degrees(self.tilt_rad):.0f}); "
                "bringing it down"
            )


class ControllerFallStop:
    """Raises ``RobotFell`` on the first tick the behaviour's controller reports a fall."""

    def __init__(self, detected: Callable[[], tuple[float, str] | None]) -> None:
        self._detected = detected

    def on_tick(self, tick: TickRecord) -> None:
        seen = self._detected()
        if seen is not None:
            t_s, reason = seen
            raise RobotFell(
                f"the robot fell: the balance controller detected it at {t_s:.2f} s ({reason}) and took its "
                "protective pose; bringing it down"
            )
