"""``robot-idle walk-range``: measure how fast the robot walks in each direction, in its own simulation."""

from __future__ import annotations

import argparse

from robot_idle.app.walk_range import Direction, RangeSearch, Trial, measure, write_walk_range
from robot_idle.commands._arg_types import seed_number
from robot_idle.robot.description import resolve_robot_path
from robot_idle.robot.model import RobotModel


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "walk-range",
        help="measure the robot's walking range in simulation (and write it into its description)",
        description="Walk the robot in its simulation forward, backward, left, right and turning both ways, at "
        "the top of the range the gait works out for it and, where a seed falls or a loaded sole slides there, at "
        "shares of it found by bisection. Prints each direction's fastest speed that every seed walked. With "
        "--write it goes into the robot description as walk_range, which then caps every walking command "
        "(sim and run).",
    )
    p.add_argument("--robot", default="default", help="shipped robot name or path to a robot YAML")
    p.add_argument("--seconds", type=float, default=8.0, help="simulated seconds a trial, walking from 1 s")
    p.add_argument("--seeds", type=seed_number, nargs="+", default=[0, 1], help="seeds every trial must walk")
    p.add_argument("--bisections", type=int, default=4, help="halvings of the share of the gait's top")
    p.add_argument("--max-slip-mm", type=float, default=3.0, help="a loaded sole sliding further fails a trial")
    p.add_argument(
        "--directions",
        nargs="+",
        choices=[d.value for d in Direction],
        default=[d.value for d in Direction],
        help="the directions to measure (default: all six); with --write the others keep what the file had",
    )
    p.add_argument("--mood", default=None, help="the mood walked (default: the gestures' default)")
    p.add_argument("--write", action="store_true", help="write walk_range into the robot description")
    p.set_defaults(func=run)


def _unit(direction: Direction) -> str:
    return "rad/s" if direction in (Direction.TURN_LEFT, Direction.TURN_RIGHT) else "m/s"


def _say(trial: Trial) -> None:
    unit = _unit(trial.direction)
    verdict = "fell" if trial.fell else f"slip {trial.slip_mm:.1f} mm"
    print(f"  {trial.direction.value:<10} {trial.speed:.3f} {unit:<5} seed {trial.seed}: {verdict}", flush=True)


def run(args: argparse.Namespace) -> int:
    search = RangeSearch(
        robot=args.robot,
        seconds=args.seconds,
        seeds=tuple(args.seeds),
        bisections=args.bisections,
        max_slip_mm=args.max_slip_mm,
        mood=args.mood,
    )
    path = resolve_robot_path(args.robot)
    print(f"{path}: walking range in simulation, {search.seconds:g} s a trial, seeds {list(search.seeds)}")
    result = measure(search, tuple(Direction(d) for d in args.directions), progress=_say)
    for edge in result.edges:
        unit = _unit(edge.direction)
        if edge.failed is None:
            verdict = f"walked the gait's own top, {edge.walked:.3f} {unit}"
        elif edge.walked > 0.0:
            verdict = f"walked {edge.walked:.3f} {unit}, not {edge.failed:.3f} (the gait's own top {edge.gait_top:.3f})"
        else:
            verdict = f"walked none of the speeds tried, down to {edge.failed:.3f} {unit}: it stands there instead"
        print(f"{edge.direction.value:<10} {verdict}")
    measured = result.walk_range(RobotModel.load(path).description.walk_range)
    print(
        f"walk_range: forward {measured.forward_m_s:.3f}, backward {measured.backward_m_s:.3f}, sideways "
        f"{measured.sideways_m_s:.3f} m/s, turning {measured.turn_rad_s:.3f} rad/s"
    )
    if args.write:
        how = (
            f"robot-idle walk-range, {search.seconds:g} s, seeds {' '.join(map(str, search.seeds))}, "
            f"slip <= {search.max_slip_mm:g} mm"
        )
        write_walk_range(path, measured, how)
        RobotModel.load(path)  # the file as written loads
        print(f"wrote walk_range into {path}")
    else:
        print("(--write puts it into the robot description)")
    return 0
