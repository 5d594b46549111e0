"""The hardware run's fall guard: a sustained tilt of the IMU is a fall, a brief one is not."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot_idle.errors import RobotFell
from robot_idle.runtime.fall_guard import FallGuard
from robot_idle.runtime.loop import TickRecord
from robot_idle.runtime.measured import ImuReading, Measured
from robot_idle.runtime.safety import SafetyResult


def tick(k: int, pitch_deg: float, imu: bool = True) -> TickRecord:
    half = math.radians(pitch_deg) / 2
    reading = ImuReading(np.array([math.cos(half), 0.0, math.sin(half), 0.0]), np.zeros(3), np.array([0, 0, 9.81]))
    measured = Measured(t_s=k * 0.01, q_rad=np.zeros(2), qd_rad_s=np.zeros(2), imu=reading if imu else None)
    return TickRecord(k, k * 0.01, measured, np.zeros(2), SafetyResult(np.zeros(2), 0, 0, False), np.zeros(2))


def test_sustained_tilt_is_a_fall_naming_the_angle() -> None:
    guard = FallGuard(tilt_deg=45.0, confirm_s=0.3)
    guard.on_tick(tick(0, 3.0))  # the start-up attitude is the reference, whatever the mounting
    with pytest.raises(RobotFell, match="tilted 7[0-9] deg"):
        for k in range(1, 100):
            guard.on_tick(tick(k, 3.0 + 75.0))
    assert guard.max_tilt_rad > math.radians(70)


def test_brief_tilt_and_leaning_are_not_falls() -> None:
    guard = FallGuard(tilt_deg=45.0, confirm_s=0.3)
    guard.on_tick(tick(0, 0.0))
    for k in range(1, 20):  # 0.19 s past the threshold, then back
        guard.on_tick(tick(k, 60.0))
    for k in range(20, 300):
        guard.on_tick(tick(k, 30.0 * math.sin(k * 0.05)))


def test_without_an_imu_there_is_nothing_to_see() -> None:
    guard = FallGuard()
    for k in range(100):
        guard.on_tick(tick(k, 90.0, imu=False))
