"""The alive measure (benchmarks/alive.py's table and the tune objective's score): the shipped moods are told
apart across seeds on a short run, and the same measure does fail on moods that cannot be told apart."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from robot_idle.app.alive_measure import MoodRun, measure, nearest_centroid, run_mood, told_apart_across_seeds
from robot_idle.pipeline.gestures.moods import load_mood_library

SECONDS = 40.0  # four 10 s windows per mood and seed: 8 test windows per mood, both ways round
# Three windows (of 48) under what this short run measures with the shipped moods: told apart 88 %, 85 % on
# motion alone (42 and 41 of 48). The moods as they were before they were tuned for it (commit 9dbc082)
# measure 75 % and 69 % (36 and 33 of 48) on the same run, under both floors.
FLOOR_TOLD_APART = 0.8
FLOOR_MOTION = 0.78


@pytest.fixture(scope="module")
def shipped_runs() -> list[MoodRun]:
    return [run_mood(m, SECONDS, seed) for seed in (0, 1) for m in load_mood_library().names]


def test_nearest_centroid_tells_clusters_apart_and_not_one_distribution_under_two_names() -> None:
    rng = np.random.default_rng(3)
    apart = {m: rng.normal(3.0 * k, 1.0, (40, 6)) for k, m in enumerate(("a", "b", "c"))}
    held = {m: rng.normal(3.0 * k, 1.0, (40, 6)) for k, m in enumerate(("a", "b", "c"))}
    assert nearest_centroid(apart, held).worst > 0.9
    same = {m: rng.normal(0.0, 1.0, (200, 6)) for m in ("a", "b", "c")}
    again = {m: rng.normal(0.0, 1.0, (200, 6)) for m in ("a", "b", "c")}
    assert nearest_centroid(same, again).mean < 0.45  # chance is 1/3


def test_the_shipped_moods_are_told_apart_across_seeds(shipped_runs: list[MoodRun]) -> None:
    result = measure(shipped_runs)
    shares = {m.mood: (m.told_apart, m.told_apart_motion) for m in result.moods}
    assert result.told_apart.mean >= FLOOR_TOLD_APART, shares
    assert result.told_apart_motion.mean >= FLOOR_MOTION, shares
    assert not result.fell and result.limit_violations == 0
    assert result.worst_step_over_limit < 1.0
    assert result.worst_slip_mm < 3.0


def test_the_floor_fails_on_moods_that_cannot_be_told_apart(shipped_runs: list[MoodRun]) -> None:
    # Each mood's runs twice, under two names: every window is as near one twin's centroid as the other's,
    # so at most half of them can be told apart.
    twins = shipped_runs + [dataclasses.replace(r, mood=f"{r.mood}_twin") for r in shipped_runs]
    told = told_apart_across_seeds(twins, with_means=True)
    assert told.mean <= 0.5
    assert told.mean < FLOOR_TOLD_APART
    for mood in load_mood_library().names:
        assert told.share[mood] + told.share[f"{mood}_twin"] <= 1.0
