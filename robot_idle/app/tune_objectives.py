"""Objectives for ``robot-idle tune``: fast proxies of benchmarks/push.py and benchmarks/alive.py, and
the walk objective on the measurement benchmarks/walk.py makes (robot_idle/app/walk_measure.py).

Each takes a trial's files and returns an ``Evaluation``: a score to maximise, the measured
numbers behind it (for the before/after table) and hard constraints (<= 0 is satisfied: no
fall, no joint-limit violation, no slip, repetition under its goal, every step under the
servo's speed). A violated constraint zeroes the score and tells the sampler so.

The push objective's code is its own and small on purpose: the benchmark may change, the
objective of a study must not change under it. Walking is measured by the one walk
measurement benchmarks/walk.py uses (robot_idle.app.walk_measure), and the alive objective
measures what benchmarks/alive.py prints with the same code (robot_idle.app.alive_measure), so a
study's score and the benchmark's table are the same numbers.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from robot_idle.app.alive_measure import MoodRun, measure, nearest_centroid, run_mood, window_features
from robot_idle.app.simulate import SimOptions, run_simulation
from robot_idle.app.tune_space import PushOptions, TrialFiles, TuningSpace, WalkOptions
from robot_idle.app.walk_measure import highest_forward, main_component, measure_walk
from robot_idle.pipeline.gestures.moods import load_mood_library
from robot_idle.simulation.mujoco_backend import Push
from robot_idle.simulation.telemetry import RunReport

# (step, intermediate score) -> True if the trial should stop (Optuna's pruner said so). Push and walk
# report an upper bound of the final score (it can only fall from there); alive an early estimate.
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


# -- push -----------------------------------------------------------------------------------


def survives(
    files: TrialFiles, robot: str, options: PushOptions, direction_deg: float, impulse_ns: float
) -> tuple[bool, int]:
    """One push (0.1 s on the trunk) after quiet stance: (no fall within settle_s, limit violations)."""
    report = _push_run(files, robot, options, (Push(options.push_at_s, direction_deg, impulse_ns),))
    return not report.fell, report.limit_violations


def _push_run(files: TrialFiles, robot: str, options: PushOptions, pushes: tuple[Push, ...]) -> RunReport:
    """The push objective's run: quiet stance until push_at_s, then settle_s, with ``pushes``."""
    return run_simulation(
        SimOptions(
            robot=robot,
            seconds=options.push_at_s + options.settle_s,
            seed=options.seed,
            behaviour=options.behaviour,
            mood=options.mood,
            settings_path=files.behaviour,
            moods_dir=files.moods_dir,
            pushes=pushes,
            strategies=options.strategy_overrides,
        )
    ).report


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


def push_objective(files: TrialFiles, robot: str, space: TuningSpace, report: Report) -> Evaluation:
    """The weakest direction's largest survived impulse (N s): the envelope's inner edge."""
    options = space.push
    quiet = _push_run(files, robot, options, ())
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


def alive_objective(files: TrialFiles, robot: str, space: TuningSpace, report: Report) -> Evaluation:
    """Moods told apart across seeds (benchmarks/alive.py's measure: robot_idle.app.alive_measure), with
    repetition, speed, falls, limits and slip as constraints."""
    options = space.alive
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


# -- walk -----------------------------------------------------------------------------------


def _walk_options(files: TrialFiles, robot: str, options: WalkOptions) -> SimOptions:
    return SimOptions(
        robot=robot,
        seconds=options.seconds,
        seed=options.seed,
        mood=options.mood,
        settings_path=files.behaviour,
        moods_dir=files.moods_dir,
    )


def walk_objective(files: TrialFiles, robot: str, space: TuningSpace, report: Report) -> Evaluation:
    """1 - mean tracking error over the commands - slip_weight x largest loaded-foot slip / its limit.

    Constraints: no fall, no joint-limit violation, no loaded sole sliding past ``max_slip_mm``.
    """
    options = space.walk
    sim = _walk_options(files, robot, options)
    metrics: dict[str, float] = {}
    errors: list[float] = []
    slips: list[float] = []
    falls = violations = 0
    for step, command in enumerate(options.commands):
        m = measure_walk(sim, command).measurement
        label = "walk_" + "_".join(f"{v:g}" for v in command)
        metrics[f"{label}_error"] = m.tracking_error
        metrics[f"{label}_slip_mm"] = m.slip_mm
        metrics[f"{label}_achieved"] = m.achieved[main_component(command)]
        errors.append(m.tracking_error)
        slips.append(m.slip_mm)
        falls += int(m.fell)
        violations += m.limit_violations
        # The best the trial can still score: every command left tracked exactly, without slip.
        bound = _walk_bound(errors, slips, options) if not falls else 0.0
        last = step == len(options.commands) - 1
        if not last and report(step, bound):
            return Evaluation(bound, metrics, {}, pruned=True)
    metrics["tracking_error_mean"] = float(np.mean(errors))
    metrics["slip_max_mm"] = max(slips)
    metrics["falls"] = float(falls)
    constraints = {
        "fell": float(falls),
        "limits": float(violations),
        "slip_mm": max(slips) - options.max_slip_mm,
    }
    feasible = all(v <= 0 for v in constraints.values())
    return Evaluation(_walk_score(errors, slips, options) if feasible else 0.0, metrics, constraints)


def _walk_score(errors: list[float], slips: list[float], options: WalkOptions) -> float:
    return 1.0 - float(np.mean(errors)) - options.slip_weight * max(slips) / options.max_slip_mm


def _walk_bound(errors: list[float], slips: list[float], options: WalkOptions) -> float:
    n = len(options.commands)
    return 1.0 - float(np.sum(errors)) / n - options.slip_weight * max(slips) / options.max_slip_mm


def walk_ladder(files: TrialFiles, robot: str, space: TuningSpace) -> dict[str, float]:
    """The highest forward speed of ``walk.ladder_m_s`` walked without a fall (measured after a study)."""
    options = space.walk
    if not options.ladder_m_s:
        return {}
    best, at = highest_forward(_walk_options(files, robot, options), options.ladder_m_s)
    extra = {"highest_forward_m_s": best}
    if at is not None:
        extra["highest_forward_achieved_m_s"] = at.achieved[0]
        extra["highest_forward_slip_mm"] = at.slip_mm
    return extra


def no_extra(files: TrialFiles, robot: str, space: TuningSpace) -> dict[str, float]:
    return {}


@dataclass(frozen=True)
class Objective:
    """What a trial is scored by, and what is measured once more on the base and best files after the study."""

    evaluate: Callable[[TrialFiles, str, TuningSpace, Report], Evaluation]
    after_study: Callable[[TrialFiles, str, TuningSpace], dict[str, float]] = no_extra
    # Its intermediate reports bound the final score from above: a trial is hopeless once its
    # bound is no better than the best complete trial (else the median of the others is the test).
    reports_bounds: bool = False


OBJECTIVES: dict[str, Objective] = {
    "push": Objective(push_objective, reports_bounds=True),
    "alive": Objective(alive_objective),
    "walk": Objective(walk_objective, walk_ladder, reports_bounds=True),
}


def evaluate(space: TuningSpace, files: TrialFiles, robot: str, report: Report) -> Evaluation:
    return OBJECTIVES[space.objective].evaluate(files, robot, space, report)
