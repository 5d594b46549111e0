"""The free-foot offset: settling shuffles only while a foot carries no weight."""

from __future__ import annotations

import numpy as np

from robot_idle.pipeline.gestures.gestures import Gestures
from robot_idle.pipeline.gestures.limits import GestureLimits
from robot_idle.pipeline.gestures.moods import load_mood_library

LIMITS = GestureLimits(head_max_speed_rad_s=4.0)


def _pattern(t_s: float) -> bool:
    """Free for 6 s, loaded for 4 s, alternating."""
    return (t_s % 10.0) < 6.0


def test_free_foot_offset_is_exactly_zero_whenever_the_foot_is_loaded() -> None:
    for mood in ("nervous", "bored", "alert"):
        gestures = Gestures(load_mood_library(), mood, 3, LIMITS)
        loaded_max, free_max = 0.0, 0.0
        for k in range(12_000):
            t = k * 0.01
            free = _pattern(t)
            foot = gestures.sample(t, free_foot=free).free_foot_pos_m
            if free:
                free_max = max(free_max, float(np.abs(foot).max()))
            else:
                loaded_max = max(loaded_max, float(np.abs(foot).max()))
        assert loaded_max == 0.0
        if load_mood_library().get(mood).shuffle.shuffles_per_min > 0:
            assert free_max > 0.002, mood  # shuffles happen when the foot is free
        else:
            assert free_max == 0.0, mood  # alert's feet stay put even when free


def test_shuffles_lift_a_little_and_come_back() -> None:
    mood = load_mood_library().get("nervous")
    gestures = Gestures(load_mood_library(), "nervous", 7, LIMITS)
    feet = np.array([gestures.sample(k * 0.01, free_foot=True).free_foot_pos_m for k in range(20_000)])
    assert feet[:, 2].min() >= 0.0  # up, never into the floor
    assert feet[:, 2].max() <= mood.shuffle.lift_m + 1e-12
    assert np.linalg.norm(feet[:, :2], axis=1).max() <= mood.shuffle.step_m + 1e-12
    at_rest = np.all(feet == 0.0, axis=1)
    # Between shuffles the foot is back on its target; it is busy about rate x duration of the time.
    busy = mood.shuffle.shuffles_per_min / 60.0 * mood.shuffle.duration_s
    assert 0.4 * busy < 1.0 - at_rest.mean() < 2.5 * busy


def test_first_shuffle_waits_for_the_foot_to_settle() -> None:
    settle_s = load_mood_library().get("nervous").shuffle.settle_s
    gestures = Gestures(load_mood_library(), "nervous", 1, LIMITS)
    for k in range(500):
        gestures.sample(k * 0.01, free_foot=False)
    for k in range(500, 500 + int(settle_s * 100)):
        assert np.all(gestures.sample(k * 0.01, free_foot=True).free_foot_pos_m == 0.0)
