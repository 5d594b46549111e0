"""Where one push's "slip after the recovery" comes from: the sole's centre against its four corners.

benchmarks/push.py counts the slip after a recovery as the largest drift of a loaded sole's centre (normal force at
least 0.15 of the weight, from 1.5 s after the push on) from where that sole was when it was first loaded. A sole that
is set down on one corner and then rolls flat about that corner moves its centre by up to half its diagonal times the
angle it turns through, while the corner that carries it stays put: that is a landing, not a slide. This script runs
one of push.py's trials (same push, mood, settle time and slip rule), finds the sole and the loaded stretch that give
the slip figure, and prints and plots, over that stretch, how far the centre and each corner moved, the corners'
heights and the sole's roll, pitch and yaw (ground truth). The lowest corner when the sole was first loaded is the
one it landed on; if that corner moved far less than the centre, the figure is the sole turning about it. It also lists
every loaded stretch that drifts 0.5 mm or more: a push can slip more than once (its figure is the largest).

    python benchmarks/slip_after.py --robot tall --dir 270 --impulse 3.25 --seed 3 --out /tmp/slip.png

``--quick`` (CI): a short run of a small push; it checks the script runs, not a figure.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from commit_id import git_commit  # beside this script
from push import MOOD, PUSH_AT_S, RECOVERED_AFTER_S, SETTLE_S  # beside this script

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.geometry.side import Side
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim, Push

LOADED_SHARE = 0.15  # push.py's loaded sole: normal force at least this share of the weight
CORNERS = ("toe +y", "toe -y", "heel +y", "heel -y")


@dataclass(frozen=True)
class Sample:
    t_s: float
    force_n: float
    centre_m: np.ndarray  # (3,) world
    corners_m: np.ndarray  # (4, 3) world, in CORNERS' order
    roll_pitch_yaw_rad: tuple[float, float, float]


class _SoleTrace:
    """Each sole's pose, corners and normal force every tick (ground truth)."""

    def __init__(self) -> None:
        self.sim: MujocoSim | None = None
        self.samples: dict[Side, list[Sample]] = {side: [] for side in Side}

    def on_tick(self, tick: TickRecord) -> None:
        sim = self.sim
        if sim is None:
            return
        truth = sim.truth()
        for side in Side:
            foot = sim.robot.feet[side]
            pos, rot = foot.frame.pose(sim.data)
            half = np.array([[sx * foot.length_m / 2, sy * foot.width_m / 2, 0.0] for sx in (1, -1) for sy in (1, -1)])
            roll = math.atan2(rot[2, 1], rot[2, 2])
            pitch = -math.asin(max(-1.0, min(1.0, float(rot[2, 0]))))
            yaw = math.atan2(rot[1, 0], rot[0, 0])
            self.samples[side].append(
                Sample(truth.t_s, float(truth.foot_normal_force_n[side]), pos, pos + half @ rot.T, (roll, pitch, yaw))
            )


@dataclass(frozen=True)
class Stretch:
    """The loaded stretch of one sole that gives the slip figure: from its settling sample to its largest drift."""

    side: Side
    settled: int  # index into that sole's samples
    worst: int
    end: int  # the stretch's last loaded sample

    def slip_m(self, samples: list[Sample]) -> float:
        return float(np.linalg.norm(samples[self.worst].centre_m[:2] - samples[self.settled].centre_m[:2]))


def _drift(rows: list[Sample], settled: int, k: int) -> float:
    return float(np.linalg.norm(rows[k].centre_m[:2] - rows[settled].centre_m[:2]))


def loaded_stretches(samples: dict[Side, list[Sample]], weight_n: float, from_s: float) -> list[Stretch]:
    """Every loaded stretch of every sole from ``from_s`` on (push.py's rule), each with where its largest drift was."""
    found: list[Stretch] = []
    for side, rows in samples.items():
        settled: int | None = None
        worst = 0
        for k, s in enumerate(rows):
            if s.t_s < from_s:
                continue
            if s.force_n >= LOADED_SHARE * weight_n:
                if settled is None:
                    settled, worst = k, k
                elif _drift(rows, settled, k) > _drift(rows, settled, worst):
                    worst = k
                if k < len(rows) - 1:
                    continue
                end = k
            elif settled is None:
                continue
            else:
                end = k - 1
            found.append(Stretch(side, settled, worst, end))
            settled = None
    return found


def worst_stretch(samples: dict[Side, list[Sample]], weight_n: float, from_s: float) -> Stretch | None:
    """push.py's slip-after rule, keeping where the largest drift was (None: no sole was loaded after ``from_s``)."""
    best: Stretch | None = None
    best_m = -1.0
    for stretch in loaded_stretches(samples, weight_n, from_s):
        if stretch.slip_m(samples[stretch.side]) > best_m:
            best, best_m = stretch, stretch.slip_m(samples[stretch.side])
    return best


def _print_stretches(samples: dict[Side, list[Sample]], weight_n: float, from_s: float) -> None:
    """Every loaded stretch that drifts 0.5 mm or more: a push can slip in more than one (the figure is the largest)."""
    print("every loaded stretch after the recovery that drifts 0.5 mm or more (* at 3 mm or more):")
    print(f"{'sole':>6}{'loaded, s':>14}{'load':>6}{'pitch':>8}{'top mm':>8}{'yaw by worst':>13}{'drift mm':>9}")
    for st in loaded_stretches(samples, weight_n, from_s):
        rows = samples[st.side]
        slip_mm = 1000 * st.slip_m(rows)
        if slip_mm < 0.5:
            continue
        s0, sw = rows[st.settled], rows[st.worst]
        yaw = sw.roll_pitch_yaw_rad[2] - s0.roll_pitch_yaw_rad[2]
        mark = " *" if slip_mm >= 3.0 else ""
        print(
            f"{st.side.value:>6}{s0.t_s:>7.2f}-{rows[st.end].t_s:<6.2f}{s0.force_n / weight_n:>6.2f}"
            f"{s0.roll_pitch_yaw_rad[1]:>+8.3f}{1000 * float(s0.corners_m[:, 2].max()):>8.1f}{yaw:>+13.3f}{slip_mm:>9.2f}{mark}"
        )


def _plot(rows: list[Sample], stretch: Stretch, weight_n: float, title: str, out: Path) -> None:
    lo, hi = max(0, stretch.settled - 25), min(len(rows), stretch.end + 25)
    t = np.array([s.t_s for s in rows[lo:hi]])
    fig, ax = plt.subplots(4, 1, figsize=(8, 11), sharex=True)
    ax[0].plot(t, [s.force_n / weight_n for s in rows[lo:hi]], label="normal force / weight")
    ax[0].axhline(LOADED_SHARE, ls=":", c="k", label=f"{LOADED_SHARE} (counted as loaded)")
    ax[0].set_title(title, fontsize=9)
    for c, name in enumerate(CORNERS):
        ax[1].plot(t, [1000 * s.corners_m[c, 2] for s in rows[lo:hi]], label=name)
    ax[1].plot(t, [1000 * s.centre_m[2] for s in rows[lo:hi]], "k--", label="centre")
    ax[1].set_ylabel("height, mm")
    for i, name in enumerate(("roll", "pitch", "yaw - yaw when loaded")):
        zero = rows[stretch.settled].roll_pitch_yaw_rad[i] if i == 2 else 0.0
        ax[2].plot(t, [s.roll_pitch_yaw_rad[i] - zero for s in rows[lo:hi]], label=name)
    ax[2].set_ylabel("rad")
    s0 = rows[stretch.settled]
    span = rows[stretch.settled : stretch.end + 1]
    ts = [s.t_s for s in span]
    ax[3].plot(ts, [1000 * np.linalg.norm(s.centre_m[:2] - s0.centre_m[:2]) for s in span], "k--", label="centre")
    for c, name in enumerate(CORNERS):
        ax[3].plot(ts, [1000 * np.linalg.norm(s.corners_m[c, :2] - s0.corners_m[c, :2]) for s in span], label=name)
    ax[3].axhline(3.0, ls=":", c="r", label="3 mm")
    ax[3].set_ylabel("moved since loaded, mm")
    ax[3].set_xlabel("t, s")
    for a in ax:
        a.axvline(s0.t_s, c="grey", lw=0.5)
        a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=80)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", default="default")
    parser.add_argument("--dir", type=float, default=0.0)
    parser.add_argument("--impulse", type=float, default=1.24)
    parser.add_argument("--seed", type=int, default=2)
    parser.add_argument("--config", type=Path, default=None, help="behaviour settings YAML (default: shipped)")
    parser.add_argument("--out", type=Path, default=Path("slip_after.png"))
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    impulse = args.impulse / 4 if args.quick else args.impulse
    seconds = PUSH_AT_S + (RECOVERED_AFTER_S + 0.5 if args.quick else SETTLE_S)
    trace = _SoleTrace()
    run_simulation(
        SimOptions(
            robot=args.robot,
            seconds=seconds,
            seed=args.seed,
            mood=MOOD,
            pushes=(Push(PUSH_AT_S, args.dir, impulse),),
            settings_path=args.config,
        ),
        extra_observers=(trace,),
        on_sim_ready=lambda sim: setattr(trace, "sim", sim),
    )
    if trace.sim is None:
        raise SystemExit("slip_after.py: the simulation never started")
    weight_n = trace.sim.robot_mass_kg * 9.81
    stretch = worst_stretch(trace.samples, weight_n, PUSH_AT_S + RECOVERED_AFTER_S)
    head = f"{args.robot}, {args.dir:g} deg, {impulse:g} N s, seed {args.seed}, commit {git_commit()}"
    if stretch is None:
        print(f"{head}: no sole was loaded after the recovery")
        return
    rows = trace.samples[stretch.side]
    s0, sw = rows[stretch.settled], rows[stretch.worst]
    landed_on = int(np.argmin(s0.corners_m[:, 2]))
    print(head)
    print(
        f"slip after {1000 * stretch.slip_m(rows):.2f} mm: {stretch.side.value} sole, loaded at {s0.t_s:.3f} s "
        f"({s0.force_n / weight_n:.2f} weight), largest drift at {sw.t_s:.3f} s"
    )
    print(
        f"when loaded: roll {s0.roll_pitch_yaw_rad[0]:+.3f}, pitch {s0.roll_pitch_yaw_rad[1]:+.3f} rad; "
        f"corners {', '.join(f'{n} {1000 * z:.1f}' for n, z in zip(CORNERS, s0.corners_m[:, 2], strict=True))} mm up"
    )
    moved = [1000 * float(np.linalg.norm(sw.corners_m[c, :2] - s0.corners_m[c, :2])) for c in range(len(CORNERS))]
    turned = [sw.roll_pitch_yaw_rad[i] - s0.roll_pitch_yaw_rad[i] for i in range(3)]
    print(
        f"by the largest drift: the sole turned roll {turned[0]:+.3f}, pitch {turned[1]:+.3f}, yaw {turned[2]:+.3f} "
        f"rad; the corner it landed on ({CORNERS[landed_on]}) moved {moved[landed_on]:.2f} mm, the others "
        + ", ".join(f"{CORNERS[c]} {moved[c]:.2f}" for c in range(len(CORNERS)) if c != landed_on)
        + " mm"
    )
    _print_stretches(trace.samples, weight_n, PUSH_AT_S + RECOVERED_AFTER_S)
    _plot(rows, stretch, weight_n, f"{head}: {stretch.side.value} sole", args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
