"""Aimed against landed from the true sole track (benchmarks/step_truth.py): the touchdown, the landed error along and
across the push, the time error and the lift, on a track whose answers are known."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from robot_idle.geometry.side import Side

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from step_truth import measure_steps, summary

WEIGHT_N = 25.0


def _track(lands: bool) -> tuple[np.ndarray, dict[Side, np.ndarray], dict[Side, np.ndarray]]:
    """The right sole leaves the ground at 0.32 s, rises 12 mm and, if it ``lands``, comes down at 0.61 s 0.1 m ahead
    and 0.01 m to the left; the left sole slides 20 mm forward meanwhile (a stance slip)."""
    t = np.round(np.arange(0.0, 1.0, 0.01), 6)
    right = np.zeros((len(t), 3))
    left = np.zeros((len(t), 3))
    force_r = np.full(len(t), 0.5 * WEIGHT_N)
    s = np.clip((t - 0.32) / 0.29, 0.0, 1.0)
    right[:, 0] = 0.1 * s
    right[:, 1] = 0.01 * s
    right[:, 2] = 0.012 * np.sin(np.pi * s)
    left[:, 0] = 0.02 * s
    force_r[(t >= 0.32) & (t < 0.61)] = 0.0
    if not lands:
        force_r[:] = 0.5 * WEIGHT_N
    return t, {Side.LEFT: left, Side.RIGHT: right}, {Side.LEFT: np.full(len(t), WEIGHT_N), Side.RIGHT: force_r}


RECORD: dict[str, object] = {
    "swing": "right",
    "step_in": False,
    "recovery": "step",
    "lift_s": 0.3,
    "touchdown_s": 0.55,
    "late_s": 0.05,  # planned at 0.5 s
    "start_m": [0.01, -0.05],
    "aimed_m": [0.1, -0.05],  # 90 mm ahead of the start
}


def test_a_landed_step_is_measured_from_the_true_sole_not_the_stance_or_the_plan_frame() -> None:
    t, pos, force = _track(lands=True)
    (step,) = measure_steps([RECORD], t, pos, force, WEIGHT_N, 0.0, 0.02, 0.03)
    assert not step.dragged
    assert step.along_mm == pytest.approx(10.0, abs=1e-6)  # 100 mm travelled, 90 aimed; the stance slide not counted
    assert step.across_mm == pytest.approx(10.0, abs=1e-6)
    assert step.late_s == pytest.approx(0.11, abs=1e-9)  # down at 0.61 s, planned at 0.5
    assert step.lift_mm == pytest.approx(12.0, abs=0.1)
    assert step.aimed_lift_mm == pytest.approx(20.0)
    # Pushed to the left (90 deg): along the push is the sideways error, across it the forward one, negated.
    (side,) = measure_steps([RECORD], t, pos, force, WEIGHT_N, 90.0, 0.02, 0.03)
    assert side.along_mm == pytest.approx(10.0, abs=1e-6)
    assert side.across_mm == pytest.approx(-10.0, abs=1e-6)
    # The counterweight's clearance only for the free foot lifted out first; in first, the step's.
    out_first = dict(RECORD, step_in=True, recovery="out_then_in")
    assert measure_steps([out_first], t, pos, force, WEIGHT_N, 0.0, 0.02, 0.03)[0].aimed_lift_mm == pytest.approx(30.0)
    in_first = dict(RECORD, step_in=True, recovery="in_then_out")
    assert measure_steps([in_first], t, pos, force, WEIGHT_N, 0.0, 0.02, 0.03)[0].aimed_lift_mm == pytest.approx(20.0)
    s = summary([step])
    assert s["truth_error_mm_max"] == pytest.approx(14.1, abs=0.05)
    assert s["lift_share_min"] == pytest.approx(0.6)
    assert s["dragged"] == 0


def test_a_sole_that_never_leaves_the_ground_has_the_controllers_touchdown_and_is_reported_dragged() -> None:
    t, pos, force = _track(lands=False)
    (step,) = measure_steps([RECORD], t, pos, force, WEIGHT_N, 0.0, 0.02, 0.03)
    assert step.dragged
    assert step.late_s == pytest.approx(0.05, abs=1e-9)
    assert summary([step])["dragged"] == 1
