"""Quiet stance: does the default behaviour ever topple a robot standing with a mood and no push?

For each mood and seed, runs the default behaviour (balance controller as configs/behaviour.yaml ships
it: gestures, weight shifts, settling shuffles, corrective steps) in MuJoCo for ``--seconds`` and prints
one row: fell (ground truth), the fall the controller detected, the corrective steps it took (with the
largest foot travel: a shuffle's free foot put down early travels a few millimetres), and the loaded
soles' largest slip.

    python benchmarks/quiet_stance.py --robot default [--seconds 300] [--seeds 0,1,2] [--moods calm,bored] [--quick]

``--quick`` (CI): two moods, one seed, 20 s.
"""

from __future__ import annotations

import argparse
import time

from commit_id import git_commit  # beside this script

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.pipeline.gestures.moods import load_mood_library

QUICK_MOODS = ("calm", "nervous")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", default="default")
    parser.add_argument("--seconds", type=float, default=300.0)
    parser.add_argument("--seeds", default="0,1,2")
    parser.add_argument("--moods", default=None, help="comma-separated (default: every mood in the library)")
    parser.add_argument("--quick", action="store_true", help="CI: calm and nervous, seed 0, 20 s")
    args = parser.parse_args()
    moods = tuple(args.moods.split(",")) if args.moods else load_mood_library().names
    seeds = tuple(int(s) for s in args.seeds.split(","))
    seconds = args.seconds
    if args.quick:
        moods, seeds, seconds = QUICK_MOODS, (0,), 20.0
    print(f"quiet stance, robot {args.robot}, {seconds:g} s per run, commit {git_commit()}", flush=True)
    print(f"{'mood':>8}{'seed':>5}{'fell':>6}{'detected':>10}{'steps':>6}{'travel mm':>10}{'slip mm':>8}{'cpu s':>7}")
    falls = 0
    for mood in moods:
        for seed in seeds:
            t0 = time.process_time()
            outcome = run_simulation(SimOptions(robot=args.robot, seconds=seconds, seed=seed, mood=mood))
            r = outcome.report
            balance = r.extra.get("balance") or {}
            records = balance.get("step_records") or []
            travel = max((float(s["travel_mm"]) for s in records), default=0.0)
            detected = balance.get("fall_detected_s")
            falls += int(r.fell)
            print(
                f"{mood:>8}{seed:>5}{'yes' if r.fell else 'no':>6}"
                f"{'-' if detected is None else f'{detected:.1f} s':>10}{len(records):>6}{travel:>10.1f}"
                f"{r.max_stance_slip_mm:>8.1f}{time.process_time() - t0:>7.0f}",
                flush=True,
            )
    print(f"falls: {falls} of {len(moods) * len(seeds)} runs")


if __name__ == "__main__":
    main()
