"""From a hardware file to a ready-to-connect servo-bus backend and its IMU source.

The vendor and IMU kind named in the file pick a link factory and an IMU source from the
registries below; the backend is the same for every vendor and is handed the link. Vendor
modules are imported only when used, so a machine with one SDK installed runs that vendor.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from pathlib import Path

from robot_idle.bus.hardware_file import HardwareConfig, NoImuConfig, WitMotionImuConfig, robot_reference
from robot_idle.bus.joint_space import JointSpace
from robot_idle.bus.link import LinkFactory
from robot_idle.bus.servo_bus import ServoBusBackend
from robot_idle.imu.sources import ImuSource, NoImu
from robot_idle.robot.model import RobotModel

# vendor -> (module, function) of its link factory.
LINK_FACTORIES: dict[str, tuple[str, str]] = {
    "dynamixel": ("robot_idle.bus.dynamixel", "link_for"),
    "feetech": ("robot_idle.bus.feetech", "link_for"),
}


def _witmotion(config: WitMotionImuConfig) -> ImuSource:
    from robot_idle.imu.witmotion import WitMotionImu

    return WitMotionImu(config.port, config.baud_bps, config.mount_rpy_rad, config.max_age_s)


IMU_SOURCES: dict[type, Callable[..., ImuSource]] = {
    NoImuConfig: lambda config: NoImu(),
    WitMotionImuConfig: _witmotion,
}


def link_factory(vendor: str) -> LinkFactory:
    """The vendor module's link factory (the module, and its SDK, imported now)."""
    module_name, function_name = LINK_FACTORIES[vendor]
    factory: LinkFactory = getattr(importlib.import_module(module_name), function_name)
    return factory


def load_robot_for(hardware: HardwareConfig, hardware_path: Path, robot: str | Path | None = None) -> RobotModel:
    """The robot the file names (or ``robot``), with the file's servos on its joints.

    On real servos every speed cap (IK, safety filter, bring-up moves) must be the servo
    actually fitted: this is the one place a hardware run's robot model is made.
    """
    reference = robot if robot is not None else robot_reference(hardware, hardware_path)
    return RobotModel.load(reference, fitted_servos=hardware.joint_servos())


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
    """The backend for this file on its vendor's link, in the robot's joint order (not yet connected)."""
    link = link_factory(hardware.bus.vendor)(hardware, port or hardware.bus.port)
    return ServoBusBackend(
        hardware,
        str(hardware_path),
        robot.joint_names,
        robot.lower_rad,
        robot.upper_rad,
        link,
        imu=imu if imu is not None else make_imu(hardware),
        say=say,
        joint_space=JointSpace.of_robot(robot),
    )
