"""``robot-idle setup --hardware F``: write what the stack needs into the servos' EEPROM."""

from __future__ import annotations

import argparse

from robot_idle.bus.hardware_file import load_hardware
from robot_idle.bus.latency_timer import check_latency_timer, status_margin_ms
from robot_idle.bus.tools.assign import assign, find_single_servo
from robot_idle.bus.tools.eeprom_setup import apply_setup, plan_setup
from robot_idle.commands._bus_tools import add_hardware_arguments, confirm, open_bus, say
from robot_idle.errors import ConfigError

# Finding a new servo pings absent ids at several rates: each waits this long (or the adapter's latency).
ASSIGN_STATUS_TIMEOUT_MS = 4.0


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "setup",
        help="write return delay 0, status return level, position mode and angle limits into EEPROM",
        description="Compare each servo's EEPROM with what the stack needs (return delay time from the file, "
        "answers to every instruction, position mode, angle limits = the joint limits through the "
        "file's direction and offset), show the differences, and write them after asking. Torque "
        "is off while writing. Run it again after `calibrate`: the angle limits follow the offsets. "
        "With --assign JOINT: give a new servo (alone on the bus) that joint's id and the bus's baud rate.",
    )
    add_hardware_arguments(p)
    p.add_argument(
        "--assign",
        metavar="JOINT",
        default=None,
        help="set up one new servo, connected alone: give it JOINT's id and the file's baud rate",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.assign is not None:
        return _assign(args)
    bus = open_bus(args)
    backend = bus.backend
    try:
        changes = plan_setup(backend)
        if not changes:
            say("every servo already has the settings the stack needs; nothing to write")
            return 0
        by_servo: dict[int, list] = {}
        for change in changes:
            by_servo.setdefault(change.channel.servo_id, []).append(change)
        servos = len(by_servo)
        say(f"{len(changes)} setting(s) to change on {servos} servo(s):")
        for servo_changes in by_servo.values():
            ch = servo_changes[0].channel
            diff = ", ".join(f"{c.register.name} {c.current} -> {c.wanted}" for c in servo_changes)
            say(f"  id {ch.servo_id:3d} {ch.joint:18s} {diff}")
        say("  why: " + "; ".join(dict.fromkeys(f"{c.register.name}: {c.why}" for c in changes)))
        if not confirm(f"Write these {len(changes)} values into EEPROM (torque goes off meanwhile)?", args.yes):
            say("nothing written")
            return 1
        apply_setup(backend, changes)
        say(f"written and read back: {len(changes)} value(s) on {servos} servo(s)")
        return 0
    finally:
        backend.close()


def _assign(args: argparse.Namespace) -> int:
    hardware = load_hardware(args.hardware)
    if args.assign not in hardware.joints:
        raise ConfigError(
            str(args.hardware),
            "--assign",
            f"no joint {args.assign!r} in the file; joints: {', '.join(hardware.joints)}",
        )
    port = args.port or hardware.bus.port
    latency = check_latency_timer(port)
    say(latency.message())
    timeout_ms = (
        ASSIGN_STATUS_TIMEOUT_MS
        if latency.latency_ms is None
        else max(ASSIGN_STATUS_TIMEOUT_MS, status_margin_ms(latency.latency_ms))
    )
    model = hardware.servo_model(args.assign)
    target = hardware.joints[args.assign].id
    say(f"connect only the {model.name} for {args.assign} to {port} (and power it); looking for it...")
    found = find_single_servo(port, model, timeout_ms, progress=say)
    say(f"found a {model.name} at id {found.servo_id}, {found.baud_bps} bps")
    if (found.servo_id, found.baud_bps) == (target, hardware.bus.baud_bps):
        say(f"it already has {args.assign}'s id {target} and the bus's {hardware.bus.baud_bps} bps; nothing to write")
        return 0
    if not confirm(f"Give it id {target} ({args.assign}) and {hardware.bus.baud_bps} bps?", args.yes):
        say("nothing written")
        return 1
    assign(port, hardware, args.assign, found, timeout_ms)
    say(f"done: {args.assign} answers at id {target}, {hardware.bus.baud_bps} bps. Label it, then the next one")
    return 0
