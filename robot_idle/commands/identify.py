"""``robot-idle identify``: fit the simulator's servo model to the robot's servos, joint by joint."""

from __future__ import annotations

import argparse
from pathlib import Path

import yaml

from robot_idle.app.hardware_factory import make_backend
from robot_idle.app.identify import (
    AMPLITUDE_RAD,
    TORQUE_MARGIN,
    fit_records,
    latency_ticks,
    record_joints,
    summary_lines,
    torque_shares,
    write_fitted_mjcf,
)
from robot_idle.app.settings import default_settings_path, load_settings
from robot_idle.app.tune_space import set_in_text
from robot_idle.bus.bringup import Bringup, StopSignals
from robot_idle.bus.hardware_file import load_hardware, robot_reference
from robot_idle.errors import ConfigError
from robot_idle.imu.sources import NoImu
from robot_idle.robot.model import RobotModel


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "identify",
        help="fit the simulator's servo model (kp, damping, armature, friction, latency) on the bus",
        description="With the robot hung (trunk held, feet free): torque on, move to the stance, every servo's "
        "output limit lowered to what the model says the excitation needs (x --torque-margin), then per joint "
        "small steps and a chirp while the others hold (limits restored after); goal against present position is fitted to the MuJoCo "
        "servo model. Writes a copy of the MJCF with the fitted values per joint and a behaviour file with the "
        "fitted command latency, and prints the tracking error before and after.",
    )
    p.add_argument("--hardware", type=Path, required=True, help="hardware file, e.g. hardware/default_dynamixel.yaml")
    p.add_argument("--port", default=None, help="serial port (overrides the file's bus.port)")
    p.add_argument("--joints", default=None, help="comma-separated joints (default: every joint of the file)")
    p.add_argument(
        "--amplitude", type=float, default=AMPLITUDE_RAD, help="step size in rad (keep it small: the robot hangs)"
    )
    p.add_argument(
        "--torque-margin",
        type=float,
        default=TORQUE_MARGIN,
        help="servo output limits during the excitation: this x what the model says it needs (restored after)",
    )
    p.add_argument("--config", type=Path, default=None, help="behaviour settings (default: the shipped ones)")
    p.add_argument(
        "--time-scale",
        type=float,
        default=1.0,
        help="robot seconds per wall second: 1 on servos; an emulator's --real-time-factor when slower than real time",
    )
    p.add_argument("--out", type=Path, default=Path("out/identify"), help="directory for the fitted files")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    hw = load_hardware(args.hardware)
    robot = RobotModel.load(robot_reference(hw, Path(args.hardware)))
    settings_path = args.config or default_settings_path()
    settings = load_settings(settings_path)
    joints = args.joints.split(",") if args.joints else [j for j in robot.joint_names if j in hw.joints]
    unknown = [j for j in joints if j not in hw.joints]
    if unknown:
        raise ConfigError(
            str(args.hardware), "joints", f"no servo for {', '.join(unknown)}; it has: {', '.join(hw.joints)}"
        )
    if not args.torque_margin >= 1.0:
        raise ConfigError(
            "--torque-margin",
            str(args.torque_margin),
            "expected >= 1 (below the model's need the excitation saturates)",
        )
    if not 0.0 < args.amplitude <= 0.3:
        raise ConfigError("--amplitude", str(args.amplitude), "expected 0 < rad <= 0.3 (the robot hangs; small moves)")
    rate = settings.loop.rate_hz
    backend = make_backend(hw, Path(args.hardware), robot, port=args.port, imu=NoImu(), say=print)
    # Before torque on: the model's runs take seconds, and the servos' bus watchdog would fire meanwhile.
    limits = torque_shares(robot, joints, robot.stance_rad, rate, args.amplitude, args.torque_margin)
    signals = StopSignals()
    bringup = Bringup(backend, robot.stance_rad, robot.max_speed_rad_s, rate, signals, print)
    with signals:
        try:
            bringup.start()
            records = record_joints(
                backend,
                robot,
                joints,
                rate,
                args.amplitude,
                time_scale=args.time_scale,
                torque_limits=limits,
            )
        finally:
            bringup.rest(backend.last_sent_rad)
            backend.close()
    fits = fit_records(robot, records, settings.sim.command_latency_ticks / rate)
    for line in summary_lines(fits, rate):
        print(line)
    out = Path(args.out)
    mjcf = write_fitted_mjcf(robot, fits, out / robot.mjcf_path.name)
    ticks = latency_ticks(fits, rate)
    behaviour = out / "behaviour.yaml"
    text = set_in_text(
        settings_path.read_text(encoding="utf-8"), str(settings_path), "sim.command_latency_ticks", ticks, True
    )
    behaviour.write_text(text, encoding="utf-8")
    fitted = {
        f.joint: {
            **{k: round(float(getattr(f.fitted, k)), 6) for k in ("kp", "damping", "armature", "frictionloss")},
            "latency_s": round(f.latency_s, 4),
            "rms_before_rad": round(f.rms_before_rad, 6),
            "rms_after_rad": round(f.rms_after_rad, 6),
            "scale_uncertainty": round(f.scale_uncertainty, 4),
        }
        for f in fits
    }
    (out / "identified.yaml").write_text(yaml.safe_dump(fitted, sort_keys=False), encoding="utf-8")
    print(
        f"  fitted MJCF: {mjcf}\n  behaviour (sim.command_latency_ticks: {ticks}): {behaviour}\n  values: {out / 'identified.yaml'}"
    )
    return 0
