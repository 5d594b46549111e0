"""The safety filter on real servos caps speed by the servos on the bus, not the description's."""

from __future__ import annotations

import numpy as np
from bus_support import DYNAMIXEL_FILE, FEETECH_FILE

from robot_idle.app.hardware_factory import load_robot_for
from robot_idle.app.settings import load_settings
from robot_idle.app.simulate import make_safety
from robot_idle.bus.hardware_file import load_hardware
from robot_idle.robot.model import RobotModel
from robot_idle.servos.catalogue import servo_model


def test_feetech_servos_slower_than_the_description_set_the_cap(default_robot: RobotModel) -> None:
    robot = load_robot_for(load_hardware(FEETECH_FILE), FEETECH_FILE)
    sts = servo_model("STS3215").no_load_speed_rad_s
    # The description's XL430-W250 joints (6.0 rad/s) are STS3215 (4.72 rad/s) in this file.
    assert np.any(default_robot.max_speed_rad_s > sts)
    assert np.all(robot.max_speed_rad_s == sts)
    settings = load_settings()
    safety = make_safety(robot, settings)
    safety.reset(robot.stance_rad)
    dt = 0.01
    result = safety.filter(robot.upper_rad, dt)
    step = np.abs(result.q_rad - np.clip(robot.stance_rad, safety.lower_rad, safety.upper_rad))
    assert np.all(step <= settings.safety.speed_scale * sts * dt + 1e-12)
    assert np.any(step > settings.safety.speed_scale * sts * dt * 0.99)  # the cap is reached, not just respected


def test_dynamixel_file_keeps_the_description_speeds(default_robot: RobotModel) -> None:
    robot = load_robot_for(load_hardware(DYNAMIXEL_FILE), DYNAMIXEL_FILE)
    assert np.array_equal(robot.max_speed_rad_s, default_robot.max_speed_rad_s)
