"""``robot-idle plot``: figures of a recorded run (balance, footsteps, joints, tick timing)."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from robot_idle.simulation.plots import plot_record
from robot_idle.simulation.replay import load_record, replay


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "plot",
        help="PNG figures of a run recorded with `sim --record`",
        description="Replay a record through MuJoCo and draw: CoM, capture point, centre of pressure and the "
        "support polygon over time; footsteps from above; joint targets against their limits; tick timing.",
    )
    p.add_argument("record", type=Path, help="an .npz written by `robot-idle sim --record`")
    p.add_argument("--out", type=Path, default=None, help="directory for the PNGs (default: beside the record)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    record = load_record(args.record)
    rep = replay(record)
    out = args.out if args.out is not None else Path(args.record).parent
    margin = rep.com_margin_m()
    # Ticks with no sole loaded (the first, before contact forms; flight) have no polygon.
    standing = np.isfinite(margin)
    least = f"{1000 * margin[standing].min():.1f} mm" if standing.any() else "-"
    print(
        f"{record.path.name}: {len(record.t_s)} ticks, {record.t_s[-1] - record.t_s[0]:.1f} s; CoM inside the support "
        f"polygon on {100 * np.mean(margin[standing] > 0) if standing.any() else 0:.0f} % of the {standing.sum()} ticks "
        f"with a sole loaded (least margin {least})"
    )
    for path in plot_record(record, rep, out):
        print(f"  {path}")
    return 0
