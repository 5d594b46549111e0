"""Fixed pushes inside the envelope: survived, steps and the stance slip after the recovery, per impulse and seed.

benchmarks/push.py bisects each direction's envelope and reports one "slip after" figure, the draw at the
bisection's last survived impulse. The slip after a recovery is chaotic in the impulse (pushes 0.01 N s apart
differ by 2-4 mm on sim/tall sideways), so the issue's "< 3 mm after every recovery" needs a sweep: each
direction x impulse x seed is one trial of push.py (0.1 s trunk push at 1 s, calm mood, 3 s to settle; slip after
= loaded soles from 1.5 s after the push on, ground truth), and the summary counts the trials at 3 mm or more.

    python benchmarks/push_sweep.py --robot tall --directions 180 --impulses 1.6:2.15:0.05 --seeds 1,2,3
    python benchmarks/push_sweep.py --robot tall --directions 90,270 --impulses 2.8:3.39:0.05,3.39 --seeds 1,2,3

``--impulses``: comma-separated values or start:stop:step ranges (stop included). ``--quick`` (CI): one
direction, two impulses, one seed.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict, dataclass
from pathlib import Path

from commit_id import git_commit  # beside this script
from push import trial  # beside this script

SLIP_LIMIT_MM = 3.0  # the "stance slip after a recovery < 3 mm"


@dataclass(frozen=True)
class Row:
    direction_deg: float
    impulse_ns: float
    seed: int
    survived: bool
    steps: int
    slip_after_mm: float


def parse_impulses(text: str) -> list[float]:
    """``"1.6:2.15:0.05,3.39"`` -> [1.6, 1.65, ..., 2.15, 3.39] (a range's stop is included)."""
    values: list[float] = []
    for part in text.split(","):
        if not part:
            continue
        if ":" in part:
            start, stop, step = (float(v) for v in part.split(":"))
            if step <= 0.0:
                raise SystemExit(f"--impulses: step of {part!r} must be positive")
            n = int(round((stop - start) / step))
            values.extend(round(start + k * step, 6) for k in range(n + 1))
        else:
            values.append(float(part))
    return values


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", default="default")
    parser.add_argument("--directions", default="180", help="comma-separated degrees")
    parser.add_argument("--impulses", default="0.8:1.0:0.05", help="N s: values and start:stop:step ranges")
    parser.add_argument("--seeds", default="1,2,3")
    parser.add_argument("--quick", action="store_true", help="CI: the first direction, two impulses, seed 1")
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--config", type=Path, default=None, help="behaviour settings YAML (default: shipped)")
    args = parser.parse_args()
    directions = [float(d) for d in args.directions.split(",") if d]
    impulses = parse_impulses(args.impulses)
    seeds = [int(s) for s in args.seeds.split(",") if s]
    if args.quick:
        directions, impulses, seeds = directions[:1], impulses[:2], seeds[:1]
    rows: list[Row] = []
    for direction in directions:
        for seed in seeds:
            for impulse in impulses:
                t = trial(args.robot, "default", direction, impulse, seed=seed, config=args.config)
                steps = int(t.balance.get("steps", 0))
                rows.append(Row(direction, impulse, seed, t.survived, steps, t.slip_after_mm))
    summary: dict[str, dict[str, object]] = {}
    for direction in directions:
        mine = [r for r in rows if r.direction_deg == direction]
        stood = [r.slip_after_mm for r in mine if r.survived]
        summary[f"{direction:g}"] = dict(
            trials=len(mine),
            survived=len(stood),
            over_limit=sum(s >= SLIP_LIMIT_MM for s in stood),
            mean_mm=round(sum(stood) / len(stood), 2) if stood else None,
            max_mm=max(stood) if stood else None,
        )
    result = dict(robot=args.robot, commit=git_commit(), config=str(args.config or "configs/behaviour.yaml"))
    if args.json:
        print(json.dumps(dict(result, summary=summary, trials=[asdict(r) for r in rows]), indent=2))
        return
    print(f"fixed pushes, robot {args.robot}, commit {result['commit']}, config {result['config']}")
    print(f"{'dir':>5}{'N s':>8}{'seed':>5}{'stood':>6}{'steps':>6}{'after mm':>9}")
    for r in rows:
        mark = " *" if r.survived and r.slip_after_mm >= SLIP_LIMIT_MM else ""
        print(
            f"{r.direction_deg:>5g}{r.impulse_ns:>8.3f}{r.seed:>5}{'yes' if r.survived else 'FELL':>6}"
            f"{r.steps:>6}{r.slip_after_mm:>9.2f}{mark}"
        )
    print(f"{'dir':>5}{'trials':>7}{'stood':>6}{'>= 3 mm':>8}{'mean':>6}{'max':>6}")
    for d, s in summary.items():
        mean = "-" if s["mean_mm"] is None else f"{s['mean_mm']:.2f}"
        top = "-" if s["max_mm"] is None else f"{s['max_mm']:.2f}"
        print(f"{d:>5}{s['trials']:>7}{s['survived']:>6}{s['over_limit']:>8}{mean:>6}{top:>6}")


if __name__ == "__main__":
    main()
