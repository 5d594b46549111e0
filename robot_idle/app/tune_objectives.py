"""Objectives for ``robot-idle tune``: fast proxies of benchmarks/push.py and benchmarks/alive.py.

Each takes a trial's files and returns an ``Evaluation``: a score to maximise, the measured
numbers behind it (for the before/after table) and hard constraints (<= 0 is satisfied: no
fall, no joint-limit violation, no slip, repetition under its goal, every step under the
servo's speed). A violated constraint zeroes the score and tells the sampler so.

The push objective's code is its own and small on purpose: the benchmark may change, the
objective of a study must not change under it. The alive objective measures what
benchmarks/alive.py prints, with the same code (robot_idle.app.alive_measure), so a study's
score and the benchmark's table are the same numbers.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from robot_idle.app.alive_measure import MoodRun, measure, nearest_centroid, run_mood, window_features
from robot_idle.app.simulate import BEHAVIOURS, SimOptions, run_simulation
from robot_idle.app.tune_space import AliveOptions, PushOptions, TrialFiles
from robot_idle.errors import ConfigError
from robot_idle.pipeline.gestures.moods import load_mood_library
from robot_idle.simulation.mujoco_backend import Push

# (step, intermediate score) -> True if the trial should stop (Optuna's pruner said so)
Report = Callable[[int, float], bool]


@dataclass(frozen=True)
class Evaluation:
    score: float
    metrics: dict[str, float]
    constraints: dict[str, float] = field(default_factory=dict)  # <= 0: satisfied
    pruned: bool = False

    @property
    def feasible(self) -> bool:
        return all(v <= 0 for v in self.constraints.values())


def refuse_walk() -> None:
    """No walking controller in this stack: a walk objective would measure nothing."""
    behaviours = ", ".join(sorted(BEHAVIOURS))
    raise ConfigError(
        "--objective",
        "walk",
        f"there is no walking controller to tune (behaviours: {behaviours}); use push or alive",
    )


# -- push -----------------------------------------------------------------------------------


def survives(
    files: TrialFiles, robot: str, options: PushOptions, direction_deg: float, impulse_ns: float
) -> tuple[bool, int]:
    """One push (0.1 s on the trunk) after quiet stance: (no fall within settle_s, limit violations)."""
    outcome = run_simulation(
        SimOptions(
            robot=robot,
            seconds=options.push_at_s + options.settle_s,
            seed=options.seed,
            behaviour=options.behaviour,
            mood=options.mood,
            settings_path=files.behaviour,
            moods_dir=files.moods_dir,
            pushes=(Push(options.push_at_s, direction_deg, impulse_ns),),
        )
    )
    return not outcome.report.fell, outcome.report.limit_violations


def largest_impulse(files: TrialFiles, robot: str, options: PushOptions, direction_deg: float) -> tuple[float, int]:
    """Bisection between survived and fell, ``options.iterations`` steps from [0, max_impulse_ns]."""
    low, high, violations = 0.0, options.max_impulse_ns, 0
    for _ in range(options.iterations):
        mid = 0.5 * (low + high)
        ok, bad = survives(files, robot, options, direction_deg, mid)
        violations += bad
        if ok:
            low = mid
        else:
            high = mid
    return low, violations


def push_objective(files: TrialFiles, robot: str, options: PushOptions, report: Report) -> Evaluation:
    """The weakest direction's largest survived impulse (N s): the envelope's inner edge."""
    quiet = run_simulation(
        SimOptions(
            robot=robot,
            seconds=options.push_at_s + options.settle_s,
            seed=options.seed,
            behaviour=options.behaviour,
            mood=options.mood,
            settings_path=files.behaviour,
            moods_dir=files.moods_dir,
        )
    ).report
    metrics: dict[str, float] = {
        "quiet_fell": float(quiet.fell),
        "quiet_slip_mm": quiet.max_stance_slip_mm,
        "quiet_limit_violations": float(quiet.limit_violations),
    }
    constraints = {
        "fell": float(quiet.fell),
        "limits": float(quiet.limit_violations),
        "slip_mm": quiet.max_stance_slip_mm - options.max_slip_mm,
    }
    if quiet.fell or quiet.limit_violations or quiet.max_stance_slip_mm > options.max_slip_mm:
        return Evaluation(0.0, metrics, constraints)
    envelope: list[float] = []
    violations = 0
    for step, direction in enumerate(options.directions_deg):
        impulse, bad = largest_impulse(files, robot, options, direction)
        violations += bad
        envelope.append(impulse)
        metrics[f"push_{direction:g}deg_ns"] = impulse
        # The running minimum only falls: a trial already below the others' is hopeless
        # (after the last direction there is nothing left to save).
        last = step == len(options.directions_deg) - 1
        if not last and report(step, min(envelope)):
            return Evaluation(min(envelope), metrics, constraints, pruned=True)
    constraints["limits"] = float(violations)
    metrics["push_min_ns"] = min(envelope)
    metrics["push_mean_ns"] = float(np.mean(envelope))
    score = min(envelope) if violations == 0 else 0.0
    return Evaluation(score, metrics, constraints)


# -- alive ----------------------------------------------------------------------------------


def _run(files: TrialFiles, robot: str, mood: str, seconds: float, seed: int) -> MoodRun:
    return run_mood(mood, seconds, seed, robot, settings_path=files.behaviour, moods_dir=files.moods_dir)


def alive_objective(files: TrialFiles, robot: str, options: AliveOptions, report: Report) -> Evaluation:
    """Moods told apart across seeds (benchmarks/alive.py's measure: robot_idle.app.alive_measure), with
    repetition, speed, falls, limits and slip as constraints."""
    moods = list(options.moods or load_mood_library(files.moods_dir).names)
    train_runs = [_run(files, robot, m, options.seconds, options.train_seed) for m in moods]
    # An early estimate from one seed (first half against second half) lets the pruner stop a hopeless trial.
    halves = {r.mood: window_features(r.q_rad, r.dt_s, True) for r in train_runs}
    early = nearest_centroid(
        {m: f[: len(f) // 2] for m, f in halves.items()}, {m: f[len(f) // 2 :] for m, f in halves.items()}
    ).mean
    if report(0, early):
        return Evaluation(early, {}, {}, pruned=True)
    test_runs = [_run(files, robot, m, options.seconds, options.test_seed) for m in moods]
    result = measure(train_runs + test_runs)
    metrics: dict[str, float] = {
        "told_apart_mean": result.told_apart.mean,
        "told_apart_motion_mean": result.told_apart_motion.mean,
        "told_apart_min": result.told_apart.worst,
        "told_apart_motion_min": result.told_apart_motion.worst,
        "slip_mm_max": result.worst_slip_mm,
    }
    for m in result.moods:
        metrics[f"{m.mood}_told_apart"] = m.told_apart
        metrics[f"{m.mood}_told_apart_motion"] = m.told_apart_motion
        metrics[f"{m.mood}_repetition"] = m.repetition
        metrics[f"{m.mood}_step_over_limit"] = m.step_over_limit
    constraints = {
        "fell": float(sum(m.fell for m in result.moods)),
        "limits": float(result.limit_violations),
        "repetition": result.worst_repetition - options.max_repetition,
        "step_over_limit": result.worst_step_over_limit - 1.0,
        "slip_mm": result.worst_slip_mm - options.max_slip_mm,
    }
    w = options.motion_weight
    score = (1 - w) * result.told_apart.mean + w * result.told_apart_motion.mean
    feasible = all(v <= 0 for v in constraints.values())
    return Evaluation(score if feasible else 0.0, metrics, constraints)


def evaluate(
    objective: str, files: TrialFiles, robot: str, push: PushOptions, alive: AliveOptions, report: Report
) -> Evaluation:
    if objective == "push":
        return push_objective(files, robot, push, report)
    if objective == "alive":
        return alive_objective(files, robot, alive, report)
    if objective == "walk":
        refuse_walk()
    raise ConfigError("--objective", objective, "unknown objective; choose push, walk or alive")
