"""Tick-to-tick chatter of the joint targets in quiet stance: the second difference of the targets sent.

For each mood, runs quiet stance (no push) for ``--seconds`` with the default behaviour, with the
ankle strategy off, and the position-hold baseline, and prints the worst joint's 99th percentile of
|q[k+1] - 2 q[k] + q[k-1]| of the sent targets (mrad) and which joint it is (robot_idle/app/
chatter_measure.py). A target that alternates tick to tick is a buzz on a real servo; one encoder step
is the floor the quantised targets reach anyway.

    python benchmarks/chatter.py --robot default [--seconds 8] [--moods calm,nervous] [--seed 0] [--quick]

``--quick`` (CI): the calm mood, 4 s.
"""

from __future__ import annotations

import argparse
import time

from commit_id import git_commit  # beside this script

from robot_idle.app.chatter_measure import measure_chatter
from robot_idle.app.simulate import SimOptions
from robot_idle.robot.model import RobotModel

COLUMNS: dict[str, tuple[str, tuple[tuple[str, bool], ...]]] = {
    "default": ("alive", ()),
    "no_ankle": ("alive", (("ankle", False),)),
    "hold": ("hold", ()),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", default="default")
    parser.add_argument("--seconds", type=float, default=8.0)
    parser.add_argument("--moods", default="calm", help="comma-separated")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--quick", action="store_true", help="CI: calm, 4 s")
    args = parser.parse_args()
    moods = [m for m in args.moods.split(",") if m]
    seconds = args.seconds
    if args.quick:
        moods, seconds = ["calm"], 4.0
    step_mrad = 1000.0 * float(RobotModel.load(args.robot).encoder_step_rad.max())
    print(
        f"joint-target second difference, p99 of the worst joint (mrad), quiet stance {seconds:g} s, seed {args.seed}, "
        f"robot {args.robot} (encoder step {step_mrad:.2f} mrad), commit {git_commit()}",
        flush=True,
    )
    print(f"{'mood':>8}" + "".join(f"{c:>24}" for c in COLUMNS) + f"{'cpu s':>7}")
    for mood in moods:
        t0 = time.process_time()
        cells = []
        for behaviour, strategies in COLUMNS.values():
            c = measure_chatter(
                SimOptions(
                    robot=args.robot,
                    seconds=seconds,
                    seed=args.seed,
                    behaviour=behaviour,
                    mood=mood if behaviour != "hold" else None,
                    strategies=strategies,
                )
            )
            cells.append(f"{1000.0 * c.p99_rad:.1f} {c.joint}{' (fell)' if c.fell else ''}")
        print(f"{mood:>8}" + "".join(f"{cell:>24}" for cell in cells) + f"{time.process_time() - t0:>7.0f}", flush=True)


if __name__ == "__main__":
    main()
