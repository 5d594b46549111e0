"""Push recovery: the largest 0.1 s trunk impulse a robot survives, in 8 directions, per strategy.

For each direction, from quiet stance with the calm mood, bisects the impulse (to ``--resolution``)
between survived (no fall within 3 s of the push, and back to quiet stance: CoM slower than
2 cm/s, trunk within 0.15 rad of upright) and fell, for these columns:

    hold       position hold of the stance (the baseline every controller is measured against)
    no_step    the alive behaviour with --no-step (ankle and hip strategies only)
    default    the alive behaviour as configs/behaviour.yaml ships it (ankle, hip and steps)
    no_ankle   the default with balance.strategies.ankle off
    no_hip     the default with balance.strategies.hip off
    ankle_only no_step with the hip strategy off too (no_step against it: what the hip strategy adds)

Beside them, from the default column's largest survived push: peak CoM speed (ground truth), the
steps taken (aimed against landed, touchdown against plan: the controller's own figures from its encoders, and the
same from the simulator's true sole poses, benchmarks/step_truth.py, with the swing sole's true lift against the
clearance asked), the recovery the controller chose for the push (from N-step capturability,
robot_idle/pipeline/control/capturability.py, with its LIPM margin), the stance slip (whole run, and after the
recovery: loaded soles from 1.5 s after the push on), and the finite-foot
LIPM bounds for 0, 1 and 2 steps (Koolen et al.) computed with the step length along the push and
the step time (trigger to touchdown) the robot actually achieved there (the controller's limits
where it took no step); the 2-step bound with the controller's best steps (its own length and time limits,
``best2``) and the goal that follows (``goal``: ``--goal-ratio`` x hold, 1.2 unless given, or 90 % of ``best2`` where
``best2`` is below that).

    python benchmarks/push.py --robot default [--json] [--quick] [--config benchmarks/configs/sideways_step_out.yaml]

``--config``: the behaviour settings the alive columns run with (default: the shipped configs/behaviour.yaml).

``--quick`` (CI, under a minute): 3 directions, hold and default, a coarse grid.
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from commit_id import git_commit  # beside this script
from step_truth import SoleTrack, measure_steps, summary  # beside this script

from robot_idle.app.settings import load_settings
from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.balance_settings import BalanceScale
from robot_idle.pipeline.control.body_scale import BodyScale
from robot_idle.pipeline.control.capturability import StepReach, capturable_distance_m, sole_reach_m
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.pendulum import GRAVITY_M_S2
from robot_idle.robot.model import RobotModel
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim, Push

DIRECTIONS_DEG = (0, 45, 90, 135, 180, 225, 270, 315)
QUICK_DIRECTIONS_DEG = (0, 90, 180)
PUSH_AT_S = 1.0
SETTLE_S = 3.0
MOOD = "calm"
RECOVERED_AFTER_S = 1.5  # stance slip "after recovery" counts from this long after the push
QUIET_SPEED_M_S = 0.02
QUIET_TILT_RAD = 0.15

COLUMNS: dict[str, tuple[str, tuple[tuple[str, bool], ...]]] = {
    "hold": ("hold", ()),
    "no_step": ("alive", (("step", False),)),
    "default": ("alive", ()),
    "no_ankle": ("alive", (("ankle", False),)),
    "no_hip": ("alive", (("hip", False),)),
    "ankle_only": ("alive", (("step", False), ("hip", False))),
}


class _Peak:
    """Peak CoM speed (ground truth), and the loaded soles' slip once the recovery is over."""

    def __init__(self) -> None:
        self.sim: MujocoSim | None = None
        self.speed = 0.0
        self.settled: dict[Side, np.ndarray] = {}
        self.slip_after_m = 0.0

    def on_tick(self, tick: TickRecord) -> None:
        if self.sim is None:
            return
        truth = self.sim.truth()
        self.speed = max(self.speed, float(np.linalg.norm(truth.com_vel_m_s[:2])))
        if truth.t_s < PUSH_AT_S + RECOVERED_AFTER_S:
            return
        weight = self.sim.robot_mass_kg * GRAVITY_M_S2
        for side in Side:
            xy = truth.foot_pos_m[side][:2]
            if truth.foot_normal_force_n[side] < 0.15 * weight:
                self.settled.pop(side, None)
            elif side not in self.settled:
                self.settled[side] = xy.copy()
            else:
                self.slip_after_m = max(self.slip_after_m, float(np.linalg.norm(xy - self.settled[side])))


@dataclass
class Trial:
    survived: bool
    peak_speed_m_s: float
    slip_mm: float  # whole run (steps included)
    slip_after_mm: float  # loaded soles, from RECOVERED_AFTER_S after the push to the end
    balance: dict = field(default_factory=dict)
    truth: dict = field(default_factory=dict)  # step_truth.summary: aimed against landed from the true sole poses


def trial(
    robot: str, column: str, direction_deg: float, impulse_ns: float, seed: int = 1, config: Path | None = None
) -> Trial:
    behaviour, strategies = COLUMNS[column]
    peak = _Peak()
    soles = SoleTrack()

    def ready(sim: MujocoSim) -> None:
        peak.sim = soles.sim = sim

    outcome = run_simulation(
        SimOptions(
            robot=robot,
            seconds=PUSH_AT_S + SETTLE_S,
            behaviour=behaviour,
            seed=seed,
            mood=MOOD if behaviour != "hold" else None,
            pushes=(Push(PUSH_AT_S, direction_deg, impulse_ns),),
            strategies=strategies,
            settings_path=config if behaviour != "hold" else None,
        ),
        extra_observers=(peak, soles),
        on_sim_ready=ready,
    )
    truth = outcome.sim.truth()
    quiet = float(np.linalg.norm(truth.com_vel_m_s[:2])) < QUIET_SPEED_M_S and truth.trunk_tilt_rad < QUIET_TILT_RAD
    r = outcome.report
    balance = dict(r.extra.get("balance") or {})
    records = list(balance.get("step_records") or [])
    landed = []
    if records:
        scale = BalanceScale.of(load_settings(config).balance, BodyScale.of(outcome.sim.robot))
        t_s, pos_m, force_n = soles.arrays()
        weight = outcome.sim.robot_mass_kg * GRAVITY_M_S2
        landed = measure_steps(
            records, t_s, pos_m, force_n, weight, direction_deg, scale.lift_m, scale.counterweight_lift_m
        )
    return Trial(
        not r.fell and quiet,
        peak.speed,
        r.max_stance_slip_mm,
        round(1000.0 * peak.slip_after_m, 2),
        balance,
        summary(landed),
    )


def largest_impulse(
    robot: str, column: str, direction_deg: float, resolution_ns: float, high_ns: float, config: Path | None = None
) -> tuple[float, Trial | None]:
    """Bisection: the largest survived impulse on the grid, and the trial that survived it."""
    low, high = 0.0, high_ns
    best: Trial | None = None
    while high - low > resolution_ns:
        mid = 0.5 * (low + high)
        t = trial(robot, column, direction_deg, mid, config=config)
        if t.survived:
            low, best = mid, t
        else:
            high = mid
    return low, best


def _unit(direction_deg: float) -> np.ndarray:
    a = math.radians(direction_deg)
    return np.array([math.cos(a), math.sin(a)])


def lipm_bounds_ns(
    model: RobotModel, direction_deg: float, step_lengths_m: tuple[float, float], step_time_s: float
) -> tuple[float, float, float]:
    """J_N = m omega (stance offset + d_N) along the push, N = 0, 1, 2, finite-foot LIPM (Koolen et al.), the steps
    taken in the order given: l_k the k-th step's ankle-to-ankle displacement along the push (negative for a step in
    under the body, the first of a sideways two-step), each landing step_time_s after the last.

    d_N is the controller's own (robot_idle/pipeline/control/capturability.py, ``capturable_distance_m``: the steps
    folded in from the last, the first counting with exp(-omega dt), the second with its square; the robot may stop
    where a further step would not pay). The stance foot is the one the push heads toward; r_max its sole's reach
    from its centre along the push; the CoM starts over the feet's middle."""
    nominal = NominalBody.of(model)
    body = BodyScale.of(model, nominal)
    u = _unit(direction_deg)
    stance = Side.LEFT if u[1] > 1e-9 else Side.RIGHT
    foot = model.feet[stance]
    r_max = sole_reach_m(u, foot.length_m, foot.width_m)
    offset = float((nominal.feet[stance].pos_m[:2] - nominal.com_m[:2]) @ u)

    def reach(lengths: tuple[float, ...]) -> float:
        d = capturable_distance_m(r_max, lengths, step_time_s, body.omega_rad_s)
        return body.mass_kg * body.omega_rad_s * (offset + d)

    return reach(()), reach(tuple(step_lengths_m[:1])), reach(tuple(step_lengths_m))


def step_model(
    model: RobotModel, direction_deg: float, config: Path | None = None
) -> tuple[tuple[float, float], float]:
    """The controller's own limits (capturability.StepReach): (l_1, l_2) along the push and the step time.

    Sideways the first step can only go in under the body (the soles never cross where the hip roll cannot carry
    the leg across), the second out; across it, where the legs allow it."""
    settings = load_settings(config).balance
    nominal = NominalBody.of(model)
    body = BodyScale.of(model, nominal)
    reach = StepReach.of(model, nominal, BalanceScale.of(settings, body))
    u = _unit(direction_deg)
    sagittal = abs(float(u[0])) * (reach.forward_m if u[0] >= 0 else reach.backward_m)
    side = abs(float(u[1]))
    if side < 1e-9:
        return (sagittal, sagittal), reach.step_time_s
    first = sagittal + side * (reach.crossover_m if reach.crossover_m is not None else -reach.in_m)
    return (first, sagittal + side * reach.out_m), reach.step_time_s


def achieved_steps(
    model: RobotModel, direction_deg: float, trial_: Trial | None, config: Path | None = None
) -> dict[str, object]:
    """Step lengths along the push and step time (push to last touchdown, per step) actually achieved; the
    controller's limits (step_model) for what was not stepped."""
    u = _unit(direction_deg)
    (l1, l2), time_s = step_model(model, direction_deg, config)
    records = (trial_.balance.get("step_records") if trial_ is not None else None) or []
    out: dict[str, object] = {"steps": len(records), "measured": bool(records)}
    recoveries = (trial_.balance.get("recoveries") if trial_ is not None else None) or []
    if recoveries:
        # The controller's choice for the push (capturability.py): the first recovery, its LIPM margin.
        out.update(recovery=recoveries[0]["recovery"], recovery_margin_mm=recoveries[0]["margin_mm"])
    if records:
        along = [float((np.array(r["landed_m"]) - np.array(r["start_m"])) @ u) for r in records]
        l1 = along[0]
        l2 = along[1] if len(along) > 1 else l2
        last = max(r["touchdown_s"] for r in records)
        time_s = (last - PUSH_AT_S) / len(records)
        out.update(
            aim_error_mm_max=max(r["aim_error_mm"] for r in records),
            late_s_mean=round(float(np.mean([r["late_s"] for r in records])), 3),
            travel_mm_max=max(r["travel_mm"] for r in records),
            **trial_.truth,  # type: ignore[union-attr]
        )
    out.update(step_lengths_m=[round(l1, 4), round(l2, 4)], step_time_s=round(time_s, 3))
    return out


def stepping_goal_ns(hold_ns: float, best_2_step_ns: float, ratio: float) -> float:
    """The bar for a direction: ``ratio`` x hold, or 90 % of the LIPM 2-step bound with the controller's best
    steps (step_model) where that bound is itself below ``ratio`` x hold."""
    return ratio * hold_ns if best_2_step_ns >= ratio * hold_ns else 0.9 * best_2_step_ns


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", default="default")
    parser.add_argument("--columns", default=",".join(COLUMNS))
    parser.add_argument("--directions", default=None, help="comma-separated degrees (default: all 8)")
    parser.add_argument("--resolution", type=float, default=0.05, help="bisection grid, N s")
    parser.add_argument("--quick", action="store_true", help="CI: 3 directions, hold and default, 0.25 N s grid")
    parser.add_argument("--json", action="store_true")
    parser.add_argument(
        "--goal-ratio",
        type=float,
        default=1.2,
        help="the goal column's bar as a multiple of hold (default 1.2)",
    )
    parser.add_argument("--config", type=Path, default=None, help="behaviour settings YAML (default: shipped)")
    args = parser.parse_args()
    columns = [c for c in args.columns.split(",") if c]
    directions: tuple[float, ...] = DIRECTIONS_DEG
    resolution = args.resolution
    if args.quick:
        columns, directions, resolution = ["hold", "default"], QUICK_DIRECTIONS_DEG, 0.25
    if args.directions:
        directions = tuple(float(d) for d in args.directions.split(","))
    unknown = [c for c in columns if c not in COLUMNS]
    if unknown:
        parser.error(f"unknown columns {unknown}; choose from {', '.join(COLUMNS)}")
    model = RobotModel.load(args.robot)
    table: dict[str, dict[str, object]] = {}
    for direction in directions:
        zero, _, _ = lipm_bounds_ns(model, direction, (0.0, 0.0), 1.0)
        high = max(4.0 * zero, 1.0)
        row: dict[str, object] = {}
        trials: dict[str, Trial | None] = {}
        for c in columns:
            row[c], trials[c] = largest_impulse(args.robot, c, direction, resolution, high, args.config)
        ref = trials.get("default")
        steps = achieved_steps(model, direction, ref, args.config)
        lengths = steps["step_lengths_m"]
        j0, j1, j2 = lipm_bounds_ns(model, direction, (lengths[0], lengths[1]), float(steps["step_time_s"]))
        best_lengths, best_time_s = step_model(model, direction, args.config)
        best_2_step = lipm_bounds_ns(model, direction, best_lengths, best_time_s)[2]
        row.update(
            lipm_0_step_ns=round(j0, 3),
            lipm_1_step_ns=round(j1, 3),
            lipm_2_step_ns=round(j2, 3),
            lipm_2_step_best_ns=round(best_2_step, 3),
            achieved=steps,
        )
        if "hold" in row:
            row["goal_ns"] = round(stepping_goal_ns(float(row["hold"]), best_2_step, args.goal_ratio), 4)
        if ref is not None:
            row["peak_com_speed_m_s"] = round(ref.peak_speed_m_s, 3)
            row["stance_slip_mm"] = ref.slip_mm
            row["slip_after_recovery_mm"] = ref.slip_after_mm
        table[f"{direction:g}"] = row
        if not args.json:
            print(f"  {direction:g} deg: " + ", ".join(f"{c} {row[c]:.2f}" for c in columns), flush=True)
    body = BodyScale.of(model)
    result = {
        "robot": args.robot,
        "commit": git_commit(),
        "config": str(args.config) if args.config else "configs/behaviour.yaml",
        "mass_kg": round(body.mass_kg, 3),
        "push_duration_s": 0.1,
        "mood": MOOD,
        "resolution_ns": resolution,
        "goal_ratio": args.goal_ratio,
        "table": table,
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return
    print(
        f"largest survived trunk impulse (N s, 0.1 s push, grid {resolution} N s), robot {args.robot} "
        f"{body.mass_kg:.2f} kg, commit {result['commit']}, config {result['config']}; 0 deg = forward, 90 = left"
    )
    header = f"{'dir':>5}" + "".join(f"{c:>9}" for c in columns)
    header += f"{'x hold':>8}{'LIPM0':>7}{'LIPM1':>7}{'LIPM2':>7}{'best2':>7}{'goal':>7}"
    header += f"{'v_peak':>8}{'steps':>6}{'aim mm':>7}{'late s':>7}"
    header += f"{'true mm':>8}{'along':>6}{'across':>7}{'late':>6}{'lift':>5}"
    header += f"{'slip mm':>8}{'after':>6}  recovery (LIPM margin mm)"
    print(header)
    for direction, row in table.items():
        a = row["achieved"]
        ratio = (
            f"{row['default'] / row['hold']:8.2f}" if "default" in row and "hold" in row and row["hold"] else " " * 8
        )
        line = f"{direction:>5}" + "".join(f"{row[c]:>9.2f}" for c in columns) + ratio
        line += f"{row['lipm_0_step_ns']:>7.2f}{row['lipm_1_step_ns']:>7.2f}{row['lipm_2_step_ns']:>7.2f}"
        line += f"{row['lipm_2_step_best_ns']:>7.2f}{row.get('goal_ns', float('nan')):>7.3f}"
        line += f"{row.get('peak_com_speed_m_s', float('nan')):>8.2f}{a['steps']:>6}"
        line += f"{a.get('aim_error_mm_max', float('nan')):>7.1f}{a.get('late_s_mean', float('nan')):>7.2f}"
        line += f"{a.get('truth_error_mm_max', float('nan')):>8.1f}{a.get('truth_along_mm', float('nan')):>6.1f}"
        line += f"{a.get('truth_across_mm', float('nan')):>7.1f}{a.get('truth_late_s_mean', float('nan')):>6.2f}"
        line += f"{a.get('lift_share_min', float('nan')):>5.2f}"
        line += (
            f"{row.get('stance_slip_mm', float('nan')):>8.1f}{row.get('slip_after_recovery_mm', float('nan')):>6.1f}"
        )
        if "recovery" in a:
            line += f"  {a['recovery']} ({a['recovery_margin_mm']:+.1f})"
        print(line)


if __name__ == "__main__":
    main()
