"""``robot-idle init MODEL.xml [-o robot.yaml]``: draft a robot description from an MJCF."""

from __future__ import annotations

import argparse
from pathlib import Path

from robot_idle.errors import ConfigError
from robot_idle.robot.draft import draft_description


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "init",
        help="draft a robot description (robot.yaml) from an MJCF, every guess marked",
        description="Read an MJCF and write a complete robot description: trunk, limbs, soles, hands, gaze, "
        "limits, servos, IMU and a stance. Guesses are marked GUESS in the file; then run `robot-idle check`.",
    )
    p.add_argument("mjcf", type=Path, help="the robot's MJCF (a URDF converts with MuJoCo's `compile` tool)")
    p.add_argument(
        "-o", "--output", type=Path, default=None, help="where to write (default: robot.yaml beside the MJCF)"
    )
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    mjcf: Path = args.mjcf
    if not mjcf.is_file():
        raise ConfigError(str(mjcf), "", "file not found")
    output: Path = args.output if args.output is not None else mjcf.parent / "robot.yaml"
    if output.exists() and not args.force:
        raise ConfigError(str(output), "", "exists already; pass --force to overwrite it, or -o another path")
    draft = draft_description(mjcf, output)
    output.parent.mkdir(parents=True, exist_ok=True)
    output.write_text(draft.text(), encoding="utf-8")
    guesses = draft.guesses
    print(f"{output}: drafted from {mjcf} ({len(guesses)} guess{'es' if len(guesses) != 1 else ''} to check)")
    for guess in guesses:
        print(f"  GUESS {guess}")
    print(f"next: robot-idle check {output}")
    return 0
