"""Walk seeds: one walk command over several seeds, with settings edits, to compare a lever's distribution.

A fast walk is chaotic. On sim/default at 0.3 m/s, ``walk.speed_up_sole_share`` 0.07 instead of 0.08 turns seed
5's largest loaded-sole slip from 19.0 to 2.1 mm, and 0.06 makes seed 4 fall (docs/walking.md). A single seed
cannot tell a lever from luck; this tool prints per seed and over all of them how each setting does:
- falls;
- achieved speed and tracking error;
- the largest loaded-sole slip over the run (as benchmarks/walk.py counts it);
- the largest from ``--after-s`` on (the steady gait, the speed-up left out);
- when the worst loaded phase began.

    python benchmarks/walk_seeds.py [--robot default] [--walk 0.3] [--seeds 0-7] [--seconds 20]
        [--set walk.speed_up_sole_share=0.07 ...] [--after-s 6.5] [--quick]

``--set KEY=NUMBER`` rewrites a plain number of the shipped configs/behaviour.yaml in a scratch copy (the tuner's
patcher: an unknown or absent key is a one-line error naming it); repeat it for more keys.
"""

from __future__ import annotations

import argparse
import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from commit_id import git_commit  # beside this script

from robot_idle.app.settings import default_settings_path, load_settings
from robot_idle.app.simulate import SimOptions
from robot_idle.app.tune_space import set_in_text
from robot_idle.app.walk_command import parse_walk
from robot_idle.app.walk_measure import measure_walk, tracking_error
from robot_idle.errors import ConfigError
from robot_idle.geometry.side import Side
from robot_idle.runtime.loop import TickObserver, TickRecord
from robot_idle.simulation.gait_probe import LOADED_FRACTION
from robot_idle.simulation.mujoco_backend import MujocoSim

GOAL_SLIP_MM = 3.0  # issue 11's loaded-foot slip goal
QUICK_S = 5.0


@dataclass
class LoadedPhases:
    """Each loaded phase of each sole (>= LOADED_FRACTION of the weight): when it began and how far it slid (truth,
    the same count as GaitProbe's largest slip)."""

    sim: MujocoSim
    phases: list[tuple[float, float]] = field(default_factory=list)  # (start s, slip m), closed phases
    _open: dict[Side, tuple[float, np.ndarray, float]] = field(default_factory=dict)  # start, anchor, slip

    def on_tick(self, tick: TickRecord) -> None:
        truth = self.sim.truth()
        loaded = LOADED_FRACTION * self.sim.robot_mass_kg * 9.81
        for side in Side:
            pos = np.asarray(truth.foot_pos_m[side][:2], dtype=float)
            if truth.foot_normal_force_n[side] >= loaded:
                start, anchor, slip = self._open.get(side, (truth.t_s, pos.copy(), 0.0))
                self._open[side] = (start, anchor, max(slip, float(np.linalg.norm(pos - anchor))))
            elif side in self._open:
                start, _, slip = self._open.pop(side)
                self.phases.append((start, slip))

    def all_phases(self) -> list[tuple[float, float]]:
        return self.phases + [(start, slip) for start, _, slip in self._open.values()]


@dataclass(frozen=True)
class SeedRow:
    seed: int
    fell_s: float | None
    achieved: tuple[float, float, float]
    tracking: float
    slip_mm: float
    slip_after_mm: float
    worst_at_s: float


def settings_file(edits: list[str], scratch: Path) -> Path | None:
    """The shipped behaviour settings with ``KEY=NUMBER`` edits, written to ``scratch`` and validated."""
    if not edits:
        return None
    base = default_settings_path()
    text = base.read_text(encoding="utf-8")
    for edit in edits:
        key, sep, value = edit.partition("=")
        if not sep:
            raise SystemExit(f"walk_seeds: --set {edit!r}: give KEY=NUMBER")
        try:
            number = float(value)
        except ValueError:
            raise SystemExit(f"walk_seeds: --set {key}: {value!r} is not a number") from None
        try:
            text = set_in_text(text, str(base), key.strip(), number)
        except ConfigError as exc:
            raise SystemExit(f"walk_seeds: --set {edit}: {exc}") from None
    path = scratch / "behaviour.yaml"
    path.write_text(text, encoding="utf-8")
    try:
        load_settings(path)  # an unknown key or a value out of its range: one line here, before any run
    except ConfigError as exc:
        raise SystemExit(f"walk_seeds: --set {' '.join(edits)}: {exc}") from None
    return path


def run_seed(
    robot: str, walk: tuple[float, float, float], seconds: float, seed: int, after_s: float, config: Path | None
) -> SeedRow:
    phases: list[LoadedPhases] = []

    def ready(sim: MujocoSim) -> list[TickObserver]:
        phases.append(LoadedPhases(sim))
        return [phases[0]]

    run = measure_walk(SimOptions(robot=robot, seconds=seconds, seed=seed, settings_path=config), walk, ready)
    m = run.measurement
    done = phases[0].all_phases() if phases else []
    worst = max(done, key=lambda p: p[1], default=(math.nan, 0.0))
    after = max((slip for start, slip in done if start >= after_s), default=0.0)
    return SeedRow(
        seed=seed,
        fell_s=m.fall_s if m.fell else None,
        achieved=m.achieved,
        tracking=tracking_error(m.command, m.achieved),
        slip_mm=m.slip_mm,
        slip_after_mm=round(1000.0 * after, 2),
        worst_at_s=worst[0],
    )


def parse_seeds(text: str) -> list[int]:
    """``0-7`` or ``0,2,5`` (or both: ``0-3,9``)."""
    out: list[int] = []
    for part in text.split(","):
        lo, sep, hi = part.partition("-")
        try:
            out.extend(range(int(lo), int(hi) + 1) if sep else [int(lo)])
        except ValueError:
            raise SystemExit(f"walk_seeds: --seeds {text!r}: give numbers like 0-7 or 0,2,5") from None
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", default="default")
    ap.add_argument("--walk", default="0.3", help="vx[,vy,wz]")
    ap.add_argument("--seeds", default="0-7")
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--after-s", type=float, default=6.5, help="the steady gait's slip counts phases from here")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=NUMBER", help="a configs/behaviour.yaml edit")
    ap.add_argument("--quick", action="store_true", help=f"a smoke run: seed 0, {QUICK_S:g} s")
    args = ap.parse_args()
    seeds = [0] if args.quick else parse_seeds(args.seeds)
    seconds = QUICK_S if args.quick else args.seconds
    walk = parse_walk(args.walk)
    command = (walk.vx_m_s, walk.vy_m_s, walk.wz_rad_s)
    with tempfile.TemporaryDirectory() as scratch:
        config = settings_file(args.set, Path(scratch))
        print(
            f"{args.robot} walk {args.walk}, {seconds:g} s, seeds {args.seeds if not args.quick else '0'}, "
            f"commit {git_commit()}; edits: {' '.join(args.set) or 'none'}"
        )
        print(
            f" seed | fell at s | achieved m/s | tracking | slip mm | from {args.after_s:4.1f} s | worst phase from s"
        )
        rows = []
        for seed in seeds:
            r = run_seed(args.robot, command, seconds, seed, args.after_s, config)
            rows.append(r)
            fell = f"{r.fell_s:9.2f}" if r.fell_s is not None else "        -"
            print(
                f" {r.seed:4d} | {fell} | {r.achieved[0]:+12.3f} | {100 * r.tracking:7.1f}% | {r.slip_mm:7.2f} | "
                f"{r.slip_after_mm:11.2f} | {r.worst_at_s:6.2f}",
                flush=True,
            )
    stood = [r for r in rows if r.fell_s is None]
    under = [r for r in stood if r.slip_mm < GOAL_SLIP_MM]
    summary = f"seeds {len(rows)}: falls {len(rows) - len(stood)}; under {GOAL_SLIP_MM:g} mm {len(under)}"
    if stood:
        median = float(np.median([r.slip_mm for r in stood]))
        median_after = float(np.median([r.slip_after_mm for r in stood]))
        summary += (
            f"; slip of those that stood: median {median:.2f} mm (from {args.after_s:g} s: {median_after:.2f} mm)"
        )
    print(summary)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
