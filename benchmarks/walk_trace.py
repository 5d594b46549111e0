"""Walk trace: what the body, the soles and the estimate do tick by tick in one walk (a PNG of four panels).

Runs one walk in MuJoCo (the same simulation as benchmarks/walk.py) and plots against time:

1. pitch (degrees, + nose / toe down): the trunk and both soles as they really are, the stance sole's pitch as
   the IMU-tipped estimate sees it (the level rotation between the plan frame and gravity), and the pelvis goal;
2. forward (m): the true and estimated centre of mass, the measured capture point, the controller's centre of
   mass (the pendulum model) and its capture-point reference, and both soles;
3. heights (mm): both soles and the centre of mass (true, from the start);
4. loads (N): each sole's normal force, and which sole is the IK's base.

It also prints how closely the estimate follows the stance sole's true pitch while that sole carries weight.

    python benchmarks/walk_trace.py [--robot default] [--terrain uneven] [--walk 0.15] [--seconds 6]
        [--seed 0] [--mood tired] [--from 1] [--out trace.png]
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.app.walk_command import ConstantCommand, parse_walk
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.tipped_state import TippedBodyState
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim

LOADED_FRACTION = 0.10  # as the gait probe counts a loaded sole


def pitch_deg(rot: np.ndarray) -> float:
    """Pitch about the body's y axis, + when its x axis points down (nose / toe down)."""
    return math.degrees(math.asin(max(-1.0, min(1.0, -float(rot[2, 0])))))


@dataclass
class Trace:
    sim: MujocoSim | None = None
    behaviour: object | None = None
    rows: list[list[float]] = field(default_factory=list)

    def ready(self, sim: MujocoSim) -> None:
        self.sim = sim

    def got(self, behaviour: object) -> None:
        self.behaviour = behaviour

    def on_tick(self, tick: TickRecord) -> None:
        sim, last = self.sim, getattr(self.behaviour, "last", None)
        if sim is None or last is None:
            return
        d = sim.data
        truth = sim.truth()
        trunk = d.xmat[sim.robot.trunk_body_id].reshape(3, 3)
        feet = {side: sim.robot.feet[side].frame.pose(d) for side in Side}
        state, out = last.state, last.controller
        level = state.level_rot if isinstance(state, TippedBodyState) else np.eye(3)
        controller = getattr(self.behaviour, "controller", None)
        xi_ref = getattr(controller, "xi_ref_m", np.full(2, math.nan))
        self.rows.append(
            [
                truth.t_s,
                pitch_deg(trunk),
                pitch_deg(feet[Side.LEFT][1]),
                pitch_deg(feet[Side.RIGHT][1]),
                pitch_deg(level),
                pitch_deg(out.pelvis.rot),
                0.0 if out.support is Side.LEFT else 1.0,
                float(truth.com_pos_m[0]),
                float(truth.com_pos_m[2]),
                float(state.com_m[0]),
                float(state.capture_point_m[0]),
                float(out.com_desired_m[0]),
                float(xi_ref[0]),
                float(feet[Side.LEFT][0][0]),
                float(feet[Side.RIGHT][0][0]),
                float(feet[Side.LEFT][0][2]),
                float(feet[Side.RIGHT][0][2]),
                truth.foot_normal_force_n[Side.LEFT],
                truth.foot_normal_force_n[Side.RIGHT],
            ]
        )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", default="default")
    ap.add_argument("--terrain", default="flat")
    ap.add_argument("--walk", default="0.15")
    ap.add_argument("--seconds", type=float, default=6.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--mood", default=None, help="walk in this mood (its walk: style), e.g. tired")
    ap.add_argument("--from", dest="t_from", type=float, default=1.0, help="plot from this time (s)")
    ap.add_argument("--out", type=Path, default=Path("walk_trace.png"))
    args = ap.parse_args()
    trace = Trace()
    outcome = run_simulation(
        SimOptions(
            seconds=args.seconds,
            robot=args.robot,
            terrain=args.terrain,
            seed=args.seed,
            mood=args.mood,
            walk=ConstantCommand(parse_walk(args.walk), start_s=1.0),
        ),
        extra_observers=(trace,),
        on_sim_ready=trace.ready,
        on_behaviour=trace.got,
    )
    if not trace.rows or trace.sim is None:
        raise SystemExit("walk_trace: the run produced no ticks")
    a = np.array(trace.rows)
    t = a[:, 0]
    weight = trace.sim.robot_mass_kg * 9.81
    stance_true = np.where(a[:, 6] == 0.0, a[:, 2], a[:, 3])
    stance_load = np.where(a[:, 6] == 0.0, a[:, 17], a[:, 18])
    upright = np.abs(a[:, 1]) < 30.0
    first_tip = int(np.argmin(upright)) if not upright.all() else len(t)
    judged = (np.arange(len(t)) < first_tip) & (t > 1.0) & (stance_load > LOADED_FRACTION * weight)
    err = a[judged, 4] - stance_true[judged]
    print(
        f"{args.robot} {args.terrain} {args.walk}: fell {outcome.report.fell}, trunk past 30 deg at "
        f"{t[first_tip] if first_tip < len(t) else None}; estimated - true stance sole pitch while loaded: "
        f"mean {err.mean():+.2f} sd {err.std():.2f} deg (true {stance_true[judged].min():+.1f} .. "
        f"{stance_true[judged].max():+.1f} deg)"
    )
    # The controller's timed touchdowns against the true sole: how high it still was, and how long until it was down.
    heights, delays = [], []
    for t_td, side, _pos, _yaw in getattr(getattr(trace.behaviour, "controller", None), "trace", []):
        i = int(np.searchsorted(t, t_td))
        col = 15 if side == Side.LEFT.value else 16
        after = (t >= t_td) & (t <= t_td + 0.2) & (np.arange(len(t)) < first_tip)
        if i >= first_tip or after.sum() < 2:
            continue
        rest = float(a[after, col].min())
        heights.append(1000.0 * (a[i, col] - rest))
        down = np.nonzero(a[after, col] - rest < 0.001)[0]
        delays.append(float(t[after][down[0]] - t_td))
    if heights:
        print(
            f"at the timed touchdown the sole was still {np.median(heights):.1f} mm (median, max "
            f"{max(heights):.1f}) above where it came to rest, within 1 mm of it {1000 * np.median(delays):.0f} ms "
            f"later (median, max {1000 * max(delays):.0f}); {len(heights)} touchdowns"
        )
    shown = (t >= args.t_from) & (np.arange(len(t)) <= min(first_tip + 30, len(t) - 1))
    a, t = a[shown], t[shown]
    fig, ax = plt.subplots(4, 1, figsize=(11, 12), sharex=True)
    ax[0].plot(t, a[:, 1], label="trunk (true)")
    ax[0].plot(t, a[:, 2], label="left sole (true)")
    ax[0].plot(t, a[:, 3], label="right sole (true)")
    ax[0].plot(t, a[:, 4], "--", label="stance sole, IMU-tipped estimate")
    ax[0].plot(t, a[:, 5], ":", label="pelvis goal (plan frame)")
    ax[0].set_ylabel("pitch, deg (+ toe down)")
    ax[1].plot(t, a[:, 7], label="CoM (true)")
    ax[1].plot(t, a[:, 9], label="CoM (estimate)")
    ax[1].plot(t, a[:, 10], label="capture point (measured)")
    ax[1].plot(t, a[:, 11], label="model CoM")
    ax[1].plot(t, a[:, 12], ":", label="capture point reference")
    ax[1].plot(t, a[:, 13], label="left sole")
    ax[1].plot(t, a[:, 14], label="right sole")
    ax[1].set_ylabel("forward, m")
    ax[2].plot(t, 1000 * a[:, 15], label="left sole")
    ax[2].plot(t, 1000 * a[:, 16], label="right sole")
    ax[2].plot(t, 1000 * (a[:, 8] - trace.rows[0][8]), label="CoM from start")
    ax[2].set_ylabel("height, mm")
    ax[3].plot(t, a[:, 17], label="left sole")
    ax[3].plot(t, a[:, 18], label="right sole")
    ax[3].plot(t, 0.5 * weight * a[:, 6], label="IK base (low: left, high: right)")
    ax[3].set_ylabel("normal force, N")
    ax[3].set_xlabel("t, s")
    for axis in ax:
        axis.grid(True)
        axis.legend(fontsize=7, loc="upper left")
    fig.suptitle(f"{args.robot}, {args.terrain}, walk {args.walk} (seed {args.seed})")
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=70)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
