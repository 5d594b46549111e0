"""Random pushes with a mood: how often does the default behaviour fall, and what was it doing when pushed?

For each mood and push schedule (``--seeds``), runs the default behaviour for ``--seconds`` with ``--pushes`` 0.1 s
trunk pushes, evenly spaced with a random jitter, each in a random one of the 8 directions and of a random fraction
(``--fraction LO,HI``) of the default behaviour's calm-stance envelope in that direction. Prints one row per run:
fell (ground truth), when, the last push before the fall (direction, impulse, its fraction of the envelope) and what
the quiet stance was doing when that push came (the settling shuffle's phase, and how far the CoM stood from the
middle of the feet toward the push, in sole widths). The envelope is the ``default`` column of a
``benchmarks/push.py --json`` file (``--envelope FILE``), or is bisected here first (to ``--resolution``).

    python benchmarks/random_pushes.py --robot default [--envelope push.json] [--moods nervous,calm] [--seeds 1,2,3]
        [--seconds 60] [--pushes 10] [--fraction 0.4,0.8] [--config behaviour.yaml] [--quick]

``--quick`` (CI): the envelope bisected coarsely, one mood, one schedule, 12 s with two pushes.
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from commit_id import git_commit  # beside this script
from push import DIRECTIONS_DEG, largest_impulse, lipm_bounds_ns  # beside this script

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.geometry.side import Side
from robot_idle.robot.model import RobotModel
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim, Push

FIRST_PUSH_S = 3.0


@dataclass(frozen=True)
class PushContext:
    """What the stance was doing at a push."""

    t_s: float
    shuffle_phase: str  # the settling shuffle's phase, or "quiet"
    com_toward_push_soles: float  # the CoM's offset from the feet's middle along the push, in sole widths


class _AtPushes:
    """Notes the stance's state at each scheduled push (ground truth for the CoM and feet: benchmark only)."""

    def __init__(self, pushes: tuple[Push, ...]) -> None:
        self.pushes = sorted(pushes, key=lambda p: p.t_s)
        self.sim: MujocoSim | None = None
        self.behaviour = None
        self.contexts: list[PushContext] = []

    def on_tick(self, tick: TickRecord) -> None:
        if self.sim is None or self.behaviour is None or len(self.contexts) >= len(self.pushes):
            return
        push = self.pushes[len(self.contexts)]
        truth = self.sim.truth()
        if truth.t_s < push.t_s:
            return
        shuffles = getattr(self.behaviour.controller.stand, "shuffles", None)
        phase = shuffles.phase.name.lower() if shuffles is not None else "none"
        middle = 0.5 * (truth.foot_pos_m[Side.LEFT][:2] + truth.foot_pos_m[Side.RIGHT][:2])
        a = math.radians(push.direction_deg)
        toward = float((truth.com_pos_m[:2] - middle) @ np.array([math.cos(a), math.sin(a)]))
        sole_width_m = self.sim.robot.feet[Side.LEFT].width_m
        self.contexts.append(PushContext(push.t_s, phase, toward / sole_width_m))


def schedule(
    seed: int, count: int, seconds: float, fraction: tuple[float, float], envelope_ns: dict[int, float]
) -> tuple[Push, ...]:
    """``count`` pushes from ``FIRST_PUSH_S`` to 3 s before the end, each at a random direction and fraction."""
    rng = np.random.default_rng(seed)
    spacing = (seconds - FIRST_PUSH_S - 3.0) / max(count, 1)
    pushes = []
    for k in range(count):
        direction = int(rng.choice(sorted(envelope_ns)))
        impulse = float(rng.uniform(*fraction)) * envelope_ns[direction]
        pushes.append(Push(FIRST_PUSH_S + spacing * k + float(rng.uniform(0.0, 0.2 * spacing)), direction, impulse))
    return tuple(pushes)


def load_envelope(path: Path) -> dict[int, float]:
    table = json.loads(path.read_text())["table"]
    return {int(direction): float(row["default"]) for direction, row in table.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", default="default")
    parser.add_argument("--envelope", type=Path, default=None, help="a benchmarks/push.py --json file")
    parser.add_argument("--resolution", type=float, default=0.05, help="bisection grid when no --envelope, N s")
    parser.add_argument("--moods", default="nervous")
    parser.add_argument("--seeds", default="1,2,3,4,5,6")
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--pushes", type=int, default=10)
    parser.add_argument("--fraction", default="0.4,0.8", help="LO,HI of the envelope")
    parser.add_argument("--quick", action="store_true", help="CI: coarse envelope, nervous, one schedule, 12 s")
    parser.add_argument("--config", type=Path, default=None, help="behaviour settings YAML (default: shipped)")
    args = parser.parse_args()
    lo, hi = (float(v) for v in args.fraction.split(","))
    moods = tuple(args.moods.split(","))
    seeds = tuple(int(s) for s in args.seeds.split(","))
    seconds, count, resolution, directions = args.seconds, args.pushes, args.resolution, DIRECTIONS_DEG
    if args.quick:
        moods, seeds, seconds, count, resolution, directions = ("nervous",), (1,), 12.0, 2, 0.25, (0, 90)
    if args.envelope is not None:
        envelope = load_envelope(args.envelope)
    else:
        model = RobotModel.load(args.robot)
        envelope = {
            d: largest_impulse(
                args.robot,
                "default",
                d,
                resolution,
                max(4.0 * lipm_bounds_ns(model, d, (0.0, 0.0), 1.0)[0], 1.0),
                config=args.config,
            )[0]
            for d in directions
        }
    print(
        f"random pushes, robot {args.robot}, {seconds:g} s, {count} pushes at {lo:g}-{hi:g} of the envelope, "
        f"commit {git_commit()}, config {args.config or 'configs/behaviour.yaml'}",
        flush=True,
    )
    print("envelope N s: " + ", ".join(f"{d} deg {v:.3f}" for d, v in sorted(envelope.items())), flush=True)
    print(f"{'mood':>8}{'seed':>5}{'fell':>6}{'at s':>7}  last push before the fall: dir, N s, x envelope, stance then")
    falls = 0
    during_shuffle = 0
    for mood in moods:
        for seed in seeds:
            pushes = schedule(seed, count, seconds, (lo, hi), envelope)
            watcher = _AtPushes(pushes)
            outcome = run_simulation(
                SimOptions(
                    robot=args.robot, seconds=seconds, seed=seed, mood=mood, pushes=pushes, settings_path=args.config
                ),
                extra_observers=(watcher,),
                on_sim_ready=lambda sim, w=watcher: setattr(w, "sim", sim),
                on_behaviour=lambda b, w=watcher: setattr(w, "behaviour", b),
            )
            r = outcome.report
            line = f"{mood:>8}{seed:>5}{'yes' if r.fell else 'no':>6}{(r.fall_time or 0.0) if r.fell else 0.0:>7.2f}  "
            if r.fell:
                falls += 1
                before = [(p, c) for p, c in zip(watcher.pushes, watcher.contexts, strict=False) if p.t_s < r.fall_time]
                if before:
                    p, c = before[-1]
                    during_shuffle += int(c.shuffle_phase != "quiet")
                    line += (
                        f"{p.direction_deg:g} deg, {p.impulse_ns:.2f} N s, {p.impulse_ns / envelope[int(p.direction_deg)]:.2f}"
                        f" x, at {p.t_s:.2f} s: shuffle {c.shuffle_phase}, CoM {c.com_toward_push_soles:+.2f} soles toward it"
                    )
            print(line, flush=True)
    print(
        f"falls: {falls} of {len(moods) * len(seeds)} runs; {during_shuffle} of them pushed during a settling shuffle"
    )


if __name__ == "__main__":
    main()
