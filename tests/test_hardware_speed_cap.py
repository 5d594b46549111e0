"""The safety filter on real servos caps speed by the servos on the bus, not only the description's."""

from __future__ import annotations

import numpy as np
from bus_support import DYNAMIXEL_FILE, FEETECH_FILE

from robot_idle.app.hardware_factory import joint_speed_limits_rad_s
from robot_idle.app.settings import load_settings
from robot_idle.app.simulate import make_safety
from robot_idle.bus.hardware_file import load_hardware
from robot_idle.robot.model import RobotModel
from robot_idle.servos.catalogue import servo_model


def test_feetech_servos_slower_than_the_description_set_the_cap(default_robot: RobotModel) -> None:
    hw = load_hardware(FEETECH_FILE)
    speeds = joint_speed_limits_rad_s(hw, default_robot)
    sts = servo_model("STS3215").no_load_speed_rad_s
    # The description's XL430-W250 joints (6.0 rad/s) are STS3215 (4.72 rad/s) in this file.
    assert np.any(default_robot.max_speed_rad_s > sts)
    assert np.all(speeds <= sts) and np.all(speeds <= default_robot.max_speed_rad_s)
    settings = load_settings()
    safety = make_safety(default_robot, settings, speeds)
    safety.reset(default_robot.stance_rad)
    dt = 0.01
    result = safety.filter(default_robot.upper_rad, dt)
    step = np.abs(result.q_rad - np.clip(default_robot.stance_rad, safety.lower_rad, safety.upper_rad))
    assert np.all(step <= settings.safety.speed_scale * sts * dt + 1e-12)


def test_dynamixel_file_keeps_the_description_speeds(default_robot: RobotModel) -> None:
    speeds = joint_speed_limits_rad_s(load_hardware(DYNAMIXEL_FILE), default_robot)
    assert np.array_equal(speeds, default_robot.max_speed_rad_s)
