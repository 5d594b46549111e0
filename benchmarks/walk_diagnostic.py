"""What the walk diagnostics (walk_landing.py, walk_slip.py, walk_stance_goal.py) share: their common
options and one walk on a constant command from the walk benchmark's start time."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

from robot_idle.app.simulate import SimOptions, SimOutcome, run_simulation
from robot_idle.app.walk_command import ConstantCommand, parse_walk
from robot_idle.app.walk_measure import START_S
from robot_idle.runtime.behaviour import Behaviour
from robot_idle.runtime.loop import TickObserver
from robot_idle.simulation.mujoco_backend import MujocoSim
from robot_idle.simulation.scene import TERRAINS

QUICK_S = 4.0  # --quick: a smoke run


def walk_parser(description: str, walk: str, seconds: float) -> argparse.ArgumentParser:
    """--robot, --walk (default ``walk``), --seconds (default ``seconds``), --seed, --terrain, --quick; add the
    script's own."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--robot", default="default")
    ap.add_argument(
        "--terrain",
        choices=sorted(TERRAINS),
        default=None,
        help="the ground (as robot-idle sim --terrain; default: the robot's own floor); the seed also lays the tiles",
    )
    ap.add_argument("--walk", default=walk)
    ap.add_argument("--seconds", type=float, default=seconds)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--quick", action="store_true", help=f"a smoke run: {QUICK_S:g} s")
    ap.add_argument(
        "--settings", type=Path, default=None, help="a behaviour settings YAML (as robot-idle sim --settings)"
    )
    return ap


def run_label(args: argparse.Namespace) -> str:
    """The run's first words in each diagnostic's report: robot, command, seed and the ground when one is asked for."""
    ground = f" on {args.terrain}" if args.terrain else ""
    return f"{args.robot} walk {args.walk} seed {args.seed}{ground}"


def run_walk(
    args: argparse.Namespace,
    seconds: float,
    observer: TickObserver,
    on_sim_ready: Callable[[MujocoSim], None],
    on_behaviour: Callable[[Behaviour], None] | None = None,
) -> SimOutcome:
    """Walk ``args.walk`` (from START_S) for ``seconds`` on ``args.robot`` and ``args.terrain`` with ``args.seed``,
    ``observer`` watching."""
    return run_simulation(
        SimOptions(
            robot=args.robot,
            seconds=seconds,
            seed=args.seed,
            terrain=args.terrain,
            settings_path=args.settings,
            walk=ConstantCommand(parse_walk(args.walk), start_s=START_S),
        ),
        extra_observers=(observer,),
        on_sim_ready=on_sim_ready,
        on_behaviour=on_behaviour,
    )
