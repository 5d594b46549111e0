"""``robot-idle check ROBOT.yaml [--hardware FILE]``: validate a robot (and its bus file), in words."""

from __future__ import annotations

import argparse
import importlib
from pathlib import Path

import numpy as np

from robot_idle.geometry.side import Side
from robot_idle.robot.model import RobotModel
from robot_idle.robot.validate import check_robot


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("check", help="validate a robot description (and hardware file), say what is missing")
    p.add_argument("robot", help="shipped robot name or path to a robot YAML")
    p.add_argument("--hardware", type=Path, default=None, help="a hardware (bus) file to validate against the robot")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    path, problems = check_robot(args.robot)
    if problems:
        # Everything sim and run would refuse, all at once (robot/validate.py).
        print(f"{path}: {len(problems)} problem{'s' if len(problems) > 1 else ''}:")
        for problem in problems:
            print(f"  - {problem.line()}")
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
        shown = frame.name if key in robot.present_effectors else "none (the robot has no such limb)"
        print(f"  effector {key:<10} -> {shown}")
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
