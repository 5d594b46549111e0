"""From a hardware file to a ready-to-connect servo-bus backend and its IMU source.

The vendor and IMU kind named in the file pick classes from the registries below. Vendor
modules are imported only when used, so a machine with one SDK installed runs that vendor.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from pathlib import Path

import numpy as np

from robot_idle.bus.hardware_file import HardwareConfig, NoImuConfig, WitMotionImuConfig
from robot_idle.bus.servo_bus import ServoBusBackend
from robot_idle.imu.sources import ImuSource, NoImu
from robot_idle.robot.model import RobotModel

# vendor -> (module, class) of its backend.
BACKENDS: dict[str, tuple[str, str]] = {
    "dynamixel": ("robot_idle.bus.dynamixel", "DynamixelBackend"),
    "feetech": ("robot_idle.bus.feetech", "FeetechBackend"),
}


def _witmotion(config: WitMotionImuConfig) -> ImuSource:
    from robot_idle.imu.witmotion import WitMotionImu

    return WitMotionImu(config.port, config.baud_bps, config.mount_rpy_rad, config.max_age_s)


IMU_SOURCES: dict[type, Callable[..., ImuSource]] = {
    NoImuConfig: lambda config: NoImu(),
    WitMotionImuConfig: _witmotion,
}


def backend_class(vendor: str) -> type[ServoBusBackend]:
    module_name, class_name = BACKENDS[vendor]
    return getattr(importlib.import_module(module_name), class_name)


def joint_speed_limits_rad_s(hardware: HardwareConfig, robot: RobotModel) -> np.ndarray:
    """Per joint (robot order), the slower of the description's servo and the hardware file's.

    The robot description names the servos its MJCF was tuned for; a hardware file may fit
    others (the default robot on Feetech STS3215, 4.72 rad/s, where the description has
    XL430-W250, 6.0 rad/s). The safety filter's speed cap must hold for the servos on the bus.
    """
    fitted = np.array([hardware.servo_model(joint).no_load_speed_rad_s for joint in robot.joint_names])
    return np.minimum(np.asarray(robot.max_speed_rad_s, dtype=float), fitted)


def make_imu(hardware: HardwareConfig, disabled: bool = False) -> ImuSource:
    """The file's IMU, or none when ``disabled`` (``--imu none``)."""
    if disabled:
        return NoImu()
    return IMU_SOURCES[type(hardware.imu)](hardware.imu)


def make_backend(
    hardware: HardwareConfig,
    hardware_path: Path,
    robot: RobotModel,
    *,
    port: str | None = None,
    imu: ImuSource | None = None,
    say: Callable[[str], None] = print,
) -> ServoBusBackend:
    """The vendor backend for this file, in the robot's joint order (not yet connected)."""
    cls = backend_class(hardware.bus.vendor)
    return cls(
        hardware,
        str(hardware_path),
        robot.joint_names,
        robot.lower_rad,
        robot.upper_rad,
        port=port,
        imu=imu if imu is not None else make_imu(hardware),
        say=say,
    )
