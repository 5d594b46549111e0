"""``robot-idle check ROBOT.yaml [--hardware FILE]``: validate a robot (and its bus file), in words.

Every problem is listed at once: names the MJCF lacks, MJCF actuators that disagree with the
servo catalogue (force limit, ctrlrange; a far-off kp is a warning), and a hardware file's
servos that are neither the description's nor a declared substitute.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import mujoco
import numpy as np

from robot_idle.bus.hardware_file import HardwareConfig, load_hardware, robot_mismatches, validate_hardware
from robot_idle.config.loader import read_yaml
from robot_idle.geometry.side import Side
from robot_idle.robot.actuator_check import actuator_findings
from robot_idle.robot.description import RobotDescription, load_robot
from robot_idle.robot.model import RobotModel, compile_mjcf


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("check", help="validate a robot description (and hardware file), say what is missing")
    p.add_argument("robot", help="shipped robot name or path to a robot YAML")
    p.add_argument("--hardware", type=Path, default=None, help="a hardware (bus) file to validate against the robot")
    p.set_defaults(func=run)


def missing_names(description: RobotDescription, model: mujoco.MjModel) -> list[str]:
    """Every name the description uses that the MJCF lacks, as sentences."""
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
    refs = [
        (f"effectors.{k}", getattr(description.effectors, k))
        for k in ("left_foot", "right_foot", "pelvis", "left_hand", "right_hand", "head")
    ]
    for key, ref in refs:
        if ref.site is not None and not has(mujoco.mjtObj.mjOBJ_SITE, ref.site):
            problems.append(f"site {ref.site!r} ({key}) is not in the MJCF")
        if ref.body is not None and not has(mujoco.mjtObj.mjOBJ_BODY, ref.body):
            problems.append(f"body {ref.body!r} ({key}) is not in the MJCF")
    for side in ("left", "right"):
        site = getattr(description.feet, side).site
        if not has(mujoco.mjtObj.mjOBJ_SITE, site):
            problems.append(f"sole site {site!r} (feet.{side}.site) is not in the MJCF")
    if not has(mujoco.mjtObj.mjOBJ_BODY, description.trunk_body):
        problems.append(f"trunk body {description.trunk_body!r} (trunk_body) is not in the MJCF")
    imu = description.imu
    if imu.site is not None and not has(mujoco.mjtObj.mjOBJ_SITE, imu.site):
        problems.append(f"IMU site {imu.site!r} (imu.site) is not in the MJCF")
    if imu.body is not None and not has(mujoco.mjtObj.mjOBJ_BODY, imu.body):
        problems.append(f"IMU body {imu.body!r} (imu.body) is not in the MJCF")
    if imu.sensors is not None:
        for key in ("quat", "gyro", "acc"):
            name = getattr(imu.sensors, key)
            if not has(mujoco.mjtObj.mjOBJ_SENSOR, name):
                problems.append(f"IMU sensor {name!r} (imu.sensors.{key}) is not in the MJCF")
    return problems


def servo_problems(
    description: RobotDescription, model: mujoco.MjModel, mjcf: Path, hardware: tuple[Path, HardwareConfig] | None
) -> tuple[list[str], list[str]]:
    """(problems, warnings): the MJCF's actuators against the catalogue, the hardware file's servos
    against the description, each a sentence with the fix."""
    findings = actuator_findings(description, model)
    problems = [f"{mjcf.name}: {f.message}" for f in findings if f.is_error]
    warnings = [f"{mjcf.name}: {f.message}" for f in findings if not f.is_error]
    if hardware is not None:
        path, config = hardware
        problems.extend(str(error) for error in robot_mismatches(str(path), config, description))
    return problems, warnings


def run(args: argparse.Namespace) -> int:
    description, path = load_robot(args.robot)
    model = compile_mjcf(description, path)
    mjcf = (path.parent / description.mjcf).resolve()
    hardware = None
    if args.hardware is not None:
        # The file's own schema and catalogue checks stop at the first error; its agreement
        # with the robot is listed with everything else below.
        hardware = (args.hardware, validate_hardware(str(args.hardware), read_yaml(args.hardware)))
    problems = missing_names(description, model)
    disagreements, warnings = servo_problems(description, model, mjcf, hardware)
    problems += disagreements
    if problems:
        print(f"{path}: {len(problems)} problem{'s' if len(problems) > 1 else ''}:")
        for problem in problems:
            print(f"  - {problem}")
        _print_warnings(warnings)
        return 2
    fitted = hardware[1].joint_servos() if hardware is not None else None
    robot = RobotModel.load(path, fitted_servos=fitted)
    print(f"{path}: robot {robot.name!r} OK")
    print(f"  MJCF {robot.mjcf_path} ({robot.model.nq} qpos, {robot.model.nu} actuators, {robot.total_mass_kg:.2f} kg)")
    servos_of = f"the servos {args.hardware} fits" if hardware is not None else "the description's servos"
    print(f"  {robot.n_joints} joints, all limited; speeds are the catalogue's for {servos_of}:")
    for i, name in enumerate(robot.joint_names):
        servo = robot.servo_models[i]
        described = description.joints[name].servo
        swapped = f" (for {described})" if servo.name != described else ""
        print(
            f"    {name:<20} [{robot.lower_rad[i]:+.2f}, {robot.upper_rad[i]:+.2f}] rad  "
            f"stance {robot.stance_rad[i]:+.2f}  {servo.name}{swapped} {robot.max_speed_rad_s[i]:.2f} rad/s"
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
    if hardware is not None:
        config = load_hardware(args.hardware, robot=robot)  # the encoder ranges need the bound robot
        print(f"{args.hardware}: hardware file OK ({config.summary()})")
    _print_warnings(warnings)
    return 0


def _print_warnings(warnings: list[str]) -> None:
    for warning in warnings:
        print(f"  warning: {warning}")
