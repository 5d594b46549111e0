"""``robot-idle check ROBOT.yaml [--hardware FILE]``: validate a robot (and its bus file), in words."""

from __future__ import annotations

import argparse
import importlib
from pathlib import Path

import mujoco
import numpy as np

from robot_idle.errors import ConfigError
from robot_idle.geometry.side import Side
from robot_idle.robot.description import RobotDescription, load_robot
from robot_idle.robot.frames import frame_refs
from robot_idle.robot.model import RobotModel


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("check", help="validate a robot description (and hardware file), say what is missing")
    p.add_argument("robot", help="shipped robot name or path to a robot YAML")
    p.add_argument("--hardware", type=Path, default=None, help="a hardware (bus) file to validate against the robot")
    p.set_defaults(func=run)


def missing_names(description: RobotDescription, mjcf: Path) -> list[str]:
    """Every name the description uses that the MJCF lacks, as sentences."""
    model = mujoco.MjModel.from_xml_path(str(mjcf))
    problems: list[str] = []

    def has(kind: mujoco.mjtObj, name: str) -> bool:
        return mujoco.mj_name2id(model, kind, name) >= 0

    for joint, spec in description.joints.items():
        if not has(mujoco.mjtObj.mjOBJ_JOINT, joint):
            problems.append(f"joint {joint!r} (joints.{joint}) is not in the MJCF")
        actuator = spec.actuator or joint
        if not has(mujoco.mjtObj.mjOBJ_ACTUATOR, actuator):
            problems.append(
                f"actuator {actuator!r} for joint {joint!r} is not in the MJCF (set joints.{joint}.actuator)"
            )
    for key, ref in frame_refs(description):
        if ref.site is not None and not has(mujoco.mjtObj.mjOBJ_SITE, ref.site):
            problems.append(f"site {ref.site!r} ({key}.site) is not in the MJCF")
        if ref.body is not None and not has(mujoco.mjtObj.mjOBJ_BODY, ref.body):
            problems.append(f"body {ref.body!r} ({key}.body) is not in the MJCF")
    if not has(mujoco.mjtObj.mjOBJ_BODY, description.trunk_body):
        problems.append(f"trunk body {description.trunk_body!r} (trunk_body) is not in the MJCF")
    imu = description.imu
    if imu.sensors is not None:
        for key in ("quat", "gyro", "acc"):
            name = getattr(imu.sensors, key)
            if not has(mujoco.mjtObj.mjOBJ_SENSOR, name):
                problems.append(f"IMU sensor {name!r} (imu.sensors.{key}) is not in the MJCF")
    return problems


def run(args: argparse.Namespace) -> int:
    description, path = load_robot(args.robot)
    mjcf = (path.parent / description.mjcf).resolve()
    if not mjcf.is_file():
        raise ConfigError(str(path), "mjcf", f"file not found: {mjcf}")
    problems = missing_names(description, mjcf)
    if problems:
        print(f"{path}: {len(problems)} problem{'s' if len(problems) > 1 else ''}:")
        for problem in problems:
            print(f"  - {problem}")
        return 2
    robot = RobotModel.load(path)
    print(f"{path}: robot {robot.name!r} OK")
    print(f"  MJCF {robot.mjcf_path} ({robot.model.nq} qpos, {robot.model.nu} actuators, {robot.total_mass_kg:.2f} kg)")
    print(f"  {robot.n_joints} joints, all limited:")
    for i, name in enumerate(robot.joint_names):
        print(
            f"    {name:<20} [{robot.lower_rad[i]:+.2f}, {robot.upper_rad[i]:+.2f}] rad  "
            f"stance {robot.stance_rad[i]:+.2f}  max {robot.max_speed_rad_s[i]:.1f} rad/s"
        )
    for key, frame in robot.effector_frames.items():
        print(f"  effector {key:<10} -> {frame.name}")
    for side in Side:
        foot = robot.feet[side]
        print(f"  {side.value} sole {foot.frame.name}: {foot.length_m * 1000:.0f} x {foot.width_m * 1000:.0f} mm")
    imu = "MJCF sensors" if robot.imu_sensor_adr is not None else "derived by the simulator"
    print(f"  IMU at {robot.imu_frame.name} ({imu})")
    if np.any(robot.stance_rad == robot.lower_rad) or np.any(robot.stance_rad == robot.upper_rad):
        print("  note: the stance puts some joint exactly at a limit; the safety margin will pull it inside")
    if args.hardware is not None:
        hardware = importlib.import_module("robot_idle.bus.hardware_file")
        config = hardware.load_hardware(args.hardware, robot=robot)
        print(f"{args.hardware}: hardware file OK ({config.summary()})")
    return 0
