"""Per-tick cost of the stack on the default robot, against the physics it drives.

Runs the alive behaviour (estimator, controller, gestures, IK, feedback, safety) in
MuJoCo for a stretch of simulated stance and prints, per stage, the median / p99 / max
wall time of one tick, beside the time MuJoCo takes for one control period of physics
(the 100 Hz tick is 5 steps of 2 ms) and the resulting real-time factor. Everything is
measured in the same run.

    python benchmarks/tick.py [--seconds 30] [--robot default] [--mood calm] [--json]
"""

from __future__ import annotations

import argparse
import json
import time

import mujoco
import numpy as np

from robot_idle.app.simulate import SimOptions, run_simulation


def physics_period_us(outcome, repeats: int = 2000) -> dict[str, float]:  # type: ignore[no-untyped-def]
    """Wall time of one control period of physics (mj_step x steps per tick), from the run's end state."""
    sim = outcome.sim
    m, d = sim.model, mujoco.MjData(sim.model)
    d.qpos[:] = sim.data.qpos
    d.ctrl[:] = sim.data.ctrl
    steps = int(round(0.01 / m.opt.timestep))
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter_ns()
        for _ in range(steps):
            mujoco.mj_step(m, d)
        samples.append((time.perf_counter_ns() - t0) / 1000.0)
    a = np.asarray(samples)
    return {"p50": float(np.percentile(a, 50)), "p99": float(np.percentile(a, 99)), "max": float(a.max())}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=30.0)
    parser.add_argument("--robot", default="default")
    parser.add_argument("--mood", default="calm")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    outcome = run_simulation(SimOptions(robot=args.robot, seconds=args.seconds, behaviour="alive", mood=args.mood))
    report = outcome.report
    stages = dict(report.extra["stage_us"])
    stages["whole tick (all stages + write)"] = report.tick_us
    physics = physics_period_us(outcome)
    result = {
        "robot": report.robot,
        "seconds": report.seconds,
        "ticks": report.ticks,
        "stages_us": stages,
        "physics_per_tick_us": physics,
        "real_time_factor": report.extra["real_time_factor"],
        "tick_over_physics_p50": stages["whole tick (all stages + write)"]["p50"] / physics["p50"],
        "fell": report.fell,
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return
    print(f"robot {report.robot}, {report.seconds:.0f} s simulated at 100 Hz, mood {args.mood}, fell: {report.fell}")
    print(f"{'stage':<34}{'p50 us':>10}{'p99 us':>10}{'max us':>10}")
    for name, p in stages.items():
        print(f"{name:<34}{p['p50']:>10.1f}{p['p99']:>10.1f}{p['max']:>10.1f}")
    print(f"{'physics, one 10 ms period':<34}{physics['p50']:>10.1f}{physics['p99']:>10.1f}{physics['max']:>10.1f}")
    print(
        f"tick / physics (p50): {result['tick_over_physics_p50']:.2f};  real-time factor of the whole run: "
        f"{result['real_time_factor']}x;  budget at 100 Hz: 10000 us"
    )


if __name__ == "__main__":
    main()
