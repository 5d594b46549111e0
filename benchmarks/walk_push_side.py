"""Sideways pushes while walking: where in the gait each push lands, how far it takes the capture point past the
pushed-toward sole's outer edge, and how far the free foot could reach toward that edge.

Two measurements for docs/walking.md ("Sideways pushes at 0.2 m/s, traced again"):

- per push time (the benchmark's, ``benchmarks/walk.py --cases push``: 4 s plus k / ``--phases`` of two steps of
  ``--period``), one ``measure_walk``-like run each: the gait's mode, stance side and swing fraction as the push
  begins, the estimated capture point and the true centre of mass's velocity across then, the pushed-toward sole's
  outer edge (true), the most the capture point (the estimate's, and the truth's x + v / omega) gets past that edge
  within ``--window`` s of the push, the catches, and whether and when the robot fell;
- ``--reach``: with the robot in its stance pose, the free leg's joints sampled over their ranges, the sole centre
  nearest the stance sole's outer edge with that sole within 10 mm of the ground (the pelvis as in the stance,
  the legs' collisions ignored): how far a crossing step could go.

    python benchmarks/walk_push_side.py [--robot default] [--impulse 0.74] [--dirs 90,270] [--window 0.4]
    python benchmarks/walk_push_side.py --reach [--robot default]

Without ``--impulse`` each direction's push is half the robot's own standing ``hold`` envelope there
(benchmarks/push.py's bisection, ``--resolution``), the issue's bar; the push times are benchmarks/walk.py's
(its unpushed walk's step period). ``--quick`` (CI): one direction, one push time, a coarse envelope, 2000
reach samples.
"""

from __future__ import annotations

import argparse
import dataclasses

import mujoco
import numpy as np
from commit_id import git_commit  # beside this script
from push import largest_impulse, lipm_bounds_ns  # beside this script
from walk import push_times  # beside this script

from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.app.walk_command import ConstantCommand
from robot_idle.app.walk_measure import START_S
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.footsteps import WalkCommand
from robot_idle.robot.model import RobotModel
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim, Push

GROUND_BAND_M = 0.01  # a sampled free sole this close to the stance sole's plane counts as on the ground


def leg_joints(robot: RobotModel, model: mujoco.MjModel, side: Side) -> list[int]:
    """Joint indices (the stack's order) of every hinge from ``side``'s sole up to the trunk."""
    index = {int(model.jnt_qposadr[j]): i for i, j in enumerate(robot.joint_ids)}
    out: list[int] = []
    body = robot.feet[side].frame.body_id(model)
    while body > 0 and body != robot.trunk_body_id:
        for j in range(int(model.body_jntadr[body]), int(model.body_jntadr[body] + model.body_jntnum[body])):
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE and int(model.jnt_qposadr[j]) in index:
                out.append(index[int(model.jnt_qposadr[j])])
        body = int(model.body_parentid[body])
    return out


def reach(robot_name: str, samples: int, seed: int) -> None:
    """The free sole's centre nearest the stance sole's outer edge, on the ground, over the free leg's joint ranges."""
    robot = RobotModel.load(robot_name)
    model = robot.model
    data = mujoco.MjData(model)
    stance_q = np.asarray(robot.stance_rad, dtype=float)

    def soles(q: np.ndarray) -> dict[Side, np.ndarray]:
        for i, adr in enumerate(robot.qpos_adr):
            data.qpos[adr] = q[i]
        mujoco.mj_kinematics(model, data)
        return {s: np.asarray(robot.feet[s].frame.pose(data)[0], dtype=float).copy() for s in Side}

    rng = np.random.default_rng(seed)
    for stance in Side:
        free = stance.other
        at_rest = soles(stance_q)
        inward = 1.0 if stance is Side.LEFT else -1.0  # toward the stance side, across
        edge = float(at_rest[stance][1]) + inward * 0.5 * robot.feet[stance].width_m
        joints = leg_joints(robot, model, free)
        lo, hi = np.asarray(robot.lower_rad)[joints], np.asarray(robot.upper_rad)[joints]
        best = -np.inf
        for _ in range(samples):
            q = stance_q.copy()
            q[joints] = rng.uniform(lo, hi)
            s = soles(q)
            if abs(float(s[free][2] - at_rest[stance][2])) < GROUND_BAND_M:
                best = max(best, inward * float(s[free][1]))
        print(
            f"{robot_name}: stance {stance.value}, free {free.value} sole at rest y {at_rest[free][1]:+.3f} m; "
            f"the stance sole's outer edge at {edge:+.3f}; the free sole's centre on the ground reaches at most "
            f"{inward * best:+.3f} ({100 * (inward * edge - best):.1f} cm short of that edge; {samples} samples, "
            "pelvis as in the stance, collisions ignored)"
        )


@dataclasses.dataclass
class _Watch:
    """What one pushed run's gait and body do around the push (a TickObserver)."""

    push: Push
    window_s: float
    side: Side
    sim: MujocoSim | None = None
    behaviour: object | None = None
    at_push: str = ""
    past_est_m: float = -np.inf
    past_true_m: float = -np.inf

    def on_tick(self, tick: TickRecord) -> None:
        sim, behaviour = self.sim, self.behaviour
        last = getattr(behaviour, "last", None)
        if sim is None or last is None:
            return
        truth = sim.truth()
        t = truth.t_s
        if t < self.push.t_s or t > self.push.t_s + self.window_s:
            return
        walk = behaviour.controller.walk  # type: ignore[attr-defined]
        state = last.state
        out = 1.0 if self.side is Side.LEFT else -1.0
        foot = sim.robot.feet[self.side]
        edge = float(foot.frame.pose(sim.data)[0][1]) + out * 0.5 * foot.width_m
        xi_true = float(truth.com_pos_m[1] + truth.com_vel_m_s[1] / walk.omega)
        self.past_est_m = max(self.past_est_m, out * (float(state.capture_point_m[1]) - edge))
        self.past_true_m = max(self.past_true_m, out * (xi_true - edge))
        if not self.at_push:
            st = walk.status
            ds = walk.double_support_s()
            fraction = (t - st.step_start_s - 0.5 * ds) / (walk.period_s() - ds)
            self.at_push = (
                f"{st.mode.name} | {st.stance.value} | {fraction:+.2f} | {float(state.capture_point_m[1]):+.3f} | "
                f"{float(truth.com_vel_m_s[1]):+.2f} | {edge:+.3f}"
            )


def half_hold_envelope_ns(robot: str, direction_deg: float, resolution_ns: float) -> float:
    """Half the robot's standing ``hold`` envelope in this direction (the issue's bar for pushes while walking)."""
    zero, _, _ = lipm_bounds_ns(RobotModel.load(robot), direction_deg, (0.0, 0.0), 1.0)
    hold, _ = largest_impulse(robot, "hold", direction_deg, resolution_ns, max(4.0 * zero, 1.0))
    return round(0.5 * hold, 3)


def phases(robot: str, impulses: dict[float, float], times: list[float], window_s: float, speed: float) -> None:
    print(
        "| dir | N s | t (s) | mode | stance | swing fraction | capture point y (m) | CoM vy (m/s) | pushed sole's edge y | "
        "most past the edge, estimate / true (mm) | catches | fell at (s) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for d, impulse in impulses.items():
        side = Side.LEFT if d < 180.0 else Side.RIGHT
        for t in times:
            push = Push(t_s=t, direction_deg=d, impulse_ns=impulse)
            watch = _Watch(push, window_s, side)

            def ready(sim: MujocoSim, w: _Watch = watch) -> None:
                w.sim = sim

            def got(behaviour: object, w: _Watch = watch) -> None:
                w.behaviour = behaviour

            walk = ConstantCommand(WalkCommand(speed), start_s=START_S)
            options = dataclasses.replace(SimOptions(robot=robot, seconds=t + 4.0, pushes=(push,)), walk=walk)
            outcome = run_simulation(options, extra_observers=(watch,), on_sim_ready=ready, on_behaviour=got)
            catches = watch.behaviour.controller.walk.catch.catches  # type: ignore[union-attr]
            fell = f"{outcome.report.fall_time:.2f}" if outcome.report.fell else "-"
            print(
                f"| {d:.0f} | {impulse:.3f} | {t} | {watch.at_push} | {1000 * watch.past_est_m:+.0f} / {1000 * watch.past_true_m:+.0f} "
                f"| {catches} | {fell} |",
                flush=True,
            )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", default="default")
    ap.add_argument("--reach", action="store_true", help="the free sole's reach toward the stance sole's edge")
    ap.add_argument("--samples", type=int, default=100000, help="--reach: joint samples per side")
    ap.add_argument("--impulse", type=float, default=None, help="N s (default: half the robot's hold envelope)")
    ap.add_argument("--resolution", type=float, default=0.05, help="the hold envelope's bisection grid, N s")
    ap.add_argument("--dirs", default="90,270", help="push directions, degrees (90 = the robot's left)")
    ap.add_argument("--speed", type=float, default=0.2, help="walking speed, m/s")
    ap.add_argument("--phases", type=int, default=6, help="push times through one stride (two steps)")
    ap.add_argument("--window", type=float, default=0.4, help="s after the push the edge is watched")
    ap.add_argument("--quick", action="store_true", help="CI: one direction, one push time, coarse, few samples")
    args = ap.parse_args()
    print(f"robot {args.robot}, commit {git_commit()}")
    if args.reach:
        reach(args.robot, 2000 if args.quick else args.samples, 0)
        return 0
    dirs = [float(d) for d in args.dirs.split(",") if d]
    resolution = args.resolution
    if args.quick:
        dirs, resolution = dirs[:1], 0.25
    impulses = {
        d: args.impulse if args.impulse is not None else half_hold_envelope_ns(args.robot, d, resolution) for d in dirs
    }
    base, times = push_times(args.robot, args.phases, args.speed)
    print(f"push times from the unpushed walk's step period {base.period_s:.3f} s")
    phases(args.robot, impulses, times[:1] if args.quick else times, args.window, args.speed)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
