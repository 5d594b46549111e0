"""``robot-idle check ROBOT.yaml [--hardware FILE]``: validate a robot (and its bus file), in words.

Every problem is listed at once: what robot/validate.py finds in the description and its MJCF
(the same problems sim and run refuse, the MJCF's actuators against the servo catalogue among
them; a far-off kp is a warning), and with ``--hardware`` how the bus file disagrees with the
robot (its servos neither the description's nor a declared substitute, its ``robot:`` another
robot than the one checked, among others).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from robot_idle.bus.hardware_file import (
    HardwareConfig,
    load_hardware,
    robot_mismatches,
    robot_reference,
    schema_problems,
    validate_hardware,
)
from robot_idle.config.loader import read_yaml
from robot_idle.errors import ConfigError
from robot_idle.geometry.side import Side
from robot_idle.robot.description import resolve_robot_path, shipped_robot_names
from robot_idle.robot.model import RobotModel
from robot_idle.robot.validate import check_robot


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "check",
        help="validate a robot description (and hardware file), say what is missing",
        description="Validate a robot description and its MJCF, and with --hardware a bus file against it: every "
        "problem at once, each with its fix; exit 2 if there is any.",
    )
    p.add_argument(
        "robot",
        nargs="?",
        default=None,
        help=f"shipped robot name ({', '.join(shipped_robot_names())}) or path to a robot YAML; with --hardware, "
        "the one its robot: names if left out",
    )
    p.add_argument("--hardware", type=Path, default=None, help="a hardware (bus) file to validate against the robot")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    hardware: HardwareConfig | None = None
    if args.hardware is not None:
        # The file's own schema and catalogue checks stop at the first error; its agreement
        # with the robot is listed with everything else below.
        data = read_yaml(args.hardware)
        try:
            hardware = validate_hardware(str(args.hardware), data)
        except ConfigError:
            schema = schema_problems(str(args.hardware), data)
            if len(schema) < 2:  # one is said as any other error is; several are all listed, as a robot's are
                raise
            print(f"{args.hardware}: {len(schema)} problems:")
            for error in schema:
                print(f"  - {error}")
            return 2
    robot_arg = args.robot
    if robot_arg is None:
        if hardware is None:
            raise ConfigError("check", "robot", "name a robot (or give --hardware FILE, whose robot: names one)")
        robot_arg = str(resolve_robot_path(robot_reference(hardware, Path(args.hardware))))  # the one run drives
    found = check_robot(robot_arg)
    path, warnings = found.path, found.warnings
    problems = [problem.line() for problem in found.problems]
    if hardware is not None and found.description is not None:
        problems += [str(error) for error in robot_mismatches(str(args.hardware), hardware, found.description)]
    if hardware is not None:
        try:  # the robot the file names is the one run loads, whichever robot is checked here
            named = resolve_robot_path(robot_reference(hardware, Path(args.hardware)))
        except ConfigError as error:
            problems.append(str(error))
        else:
            if named.resolve() != path.resolve():  # a name and a path to the same robot are one robot
                problems.append(_other_robot(args.hardware, hardware.robot, named, path))
    if problems:
        # Everything sim and run would refuse, all at once (robot/validate.py).
        print(f"{path}: {len(problems)} problem{'s' if len(problems) > 1 else ''}:")
        for problem in problems:
            print(f"  - {problem}")
        _print_warnings(warnings)
        return 2
    fitted = hardware.joint_servos() if hardware is not None else None
    robot = RobotModel.load(path, fitted_servos=fitted)
    print(f"{path}: robot {robot.name!r} OK")
    print(f"  MJCF {robot.mjcf_path} ({robot.model.nq} qpos, {robot.model.nu} actuators, {robot.total_mass_kg:.2f} kg)")
    servos_of = f"the servos {args.hardware} fits" if hardware is not None else "the description's servos"
    through = "" if robot.one_to_one else ", through each joint's gear, linkage or differential"
    print(f"  {robot.n_joints} joints, all limited; speeds are the catalogue's for {servos_of}{through}:")
    for i, name in enumerate(robot.joint_names):
        servo = robot.servo_models[i]
        described = robot.description.joints[name].servo
        swapped = f" (for {described})" if servo.name != described else ""
        print(
            f"    {name:<20} [{robot.lower_rad[i]:+.2f}, {robot.upper_rad[i]:+.2f}] rad  "
            f"stance {robot.stance_rad[i]:+.2f}  {servo.name}{swapped} {robot.max_speed_rad_s[i]:.2f} rad/s"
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
    if hardware is not None:
        config = load_hardware(args.hardware, robot=robot)  # the encoder ranges need the bound robot
        print(f"{args.hardware}: hardware file OK ({config.summary()})")
    _print_warnings(warnings)
    return 0


def _other_robot(hardware: Path, named: str, named_path: Path, checked: Path) -> str:
    """The file names another robot than the one checked; run takes the robot from the file alone."""
    message = (
        f"names {named!r} ({named_path}), not the robot checked ({checked}); run would drive the one it names: "
        "set robot: to the robot checked, or check the robot it names"
    )
    return str(ConfigError(str(hardware), "robot", message))


def _print_warnings(warnings: list[str]) -> None:
    for warning in warnings:
        print(f"  warning: {warning}")
