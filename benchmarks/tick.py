"""The control tick's CPU cost against the physics it drives.

Definition (process CPU time, so other jobs on the host do not count, and differences, so
start-up and the simulator's own cost cancel):

    control CPU per tick = [(alive, long) - (alive, short)] - [(hold, long) - (hold, short)]
                           ----------------------------------------------------------------
                                        ticks in (long - short)

each term the CPU time of a fresh process running that simulation (``hold`` is position
hold of the stance: the loop, the simulator, the safety filter, no stack). Physics per tick
is mj_step timed alone (CPU time) on the same composed model, standing, for one 10 ms
control period (5 steps of 2 ms on the default robot). The ratio of the two is the figure
the goal is set on (<= 1, aim 0.5). Also printed: the marginal real-time factor of the
alive simulation (simulated seconds per CPU second, start-up excluded), the same for the
``hold`` runs (the simulator, its ground-truth monitor and the loop without the stack), the
alive run's wall-clock real-time factor, and the per-stage wall-time medians of the long
alive run.

With ``--compare DIR`` the same runs are made, interleaved, with the package from DIR (a
checkout of another commit, e.g. a `git worktree`), so both see the same host load; medians
over ``--repeats``.

    python benchmarks/tick.py [--robot default] [--long 25 --short 5] [--repeats 5] [--compare DIR] [--json]
    python benchmarks/tick.py --quick       # 10 s - 2 s, 1 repeat
    python benchmarks/tick.py --walk 0.15   # the same while walking (the hold runs and the physics stand)

Then the hardware path's CPU per tick, ``robot-idle run`` against ``robot-idle emulate``
(benchmarks/hardware_tick.py, its options ``--hardware-*``; ``--hardware-bus none`` skips it),
with ``--compare`` the other checkout's beside this one's.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
import hardware_tick  # the hardware path's table (benchmarks/hardware_tick.py)
from checkout_child import child_env, python_command
from commit_id import git_commit

from robot_idle.app.walk_command import parse_walk
from robot_idle.errors import ConfigError

# Runs in a fresh interpreter: one simulation, then (hold only) mj_step alone. Prints JSON.
# Uses only run_simulation / SimOptions, so it runs against older checkouts too.
_CHILD = r"""
import json, sys, time
import mujoco
from robot_idle.app.simulate import SimOptions, run_simulation
robot, behaviour, seconds, physics_periods = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4])
walk = None
if len(sys.argv) > 5:  # a walking command, as `robot-idle sim --walk` takes it (from 1 s)
    from robot_idle.app.walk_command import command_from
    walk = command_from(sys.argv[5], None)
outcome = run_simulation(SimOptions(robot=robot, seconds=seconds, behaviour=behaviour, mood="calm", walk=walk))
cpu_run = time.process_time()
out = {"cpu_s": cpu_run, "ticks": outcome.report.ticks, "fell": outcome.report.fell,
       "rtf_wall": outcome.report.extra.get("real_time_factor"),
       "stage_p50_us": {k: v["p50"] for k, v in outcome.report.extra.get("stage_us", {}).items()},
       "tick_p50_us": outcome.report.tick_us["p50"]}
if physics_periods:
    sim = outcome.sim
    m = sim.model
    d = mujoco.MjData(m)
    d.qpos[:] = sim.data.qpos
    d.qvel[:] = sim.data.qvel
    d.ctrl[:] = sim.data.ctrl
    steps = int(round(0.01 / m.opt.timestep))
    t0 = time.process_time()
    for _ in range(physics_periods):
        for _ in range(steps):
            mujoco.mj_step(m, d)
    out["physics_us_per_tick"] = (time.process_time() - t0) / physics_periods * 1e6
print(json.dumps(out))
"""


def child(
    code_dir: Path | None, robot: str, behaviour: str, seconds: float, physics_periods: int, walk: str | None = None
) -> dict[str, Any]:
    code_dir = code_dir or Path(__file__).resolve().parents[1]  # this checkout
    walking = [] if walk is None else [walk]
    proc = subprocess.run(
        # The checkout's code and its data (robots, configs), not the venv's checkout's: checkout_child.py.
        python_command(code_dir, "-c", _CHILD, robot, behaviour, str(seconds), str(physics_periods), *walking),
        env=child_env(code_dir),
        capture_output=True,
        text=True,
        check=True,
        cwd="/",  # no checkout on the path by accident
    )
    return json.loads(proc.stdout.strip().splitlines()[-1])


def one_repeat(code_dir: Path | None, robot: str, long_s: float, short_s: float, walk: str | None) -> dict[str, Any]:
    a_long = child(code_dir, robot, "alive", long_s, 0, walk)
    a_short = child(code_dir, robot, "alive", short_s, 0, walk)
    h_long = child(code_dir, robot, "hold", long_s, 2000)
    h_short = child(code_dir, robot, "hold", short_s, 0)
    ticks = a_long["ticks"] - a_short["ticks"]
    alive_cpu = a_long["cpu_s"] - a_short["cpu_s"]
    hold_cpu = h_long["cpu_s"] - h_short["cpu_s"]
    control_us = (alive_cpu - hold_cpu) / ticks * 1e6
    physics_us = h_long["physics_us_per_tick"]
    return {
        "control_cpu_us_per_tick": control_us,
        "physics_cpu_us_per_tick": physics_us,
        "ratio": control_us / physics_us,
        "alive_cpu_us_per_tick": alive_cpu / ticks * 1e6,
        "hold_cpu_us_per_tick": hold_cpu / ticks * 1e6,
        "rtf_cpu": (long_s - short_s) / alive_cpu,
        "rtf_hold_cpu": (long_s - short_s) / hold_cpu,
        "rtf_wall": a_long["rtf_wall"],
        "fell": a_long["fell"] or a_short["fell"],
        "stage_p50_us": a_long["stage_p50_us"],
        "tick_p50_us": a_long["tick_p50_us"],
    }


def medians(rows: list[dict[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key in rows[0]:
        if key == "stage_p50_us":
            out[key] = {s: statistics.median(r[key][s] for r in rows) for s in rows[0][key]}
        elif key == "fell":
            out[key] = any(r[key] for r in rows)
        else:
            out[key] = statistics.median(r[key] for r in rows)
    out["ratio_all"] = [round(r["ratio"], 3) for r in rows]
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", default="default")
    parser.add_argument("--long", type=float, default=25.0, help="simulated seconds of the long runs")
    parser.add_argument("--short", type=float, default=5.0, help="simulated seconds of the short runs")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--compare", type=Path, default=None, help="another checkout, measured interleaved")
    parser.add_argument("--quick", action="store_true", help="10 s - 2 s, one repeat")
    parser.add_argument("--json", action="store_true")
    parser.add_argument(
        "--walk",
        default=None,
        metavar="VX[,VY,WZ]",
        help="the alive runs walk this command from 1 s (as `robot-idle sim --walk`): the walking tick's cost "
        "against the same standing physics",
    )
    hardware_tick.add_arguments(parser)
    args = parser.parse_args()
    if args.walk is not None:
        try:
            parse_walk(args.walk)  # a bad command in one line here, not a traceback from the first child
        except ConfigError as exc:
            raise SystemExit(f"tick.py: {exc}") from None
    long_s, short_s, repeats = (10.0, 2.0, 1) if args.quick else (args.long, args.short, args.repeats)
    variants: dict[str, Path | None] = {"this": None}
    if args.compare is not None:
        variants = {"compare": args.compare.resolve(), "this": None}
    rows: dict[str, list[dict[str, Any]]] = {name: [] for name in variants}
    for code in variants.values():
        # A checkout with no numba cache yet compiles its kernels in its first run (about 20 s of CPU),
        # which would land in one term of the difference only: one short run first fills the cache.
        child(code, args.robot, "alive", 0.05, 0)
    for _ in range(repeats):
        for name, code in variants.items():  # interleaved: both see the same stretch of host load
            rows[name].append(one_repeat(code, args.robot, long_s, short_s, args.walk))
    result = {name: medians(r) for name, r in rows.items()}
    commits = {name: git_commit(code) if code is not None else git_commit() for name, code in variants.items()}
    if args.json:
        hardware = hardware_tick.report(args, args.compare, args.quick) if args.hardware_bus != "none" else None
        print(
            json.dumps(
                {
                    "robot": args.robot,
                    "walk": args.walk,
                    "long_s": long_s,
                    "short_s": short_s,
                    "commits": commits,
                    "results": result,
                    "hardware": hardware,
                },
                indent=2,
            )
        )
        return
    names = list(result)
    print(
        f"robot {args.robot}; CPU per tick from ({long_s:g} s - {short_s:g} s) runs, alive - hold; "
        + (f"alive walking {args.walk} from 1 s; " if args.walk else "")
        + f"median of {repeats}"
        + (f"; compare = {args.compare}" if args.compare else "")
    )
    print(f"{'':<36}" + "".join(f"{n:>14}" for n in names))
    print(f"{'commit':<36}" + "".join(f"{commits[n]:>14}" for n in names))
    lines = (
        ("control tick CPU us", "control_cpu_us_per_tick", "{:.1f}"),
        ("physics (mj_step x 10 ms) CPU us", "physics_cpu_us_per_tick", "{:.1f}"),
        ("control / physics", "ratio", "{:.2f}"),
        ("alive process CPU us per tick", "alive_cpu_us_per_tick", "{:.1f}"),
        ("hold process CPU us per tick", "hold_cpu_us_per_tick", "{:.1f}"),
        ("real-time factor (CPU, marginal)", "rtf_cpu", "{:.1f}"),
        ("  simulator + loop alone (hold, CPU)", "rtf_hold_cpu", "{:.1f}"),
        ("real-time factor (wall, long run)", "rtf_wall", "{:.1f}"),
        ("tick p50 us (wall, long run)", "tick_p50_us", "{:.1f}"),
    )
    for label, key, fmt in lines:
        print(f"{label:<36}" + "".join(f"{fmt.format(result[n][key]):>14}" for n in names))
    for stage in result[names[-1]]["stage_p50_us"]:
        cells = "".join(f"{result[n]['stage_p50_us'].get(stage, float('nan')):>14.1f}" for n in names)
        print(f"{'  stage ' + stage + ' p50 us (wall)':<36}" + cells)
    print("ratios per repeat: " + "; ".join(f"{n}: {result[n]['ratio_all']}" for n in names))
    if any(result[n]["fell"] for n in names):
        print("note: a run fell; its figures are not a quiet stance")
    if args.hardware_bus != "none":
        print()
        hardware_tick.report(args, args.compare, args.quick)


if __name__ == "__main__":
    main()
