"""Whole-body IK benchmark: the project's solver against a mink-only baseline on the same tasks.

Each scenario feeds both solvers the same targets, tick by tick, interleaved (so both see the
same machine load), and times one ``solve`` per tick: the tick's IK with all five effectors.
It then runs each solver alone over the same targets ("solo": nothing else between its ticks,
warmer caches) and reports that median too.

    pip install -e ".[bench]"     # mink, for the baseline
    python benchmarks/ik.py [--robot default] [--ticks 2000] [--json] [--quick]

Scenarios (100 Hz ticks):
  track   reachable whole-body motion: forward kinematics of every joint swinging around the
          stance (0.05-0.2 rad, 0.2-0.8 Hz): the swing foot, pelvis, hands and gaze all move.
  idle    quiet standing with small, slow motions (0.03 rad, 0.1-0.4 Hz): the usual tick.
  sway    both feet down, the pelvis swaying 2 cm sideways; the support foot switches at
          every crossing of the midline, as in weight shifts and walking.
  reach   hands 0.5 m out of reach and the gaze straight behind: best approximation.
Residuals for track, idle and sway are for reachable targets (they come from forward
kinematics of configurations inside the limits).
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import platform
import sys
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np
from mink_baseline import MinkWholeBodyIK  # beside this script (needs the bench extra)

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.ik.effector_kinematics import FOOT_OF_SIDE
from robot_idle.pipeline.ik.settings import IKSettings
from robot_idle.pipeline.ik.solver import WholeBodyIK
from robot_idle.pipeline.ik.targets import IKTargets
from robot_idle.robot.model import RobotModel

TICK_S = 0.01
WARMUP_TICKS = 10  # the first ticks (settling onto the first targets) are not timed


@dataclass(frozen=True)
class Row:
    scenario: str
    solver: str
    median_us: float
    p99_us: float
    median_solo_us: float
    iterations_mean: float
    iterations_max: int
    position_residual_max_mm: float
    position_residual_p99_mm: float
    angle_residual_max_deg: float
    within_1mm_1deg: float
    support_drift_max_mm: float
    joint_step_last_100_max_rad: float
    median_vs_mink: float


class _Oracle:
    """Effector poses of a configuration with the support foot on an anchor."""

    def __init__(self, robot: RobotModel) -> None:
        self._ik = WholeBodyIK(robot, IKSettings())
        self.anchor = self._ik.support_anchor

    def targets(self, q: np.ndarray, support: Side, anchor: Pose) -> IKTargets:
        self._ik.reset(q, support, anchor)
        w = self._ik.achieved
        return IKTargets(
            support,
            w[FOOT_OF_SIDE[support.other]],
            w["pelvis"],
            w["left_hand"].pos_m,
            w["right_hand"].pos_m,
            w["head"].rot[:, 0],
        )


def _joint_motion(
    robot: RobotModel, seed: int, amp_rad: tuple[float, float], freq_hz: tuple[float, float]
) -> Callable[[float], np.ndarray]:
    rng = np.random.default_rng(seed)
    n = robot.n_joints
    amp = rng.uniform(*amp_rad, n)
    freq = rng.uniform(*freq_hz, n)
    phase = rng.uniform(0.0, 2 * np.pi, n)
    lo, hi = robot.lower_rad + 0.02, robot.upper_rad - 0.02
    return lambda t: np.clip(robot.stance_rad + amp * np.sin(2 * np.pi * freq * t + phase), lo, hi)


def scenario_targets(name: str, robot: RobotModel, ticks: int, seed: int) -> tuple[list[IKTargets], np.ndarray, Pose]:
    """The tick-by-tick targets of a scenario, the start configuration and the support anchor."""
    oracle = _Oracle(robot)
    anchor = oracle.anchor
    if name in ("track", "idle"):
        motion = _joint_motion(
            robot, seed, (0.05, 0.2) if name == "track" else (0.02, 0.04), (0.2, 0.8) if name == "track" else (0.1, 0.4)
        )
        return [oracle.targets(motion(k * TICK_S), Side.LEFT, anchor) for k in range(ticks)], motion(0.0), anchor
    if name == "sway":
        stand = oracle.targets(robot.stance_rad, Side.LEFT, anchor)
        feet = {Side.LEFT: anchor, Side.RIGHT: stand.swing_foot}
        lateral = feet[Side.LEFT].pos_m - feet[Side.RIGHT].pos_m
        lateral = lateral / np.linalg.norm(lateral)
        out = []
        for k in range(ticks):
            shift = 0.02 * np.sin(2 * np.pi * 0.5 * k * TICK_S)
            support = Side.LEFT if shift >= 0.0 else Side.RIGHT  # the weight is over the left foot
            pelvis = Pose(stand.pelvis.pos_m + shift * lateral, stand.pelvis.rot)
            out.append(
                IKTargets(
                    support,
                    feet[support.other],
                    pelvis,
                    stand.left_hand_m + shift * lateral,
                    stand.right_hand_m + shift * lateral,
                    stand.gaze_dir,
                )
            )
        return out, robot.stance_rad.copy(), anchor
    if name == "reach":
        stand = oracle.targets(robot.stance_rad, Side.LEFT, anchor)
        out = []
        for k in range(ticks):
            wobble = 0.05 * np.sin(2 * np.pi * 0.3 * k * TICK_S)
            out.append(
                IKTargets(
                    Side.LEFT,
                    stand.swing_foot,
                    stand.pelvis,
                    stand.left_hand_m + np.array([0.3, 0.5 + wobble, 0.2]),
                    stand.right_hand_m + np.array([0.3, -0.5 - wobble, 0.2]),
                    -stand.gaze_dir,
                )
            )
        return out, robot.stance_rad.copy(), anchor
    raise ValueError(f"unknown scenario {name!r}")


SCENARIOS = ("track", "idle", "sway", "reach")


def run_scenario(name: str, robot: RobotModel, settings: IKSettings, ticks: int, seed: int) -> list[Row]:
    targets, start, anchor = scenario_targets(name, robot, ticks, seed)
    # "own-tight": the same solver with a 5x tighter tolerance, so that its residuals are at or
    # below mink's (which lands closer in one iteration): the speed comparison at equal accuracy.
    tight = settings.model_copy(
        update={
            "position_tolerance_m": settings.position_tolerance_m / 5,
            "orientation_tolerance_rad": settings.orientation_tolerance_rad / 5,
        }
    )
    solvers = {
        "own": WholeBodyIK(robot, settings),
        "own-tight": WholeBodyIK(robot, tight),
        "mink": MinkWholeBodyIK(robot, settings),
    }
    for ik in solvers.values():
        ik.reset(start, targets[0].support, anchor)
    record = {key: {"t": [], "it": [], "pos": [], "ang": [], "drift": [], "q": []} for key in solvers}
    feet = {key: {side: None for side in Side} for key in solvers}
    order = list(solvers)
    gc.collect()
    for k, tick in enumerate(targets):
        for key in order[k % len(order) :] + order[: k % len(order)]:  # rotate who goes first
            ik = solvers[key]
            t0 = time.perf_counter_ns()
            result = ik.solve(tick, TICK_S)
            elapsed = time.perf_counter_ns() - t0
            rec = record[key]
            if k >= WARMUP_TICKS:
                rec["t"].append(elapsed / 1000.0)
                rec["it"].append(result.iterations)
            rec["pos"].append(max(r.position_error_m for r in result.residuals.values()))
            rec["ang"].append(max(r.angle_error_rad for r in result.residuals.values()))
            rec["q"].append(np.array(result.q_rad))
            support_foot = result.achieved[FOOT_OF_SIDE[result.support]].pos_m
            held = feet[key][result.support]
            if held is None or (k > 0 and targets[k - 1].support is not result.support):
                feet[key][result.support] = np.array(support_foot)  # where it was put down
            else:
                rec["drift"].append(float(np.linalg.norm(support_foot - held)))
    solo = {key: _solo_median(type(ik)(robot, ik.settings), targets, start, anchor) for key, ik in solvers.items()}
    rows = []
    mink_median = float(np.median(record["mink"]["t"]))
    settle = min(ticks // 2, 200)  # residuals after the start transient
    for key, rec in record.items():
        pos = np.array(rec["pos"][settle:])
        ang = np.array(rec["ang"][settle:])
        q = np.array(rec["q"])
        median = float(np.median(rec["t"]))
        rows.append(
            Row(
                scenario=name,
                solver=key,
                median_us=median,
                p99_us=float(np.percentile(rec["t"], 99)),
                median_solo_us=solo[key],
                iterations_mean=float(np.mean(rec["it"])),
                iterations_max=int(np.max(rec["it"])),
                position_residual_max_mm=float(pos.max() * 1e3),
                position_residual_p99_mm=float(np.percentile(pos, 99) * 1e3),
                angle_residual_max_deg=float(np.degrees(ang.max())),
                within_1mm_1deg=float(np.mean((pos < 1e-3) & (ang < np.radians(1.0)))),
                support_drift_max_mm=float(max(rec["drift"], default=0.0) * 1e3),
                joint_step_last_100_max_rad=float(np.abs(np.diff(q[-100:], axis=0)).max()),
                median_vs_mink=median / mink_median,
            )
        )
    return rows


def _solo_median(ik: WholeBodyIK | MinkWholeBodyIK, targets: list[IKTargets], start: np.ndarray, anchor: Pose) -> float:
    """Median solve time with this solver alone in the loop (nothing else between its ticks)."""
    ik.reset(start, targets[0].support, anchor)
    times = []
    gc.collect()
    for k, tick in enumerate(targets):
        t0 = time.perf_counter_ns()
        ik.solve(tick, TICK_S)
        if k >= WARMUP_TICKS:
            times.append((time.perf_counter_ns() - t0) / 1000.0)
    return float(np.median(times))


def _table(rows: list[Row]) -> str:
    head = (
        "scenario",
        "solver",
        "median us",
        "p99 us",
        "solo median us",
        "iters",
        "max it",
        "pos max mm",
        "pos p99 mm",
        "ang max deg",
        "<=1mm/1deg",
        "drift mm",
        "step tail rad",
        "vs mink",
    )
    lines = [" | ".join(head), " | ".join("---" for _ in head)]
    for r in rows:
        lines.append(
            " | ".join(
                [
                    r.scenario,
                    r.solver,
                    f"{r.median_us:.0f}",
                    f"{r.p99_us:.0f}",
                    f"{r.median_solo_us:.0f}",
                    f"{r.iterations_mean:.2f}",
                    str(r.iterations_max),
                    f"{r.position_residual_max_mm:.3f}",
                    f"{r.position_residual_p99_mm:.3f}",
                    f"{r.angle_residual_max_deg:.3f}",
                    f"{100 * r.within_1mm_1deg:.1f}%",
                    f"{r.support_drift_max_mm:.2g}",
                    f"{r.joint_step_last_100_max_rad:.2g}",
                    f"{r.median_vs_mink:.2f}",
                ]
            )
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="default", help="shipped robot name or path to a robot YAML")
    parser.add_argument("--ticks", type=int, default=2000, help="ticks per scenario (100 Hz)")
    parser.add_argument("--quick", action="store_true", help="a smoke run for CI: 300 ticks per scenario")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--scenario", choices=SCENARIOS, action="append", help="run only these (repeatable)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    args = parser.parse_args(argv)
    if args.quick:
        args.ticks = 300
    robot = RobotModel.load(args.robot)
    settings = IKSettings()
    rows: list[Row] = []
    for name in args.scenario or SCENARIOS:
        rows.extend(run_scenario(name, robot, settings, args.ticks, args.seed))
    meta = {
        "robot": robot.name,
        "joints": robot.n_joints,
        "ticks": args.ticks,
        "tick_s": TICK_S,
        "iterations_per_tick": settings.iterations_per_tick,
        "python": platform.python_version(),
        "cpus": os.cpu_count(),
        "load_average": os.getloadavg()[0] if hasattr(os, "getloadavg") else None,
    }
    if args.json:
        print(json.dumps({"meta": meta, "rows": [asdict(r) for r in rows]}, indent=2))
    else:
        print(
            f"robot {robot.name} ({robot.n_joints} joints), {args.ticks} ticks per scenario at "
            f"{1 / TICK_S:.0f} Hz, up to {settings.iterations_per_tick} iterations per tick, "
            f"{meta['cpus']} CPUs, load average {meta['load_average']:.2f}"
        )
        print(_table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
