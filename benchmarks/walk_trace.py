"""Walk trace: what the body, the soles and the estimate do tick by tick in one walk (a PNG of four panels).

Runs one walk in MuJoCo (the same simulation as benchmarks/walk.py) and plots against time:

1. pitch (degrees, + nose / toe down): the trunk and both soles as they really are, the stance sole's pitch as
   the IMU-tipped estimate sees it (the level rotation between the plan frame and gravity), and the pelvis goal;
2. forward (m; left with --axis y, the soles shaded to their width): the true and estimated centre of mass,
   the measured capture point, the controller's centre of mass (the pendulum model) and its capture-point
   reference, and both soles (a dashed line at each push, ``--push`` as for ``robot-idle sim``);
3. heights (mm): both soles and the centre of mass (true, from the start), and the swinging sole's height as the
   gait asks for it (its goal), as the IK's solution puts it and as the encoders read it;
4. loads (N): each sole's normal force, and which sole is the IK's base.

It also prints how closely the estimate follows the stance sole's true pitch while that sole carries weight, and
the lag chain of each swing's descent (lag_chain): when the goal, the IK's solution and the true sole come down,
against the timed touchdown, and how high the sole still is, truly and by the encoders, when it becomes the base;
and how far the free leg's hip pitch, knee and ankle pitch servos lag their goals while the foot is up, how often
they are at their stall torque, and the natural frequency and damping of their position loop.

    python benchmarks/walk_trace.py [--robot default] [--terrain uneven] [--walk 0.15] [--seconds 6]
        [--seed 0] [--mood tired] [--from 1] [--out trace.png] [--push t=4,dir=90,impulse=0.6] [--axis y]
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
from leg_chain import sagittal_joints  # beside this script

from robot_idle.app.simulate import SimOptions, parse_push, run_simulation
from robot_idle.app.walk_command import ConstantCommand, parse_walk
from robot_idle.app.walk_measure import START_S
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.tipped_state import TippedBodyState
from robot_idle.pipeline.ik.effector_kinematics import FOOT_OF_SIDE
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

    servo_rows: list[list[float]] = field(default_factory=list)  # the free leg's sagittal servos: lag, torque share
    sagittal: dict[Side, list[int]] = field(default_factory=dict)  # each leg's (leg_chain.sagittal_joints)

    def ready(self, sim: MujocoSim) -> None:
        self.sim = sim
        self.sagittal = {side: sagittal_joints(sim, side) for side in Side}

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
        xi_ref = getattr(walking_controller(self.behaviour), "xi_ref_m", np.full(2, math.nan))
        # The non-support sole: its goal, the IK's solution for it and the encoders' reading (heights, plan frame).
        free = out.support.other
        joints = self.sagittal[free]
        forces = np.abs(d.actuator_force[sim.robot.actuator_ids[joints]])
        stall = np.abs(sim.model.actuator_forcerange[sim.robot.actuator_ids[joints], 1])
        lag = np.abs(np.asarray(tick.q_sent_rad)[joints] - np.asarray(tick.measured.q_rad)[joints])
        self.servo_rows.append([float(out.swing_foot.pos_m[2]), *lag.tolist(), *(forces / stall).tolist()])
        encoder = math.nan if state.other_sole_m is None else float(state.other_sole_m[2])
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
                float(out.swing_foot.pos_m[2]),
                float(last.ik.achieved[FOOT_OF_SIDE[free]].pos_m[2]),
                encoder,
                # the same ground points sideways (--axis y)
                float(truth.com_pos_m[1]),
                float(state.com_m[1]),
                float(state.capture_point_m[1]),
                float(out.com_desired_m[1]),
                float(xi_ref[1]),
                float(feet[Side.LEFT][0][1]),
                float(feet[Side.RIGHT][0][1]),
            ]
        )


SAGITTAL = ("hip pitch", "knee", "ankle pitch")  # leg_chain.sagittal_joints' order


def walking_controller(behaviour: object) -> object:
    """The walking controller of a walk's behaviour (BalanceThenWalk's ``walk``), or its controller if it has none."""
    controller = getattr(behaviour, "controller", None)
    return getattr(controller, "walk", controller)


def servo_report(sim: MujocoSim, joints: list[int], rows: np.ndarray, first_tip: int) -> None:
    """How the free leg's sagittal servos follow their goals while the foot is up, and what their position loop
    can follow: natural frequency sqrt(kp / armature) and damping ratio of the MJCF's actuator and joint."""
    up = rows[:first_tip, 0] > 0.002
    if not up.any():
        return
    lag, share = rows[:first_tip][up, 1:4], rows[:first_tip][up, 4:7]
    m = sim.model
    parts = []
    for k, name in enumerate(SAGITTAL):
        dof = int(m.jnt_dofadr[sim.robot.joint_ids[joints[k]]])
        kp = float(m.actuator_gainprm[sim.robot.actuator_ids[joints[k]], 0])
        inertia, damping = float(m.dof_armature[dof]), float(m.dof_damping[dof])
        wn = math.sqrt(kp / max(inertia, 1e-9))
        parts.append(
            f"{name} {np.median(lag[:, k]):.2f} / {lag[:, k].max():.2f} rad behind, at > 95 % of stall in "
            f"{100 * (share[:, k] > 0.95).mean():.0f} % (loop on the armature alone: {wn / (2 * math.pi):.1f} Hz, "
            f"damping ratio {damping / (2 * math.sqrt(kp * max(inertia, 1e-9))):.2f})"
        )
    print(f"free leg servos while the foot is up ({int(up.sum())} ticks; median / max lag): " + "; ".join(parts))


def lag_chain(t: np.ndarray, a: np.ndarray, touchdowns: list, first_tip: int, touchdown_depth_m: float) -> None:
    """Print, for the swings before the first tip-over, when each link of the chain goal -> IK -> servo -> sole is down.

    Against each timed touchdown (controller.trace): when the swing goal first comes within 1 mm of its lowest
    (the path's end, the touchdown depth below the ground); when the IK's solution is within 1 mm of the ground
    it was aimed at; how high the encoders
    and the true sole are above where the sole comes to rest at the step boundary (the last tick this sole is the
    free one: after it, it is the IK's base); and when the true sole is within 1 mm of its rest."""
    base = a[:, 6]
    goal, ik, true_down, enc_at_b, true_at_b, boundary = [], [], [], [], [], []
    for t_td, side, _pos, _yaw in touchdowns:
        i_td = int(np.searchsorted(t, t_td))
        if i_td >= first_tip or i_td == 0:
            continue
        free = 1.0 if side == Side.LEFT.value else 0.0  # the base column: 0 while the left sole is the base
        col_true = 15 if side == Side.LEFT.value else 16
        start = i_td
        while start > 0 and base[start - 1] == free:
            start -= 1
        end = i_td
        while end + 1 < min(len(t), first_tip) and base[end + 1] == free:
            end += 1
        after = (t >= t_td) & (t <= t_td + 0.2) & (np.arange(len(t)) < first_tip)
        if i_td - start < 10 or after.sum() < 10:
            continue
        top = start + int(np.argmax(a[start:i_td, 19]))  # from the goal's highest on: the descent
        if top >= i_td - 1:
            continue
        low = float(a[top:i_td, 19].min())
        g = np.nonzero(a[top:i_td, 19] - low < 0.001)[0]
        # The IK's solution at the ground it was aimed at (the goal's lowest is the touchdown depth below it).
        k = np.nonzero(a[top : end + 1, 20] - (low + touchdown_depth_m) < 0.001)[0]
        goal.append(float(t[top + g[0]] - t_td))
        ik.append(float(t[top + k[0]] - t_td) if len(k) else math.nan)
        rest = float(a[after, col_true].min())
        later = np.nonzero(after & (a[:, col_true] - rest < 0.001))[0]
        true_down.append(float(t[later[0]] - t_td))
        # The encoders' reading is of the free sole against the base's record (the aimed ground, height 0 here).
        enc_at_b.append(1000.0 * float(a[end, 21] - a[end, 19]))
        boundary.append(float(t[end] - t_td))
        true_at_b.append(1000.0 * float(a[end, col_true] - rest))
    if not goal:
        return

    def ms(v: list[float]) -> str:
        return f"{1000 * np.nanmedian(v):+.0f} ms"

    print(
        f"lag chain over {len(goal)} swings (median, against the timed touchdown): goal down {ms(goal)}, IK solution "
        f"at the ground {ms(ik)} ({int(np.isnan(ik).sum())} never), true sole down {ms(true_down)}; at the step "
        f"boundary ({ms(boundary)}) the sole is still {np.median(true_at_b):.1f} mm up (true) and "
        f"{np.median(enc_at_b):.1f} mm by the encoders"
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
    ap.add_argument(
        "--push", action="append", default=[], metavar="t=T,dir=DEG,impulse=NS", help="a trunk push (repeatable)"
    )
    ap.add_argument("--axis", choices=("x", "y"), default="x", help="the ground panel: forward (x) or left (y)")
    args = ap.parse_args()
    trace = Trace()
    outcome = run_simulation(
        SimOptions(
            seconds=args.seconds,
            robot=args.robot,
            terrain=args.terrain,
            seed=args.seed,
            mood=args.mood,
            walk=ConstantCommand(parse_walk(args.walk), start_s=START_S),
            pushes=tuple(parse_push(p) for p in args.push),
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
    for t_td, side, _pos, _yaw in getattr(walking_controller(trace.behaviour), "trace", []):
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
    walk = walking_controller(trace.behaviour)
    lag_chain(t, a, getattr(walk, "trace", []), first_tip, walk.lengths.touchdown_depth_m)
    servo_report(trace.sim, trace.sagittal[Side.LEFT], np.array(trace.servo_rows), first_tip)
    shown = (t >= args.t_from) & (np.arange(len(t)) <= min(first_tip + 30, len(t) - 1))
    a, t = a[shown], t[shown]
    fig, ax = plt.subplots(4, 1, figsize=(11, 12), sharex=True)
    ax[0].plot(t, a[:, 1], label="trunk (true)")
    ax[0].plot(t, a[:, 2], label="left sole (true)")
    ax[0].plot(t, a[:, 3], label="right sole (true)")
    ax[0].plot(t, a[:, 4], "--", label="stance sole, IMU-tipped estimate")
    ax[0].plot(t, a[:, 5], ":", label="pelvis goal (plan frame)")
    ax[0].set_ylabel("pitch, deg (+ toe down)")
    g = [7, 9, 10, 11, 12, 13, 14] if args.axis == "x" else [22, 23, 24, 25, 26, 27, 28]
    ax[1].plot(t, a[:, g[0]], label="CoM (true)")
    ax[1].plot(t, a[:, g[1]], label="CoM (estimate)")
    ax[1].plot(t, a[:, g[2]], label="capture point (measured)")
    ax[1].plot(t, a[:, g[3]], label="model CoM")
    ax[1].plot(t, a[:, g[4]], ":", label="capture point reference")
    ax[1].plot(t, a[:, g[5]], label="left sole")
    ax[1].plot(t, a[:, g[6]], label="right sole")
    if args.axis == "y":
        half = 0.5 * trace.sim.robot.feet[Side.LEFT].width_m
        for col, colour in ((24, "C5"), (25, "C6")):
            ax[1].fill_between(t, a[:, col] - half, a[:, col] + half, color=colour, alpha=0.15)
    for text in args.push:
        ax[1].axvline(parse_push(text).t_s, color="k", lw=0.8, ls="--")
    ax[1].set_ylabel("forward, m" if args.axis == "x" else "left, m (soles shaded to their width)")
    ax[2].plot(t, 1000 * a[:, 15], label="left sole")
    ax[2].plot(t, 1000 * a[:, 16], label="right sole")
    ax[2].plot(t, 1000 * (a[:, 8] - trace.rows[0][8]), label="CoM from start")
    ax[2].plot(t, 1000 * a[:, 19], ":", label="free sole: goal")
    ax[2].plot(t, 1000 * a[:, 20], "--", label="free sole: IK solution")
    ax[2].plot(t, 1000 * a[:, 21], "-.", label="free sole: encoders")
    ax[2].set_ylabel("height, mm")
    ax[3].plot(t, a[:, 17], label="left sole")
    ax[3].plot(t, a[:, 18], label="right sole")
    ax[3].plot(t, 0.5 * weight * a[:, 6], label="IK base (low: left, high: right)")
    ax[3].set_ylabel("normal force, N")
    ax[3].set_xlabel("t, s")
    for axis in ax:
        axis.grid(True)
        axis.legend(fontsize=7, loc="upper left")
    pushed = "".join(f", push {p}" for p in args.push)
    fig.suptitle(f"{args.robot}, {args.terrain}, walk {args.walk} (seed {args.seed}){pushed}")
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=70)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
