"""``robot-idle torque-off``: make every servo limp, with or without a hardware file."""

from __future__ import annotations

import argparse
from pathlib import Path

from robot_idle.app.hardware_factory import load_robot_for, make_backend
from robot_idle.bus.hardware_file import load_hardware
from robot_idle.bus.tools.scan import scan_passes
from robot_idle.commands._bus_tools import say
from robot_idle.errors import ConfigError
from robot_idle.imu.sources import NoImu
from robot_idle.servos.catalogue import catalogue


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "torque-off",
        help="turn the torque off on every servo (hold the robot: it goes limp)",
        description="With --hardware: one broadcast, then each servo of the file is asked and told again if it "
        "did not listen. Without it: a broadcast on --port at --baud for the --vendor's protocols "
        "(no servo is asked back: the ids are unknown).",
    )
    p.add_argument("--hardware", type=Path, default=None, help="hardware file (its port, baud and servos)")
    p.add_argument("--port", default=None, help="serial port (overrides the file's; needed without --hardware)")
    p.add_argument("--vendor", choices=["dynamixel", "feetech"], default=None, help="without --hardware: the vendor")
    p.add_argument("--baud", type=int, default=1_000_000, help="without --hardware: the baud rate (default 1000000)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.hardware is not None:
        return _with_file(args)
    if args.port is None or args.vendor is None:
        raise ConfigError("torque-off", "--port/--vendor", "give --hardware FILE, or both --port and --vendor")
    return _broadcast(args)


def _with_file(args: argparse.Namespace) -> int:
    hardware = load_hardware(args.hardware)
    robot = load_robot_for(hardware, Path(args.hardware))
    messages: list[str] = []
    backend = make_backend(hardware, Path(args.hardware), robot, port=args.port, imu=NoImu(), say=messages.append)
    try:
        backend.open_port()
        backend.torque_off()
    finally:
        backend.link.close()
    for message in messages:
        say(message)
    unconfirmed = len(backend.torque_unconfirmed)
    say(
        f"torque off on {backend.port}: {len(backend.channels) - unconfirmed} of {len(backend.channels)} servos confirmed"
    )
    return 0 if unconfirmed == 0 else 1


def _broadcast(args: argparse.Namespace) -> int:
    sent = []
    for scan in scan_passes([args.vendor], [args.baud]):
        addresses = {
            m.register("torque_enable").address: m.register("torque_enable")
            for m in catalogue().models.values()
            if m.protocol in scan.protocols
        }
        for baud in scan.bauds_bps:
            link = scan.make_link(args.port, baud, 4.0)
            link.open()
            try:
                for register in addresses.values():
                    link.broadcast_write(register.address, link.encode(register, 0))
                    sent.append(f"{scan.name} at {baud} bps (address {register.address})")
            finally:
                link.close()
    if not sent:
        raise ConfigError("--baud", str(args.baud), f"no {args.vendor} protocol runs at that rate")
    say("torque-off broadcast sent: " + "; ".join(sent) + " (servos do not answer a broadcast)")
    return 0
