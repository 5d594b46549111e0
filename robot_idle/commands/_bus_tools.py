"""What the bring-up commands share: opening a hardware file's bus, and asking before writing.

(A module whose name starts with an underscore registers no subcommand.)
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

from robot_idle.app.hardware_factory import load_robot_for, make_backend
from robot_idle.bus.hardware_file import HardwareConfig, load_hardware
from robot_idle.bus.latency_timer import check_latency_timer
from robot_idle.bus.servo_bus import ServoBusBackend
from robot_idle.imu.sources import NoImu
from robot_idle.robot.model import RobotModel


@dataclass
class OpenBus:
    hardware: HardwareConfig
    path: Path
    robot: RobotModel
    backend: ServoBusBackend


def add_hardware_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--hardware", type=Path, required=True, help="hardware file, e.g. hardware/default_dynamixel.yaml"
    )
    parser.add_argument("--port", default=None, help="serial port (overrides the file's bus.port)")
    parser.add_argument("--yes", action="store_true", help="do not ask before writing (for scripts)")


def open_bus(args: argparse.Namespace) -> OpenBus:
    """Load the file and its robot, open the port, ping every servo (named if missing)."""
    path = Path(args.hardware)
    hardware = load_hardware(path)
    robot = load_robot_for(hardware, path)
    backend = make_backend(hardware, path, robot, port=args.port, imu=NoImu(), say=say)
    say(check_latency_timer(backend.port).message())
    try:
        check = backend.connect()
    except BaseException:
        backend.close()
        raise
    say(f"{len(check.found)} servos answering on {backend.port} at {hardware.bus.baud_bps} bps")
    return OpenBus(hardware, path, robot, backend)


def confirm(question: str, assume_yes: bool) -> bool:
    """Ask on the terminal; without one (and without --yes) the answer is no."""
    if assume_yes:
        return True
    if not sys.stdin.isatty():
        say(f"{question} [y/N] no: not a terminal; run with --yes to write without asking")
        return False
    answer = input(f"{question} [y/N] ").strip().lower()
    return answer in ("y", "yes")


def say(message: str) -> None:
    print(message, flush=True)
