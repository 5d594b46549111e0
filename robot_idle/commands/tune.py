"""``robot-idle tune``: search the parameters a tuning file declares, with Optuna."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from robot_idle.app.tune import TuneOptions, tune
from robot_idle.app.tune_objectives import OBJECTIVES
from robot_idle.app.tune_space import BaseFiles, load_space
from robot_idle.commands._arg_types import seed_number


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "tune",
        help="tune behaviour or mood parameters against an objective (Optuna)",
        description="Search the parameters a tuning file (configs/tuning/OBJECTIVE.yaml by default) declares "
        "tunable. --jobs local workers share a journal file in --out; the same --out resumes. --storage URL "
        "(e.g. sqlite:///study.db) lets the same command on several machines join one study. Writes the tuned "
        "files, a before/after table and history and importance PNGs into --out.",
    )
    p.add_argument("--robot", default="default", help="shipped robot name or path to a robot YAML")
    p.add_argument(
        "--objective",
        required=True,
        choices=sorted(OBJECTIVES),
        help="what a trial scores: push (the envelope pushes survive), walk (speed tracking, slip), alive (motion "
        "quality in quiet stance); docs/tuning.md",
    )
    p.add_argument("--space", default=None, help="tuning file (default: configs/tuning/OBJECTIVE.yaml)")
    p.add_argument("--trials", type=int, default=20, help="finished trials the study should hold (old ones count)")
    p.add_argument("--jobs", type=int, default=1, help="local worker processes")
    p.add_argument("--storage", default=None, help="RDB URL to share the study between machines")
    p.add_argument("--out", type=Path, default=None, help="output directory (default: out/tune-OBJECTIVE)")
    p.add_argument("--config", type=Path, default=None, help="base behaviour YAML (default: the shipped one)")
    p.add_argument("--moods", type=Path, default=None, help="base moods directory (default: the shipped one)")
    p.add_argument("--seed", type=seed_number, default=0, help="seed of the sampler")
    p.add_argument("--study", default=None, help="study name (default: OBJECTIVE-SPACE-ROBOT)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    space, space_path = load_space(args.space or args.objective)
    if space.objective != args.objective:
        from robot_idle.errors import ConfigError

        raise ConfigError(str(space_path), "objective", f"is {space.objective}, but --objective {args.objective}")
    options = TuneOptions(
        space=space,
        space_path=space_path,
        robot=args.robot,
        trials=args.trials,
        jobs=args.jobs,
        storage=args.storage,
        out=args.out or Path(f"out/tune-{args.objective}"),
        base=BaseFiles.shipped(args.config, args.moods),
        seed=args.seed,
        study_name=args.study,
    )
    try:
        summary = tune(options)
    except KeyboardInterrupt:
        print(f"interrupted; `robot-idle tune` with the same --out {options.out} resumes the study", file=sys.stderr)
        return 130
    before = "-" if summary.baseline_score is None else f"{summary.baseline_score:.4g}"
    print(
        f"study {summary.study}: {summary.trials} complete trials; base files {before}, best {summary.best_score:.4g}"
    )
    for name, value in summary.best_params.items():
        print(f"  {name} = {value:.6g}")
    for kind, path in summary.outputs.items():
        print(f"  {kind}: {path}")
    return 0
