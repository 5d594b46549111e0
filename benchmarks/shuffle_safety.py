"""Settling shuffles in quiet stance: do they happen on this robot, and how safe are they?

For each mood and seed, runs the alive behaviour (configs/behaviour.yaml as shipped) in MuJoCo for
``--seconds`` and prints one row: fell (ground truth), the shuffle cycles done and given up (the guard),
the cycles that set each foot down on a new place, the capture point's least depth inside the support
sole while a foot was up (the estimate the guard watches; negative: it left the sole and the guard faded
the shuffle out), the loaded soles' largest slip and the free foot's highest lift.

    python benchmarks/shuffle_safety.py --robot tall [--seconds 60] [--seeds 0,1,2] [--moods nervous,tired] [--quick]

``--quick`` (CI): nervous, seed 0, 30 s.
"""

from __future__ import annotations

import argparse

import numpy as np
from commit_id import git_commit  # beside this script

from robot_idle.app.alive import AliveBehaviour, alive_settings
from robot_idle.app.settings import load_settings
from robot_idle.app.simulate import make_safety
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.stand import StandController
from robot_idle.robot.model import RobotModel
from robot_idle.runtime.loop import Loop, TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim
from robot_idle.simulation.telemetry import RunMonitor


class _Watch:
    """The least capture-point depth while a foot is up, and the highest unloaded foot."""

    def __init__(self, alive: AliveBehaviour, stand: StandController, sim: MujocoSim) -> None:
        self.alive, self.stand, self.sim = alive, stand, sim
        self.least_depth_m = np.inf
        self.lift_m = 0.0

    def on_tick(self, tick: TickRecord) -> None:
        last, shuffles = self.alive.last, self.stand.shuffles
        if last is None or last.state is None or shuffles is None:
            return
        depth = shuffles.free_foot_margin_m(last.state.capture_point_m, self.stand.feet)
        if depth is not None:
            self.least_depth_m = min(self.least_depth_m, depth)
        if not last.controller.swing_foot_loaded:
            truth = self.sim.truth()
            self.lift_m = max(self.lift_m, max(float(truth.foot_pos_m[side][2]) for side in Side))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", default="default")
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--seeds", default="0,1,2")
    parser.add_argument("--moods", default="nervous,tired")
    parser.add_argument("--quick", action="store_true", help="CI: nervous, seed 0, 30 s")
    args = parser.parse_args()
    moods, seeds, seconds = args.moods.split(","), [int(s) for s in args.seeds.split(",")], args.seconds
    if args.quick:
        moods, seeds, seconds = ["nervous"], [0], 30.0
    settings = load_settings()
    print(f"settling shuffles, robot {args.robot}, {seconds:g} s per run, commit {git_commit()}", flush=True)
    print(
        f"{'mood':>8}{'seed':>5}{'fell':>5}{'done':>5}{'aborted':>8}{'moved L/R':>10}{'least CP depth mm':>18}"
        f"{'slip mm':>8}{'lift mm':>8}"
    )
    for mood in moods:
        for seed in seeds:
            sim = MujocoSim(RobotModel.load(args.robot))
            alive = AliveBehaviour(sim.robot, alive_settings(settings, mood=mood, live_tuning=False), seed=seed)
            stand = alive.controller.stand
            if not isinstance(stand, StandController) or stand.shuffles is None:
                raise SystemExit(f"{args.robot}: the alive behaviour's quiet stance has no settling shuffles")
            watch, monitor = _Watch(alive, stand, sim), RunMonitor(sim)
            Loop(sim, alive, make_safety(sim.robot, settings), settings.loop.rate_hz, [monitor, watch]).run(seconds)
            shuffles = stand.shuffles
            depth = f"{1000 * watch.least_depth_m:.1f}" if np.isfinite(watch.least_depth_m) else "-"
            print(
                f"{mood:>8}{seed:>5}{'yes' if monitor.fell else 'no':>5}{shuffles.shuffles_done:>5}"
                f"{shuffles.aborted:>8}{shuffles.moved[Side.LEFT]:>6}/{shuffles.moved[Side.RIGHT]:<3}{depth:>18}"
                f"{1000 * monitor.max_stance_slip_m:>8.1f}{1000 * watch.lift_m:>8.1f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
