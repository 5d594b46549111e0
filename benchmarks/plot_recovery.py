"""Plot one push recovery: CoM, capture point, CoP, support polygon and footsteps over time.

Ground truth from the simulator (CoM, its velocity, the contact forces' centre of pressure, the soles'
corners while they carry weight) beside what the controller estimated (its capture point) and
decided (aimed and landed footsteps). Top: the ground plane seen from above; middle: the push
direction's coordinate over time; bottom: each sole's load and yaw and the trunk's tilt over time (a
swing foot that still carries weight, a stance sole turning on a corner).

    python benchmarks/plot_recovery.py --robot default --dir 90 --impulse 1.4 --out docs/img/recovery_side.png
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import mujoco
import numpy as np
from commit_id import git_commit  # beside this script

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.geometry.side import Side
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim, Push

PUSH_AT_S = 1.0


class _Trace:
    def __init__(self) -> None:
        self.sim: MujocoSim | None = None
        self.behaviour = None
        self.rows: list[dict] = []

    def _cop(self, sim: MujocoSim) -> np.ndarray | None:
        m, d = sim.model, sim.data
        total, moment = 0.0, np.zeros(2)
        wrench = np.zeros(6)
        for i in range(d.ncon):
            c = d.contact[i]
            mujoco.mj_contactForce(m, d, i, wrench)
            fz = abs(float(wrench[0]))
            total += fz
            moment += fz * np.asarray(c.pos[:2])
        return moment / total if total > 1e-6 else None

    def on_tick(self, tick: TickRecord) -> None:
        sim = self.sim
        assert sim is not None
        truth = sim.truth()
        omega = math.sqrt(9.81 / max(float(truth.com_pos_m[2]), 1e-3))
        soles = {}
        yaw = {}
        for side in Side:
            foot = sim.robot.feet[side]
            pos, rot = foot.frame.pose(sim.data)
            yaw[side] = math.atan2(float(rot[1, 0]), float(rot[0, 0]))
            corners = [
                (pos + rot @ np.array([sx * foot.length_m, sy * foot.width_m, 0.0]))[:2]
                for sx, sy in ((0.5, 0.5), (-0.5, 0.5), (-0.5, -0.5), (0.5, -0.5))
            ]
            soles[side] = (np.asarray(corners), truth.foot_normal_force_n[side])
        last = getattr(self.behaviour, "last", None)
        xi_est = None if last is None else np.asarray(last.state.capture_point_m[:2])
        self.rows.append(
            {
                "t": truth.t_s,
                "com": truth.com_pos_m[:2].copy(),
                "xi": truth.com_pos_m[:2] + truth.com_vel_m_s[:2] / omega,
                "xi_est": xi_est,
                "cop": self._cop(sim),
                "soles": soles,
                "yaw": yaw,
                "tilt": truth.trunk_tilt_rad,
            }
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", default="default")
    parser.add_argument("--dir", type=float, default=90.0)
    parser.add_argument("--impulse", type=float, default=1.4)
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--config", type=Path, default=None, help="behaviour settings YAML (default: shipped)")
    parser.add_argument("--out", type=Path, default=Path("docs/img/recovery_side.png"))
    args = parser.parse_args()
    trace = _Trace()
    outcome = run_simulation(
        SimOptions(
            robot=args.robot,
            seconds=args.seconds,
            seed=1,
            mood="calm",
            settings_path=args.config,
            pushes=(Push(PUSH_AT_S, args.dir, args.impulse),),
        ),
        extra_observers=(trace,),
        on_sim_ready=lambda sim: setattr(trace, "sim", sim),
        on_behaviour=lambda behaviour: setattr(trace, "behaviour", behaviour),
    )
    rows = trace.rows
    balance = outcome.report.extra.get("balance") or {}
    steps = balance.get("step_records", [])
    u = np.array([math.cos(math.radians(args.dir)), math.sin(math.radians(args.dir))])
    t = np.array([r["t"] for r in rows])
    fig, (top, bottom, feet) = plt.subplots(3, 1, figsize=(8, 13), gridspec_kw={"height_ratios": [1.2, 1, 0.7]})
    # Top: the ground from above; soles drawn every 0.1 s while they carry weight, darker later.
    for k, r in enumerate(rows):
        if k % 10:
            continue
        shade = 0.25 + 0.6 * min(max((r["t"] - PUSH_AT_S) / (args.seconds - PUSH_AT_S), 0.0), 1.0)
        for corners, load in r["soles"].values():
            if load > 1.0:
                poly = np.vstack([corners, corners[:1]])
                top.plot(poly[:, 1], poly[:, 0], color=(0.4, 0.4, 0.4), alpha=shade * 0.5, lw=0.8)
    com = np.array([r["com"] for r in rows])
    xi = np.array([r["xi"] for r in rows])
    cop = np.array([r["cop"] if r["cop"] is not None else [np.nan, np.nan] for r in rows])
    top.plot(com[:, 1], com[:, 0], label="CoM (truth)", color="tab:blue")
    top.plot(xi[:, 1], xi[:, 0], label="capture point (truth)", color="tab:red")
    est = np.array([r["xi_est"] if r["xi_est"] is not None else [np.nan, np.nan] for r in rows])
    top.plot(est[:, 1], est[:, 0], label="capture point (controller)", color="tab:red", ls=":")
    top.plot(cop[:, 1], cop[:, 0], ".", label="CoP (contacts)", color="tab:green", ms=2)
    for s in steps:
        top.plot(s["aimed_m"][1], s["aimed_m"][0], "kx")
        top.plot(s["landed_m"][1], s["landed_m"][0], "ko", mfc="none")
    top.plot([], [], "kx", label="step aimed")
    top.plot([], [], "ko", mfc="none", label="step landed")
    top.invert_xaxis()  # y to the left, as seen from behind the robot... from above with x up
    top.set_xlabel("y (m, left)")
    top.set_ylabel("x (m, forward)")
    top.set_aspect("equal", adjustable="datalim")
    top.legend(fontsize=8, loc="best")
    # Bottom: along the push, over time, with the support polygon's extent along it.
    lo, hi = [], []
    for r in rows:
        loaded = [c for c, load in r["soles"].values() if load > 1.0]
        if loaded:
            proj = np.vstack(loaded) @ u
            lo.append(proj.min())
            hi.append(proj.max())
        else:
            lo.append(np.nan)
            hi.append(np.nan)
    bottom.fill_between(t, lo, hi, color="0.85", label="support polygon (loaded soles)")
    bottom.plot(t, com @ u, label="CoM", color="tab:blue")
    bottom.plot(t, xi @ u, label="capture point", color="tab:red")
    bottom.plot(t, est @ u, label="capture point (controller)", color="tab:red", ls=":")
    bottom.plot(t, cop @ u, ".", label="CoP", color="tab:green", ms=2)
    for s in steps:
        bottom.axvspan(s["lift_s"], s["touchdown_s"], color="tab:orange", alpha=0.2)
    if steps:
        bottom.plot([], [], color="tab:orange", alpha=0.3, lw=6, label="swing")
    bottom.axvline(PUSH_AT_S, color="k", lw=0.5)
    bottom.set_xlabel("t (s)")
    bottom.set_ylabel(f"along the push, {args.dir:g} deg (m)")
    bottom.legend(fontsize=8, loc="best")
    # The feet: load (truth) on the left axis, yaw and the trunk's tilt on the right.
    assert trace.sim is not None
    weight = trace.sim.robot_mass_kg * 9.81
    turn = feet.twinx()
    for side, colour in ((Side.LEFT, "tab:purple"), (Side.RIGHT, "tab:brown")):
        feet.plot(t, [r["soles"][side][1] / weight for r in rows], color=colour, label=f"{side.value} sole load")
        turn.plot(t, [r["yaw"][side] for r in rows], color=colour, ls="--", label=f"{side.value} sole yaw")
    turn.plot(t, [r["tilt"] for r in rows], color="k", ls=":", label="trunk tilt")
    for s in steps:
        feet.axvspan(s["lift_s"], s["touchdown_s"], color="tab:orange", alpha=0.2)
    feet.axvline(PUSH_AT_S, color="k", lw=0.5)
    feet.set_xlabel("t (s)")
    feet.set_ylabel("sole load / weight")
    turn.set_ylabel("rad")
    lines = feet.get_legend_handles_labels()
    more = turn.get_legend_handles_labels()
    feet.legend(lines[0] + more[0], lines[1] + more[1], fontsize=8, loc="best")
    commit = git_commit()
    state = "FELL" if outcome.report.fell else "stood"
    fig.suptitle(
        f"{args.robot} robot, {args.impulse:g} N s trunk push at {args.dir:g} deg: {state}, {len(steps)} steps\n"
        f"benchmarks/plot_recovery.py --robot {args.robot} --dir {args.dir:g} --impulse {args.impulse:g}"
        + (f" --config {args.config}" if args.config else "")
        + " "
        f"(commit {commit})",
        fontsize=7,
    )
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(f"{args.out}: {state}, steps {[(s['swing'], s['travel_mm']) for s in steps]}")


if __name__ == "__main__":
    main()
