"""Tick-to-tick chatter of the joint targets in quiet stance, measured on simulated runs.

A target that alternates from one tick to the next (a 50 Hz buzz at 100 Hz on a real servo) shows
as a large second difference of the targets sent, tick to tick; a smooth target, even a quick
gesture, has a small one. The measure is each joint's 99th percentile of |q[k+1] - 2 q[k] + q[k-1]|
over the run (after the start-up), and the worst joint's. One measurement for
``benchmarks/chatter.py`` (its table) and the tests (their floors).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robot_idle.app.alive_measure import TargetRecorder
from robot_idle.app.simulate import SimOptions, run_simulation

SETTLE_S = 2.0  # start-up and the gestures' fade-in, left out


@dataclass(frozen=True)
class Chatter:
    """The worst joint's p99 second difference of the sent targets, and which joint it is."""

    p99_rad: float
    joint: str
    per_joint_p99_rad: dict[str, float]
    fell: bool


def second_difference_p99_rad(q_rad: np.ndarray) -> np.ndarray:
    """Per joint (columns), the 99th percentile of |second difference| along the ticks (rows)."""
    q = np.asarray(q_rad, dtype=float)
    if len(q) < 3:
        return np.zeros(q.shape[1] if q.ndim == 2 else 0)
    return np.percentile(np.abs(np.diff(q, 2, axis=0)), 99, axis=0)


def measure_chatter(options: SimOptions) -> Chatter:
    """Run ``options`` and measure the sent targets' chatter after SETTLE_S."""
    recorder = TargetRecorder()
    outcome = run_simulation(options, extra_observers=(recorder,))
    dt_s = options.seconds / max(len(recorder.q_sent), 1)
    skip = int(round(SETTLE_S / dt_s)) if dt_s > 0 else 0
    p99 = second_difference_p99_rad(np.asarray(recorder.q_sent)[skip:])
    names = outcome.sim.robot.joint_names
    worst = int(np.argmax(p99))
    return Chatter(
        p99_rad=float(p99[worst]),
        joint=names[worst],
        per_joint_p99_rad={n: float(v) for n, v in zip(names, p99, strict=True)},
        fell=outcome.report.fell,
    )
