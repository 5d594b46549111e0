"""Glances: speed-limited saccades, fixations of a fraction of a second to seconds, the trunk joining big ones."""

from __future__ import annotations

import numpy as np

from robot_idle.pipeline.gestures.blending import ParamBlend
from robot_idle.pipeline.gestures.gestures import Gestures
from robot_idle.pipeline.gestures.glances import SACCADE_SPEED_SHARE, Glances
from robot_idle.pipeline.gestures.limits import GestureLimits
from robot_idle.pipeline.gestures.mood_vector import LAYOUT
from robot_idle.pipeline.gestures.moods import load_mood_library

DT_S = 0.005


def _glance_track(mood: str, head_speed_rad_s: float, duration_s: float, seed: int = 0) -> np.ndarray:
    params = LAYOUT.vector(load_mood_library().get(mood))
    blend = ParamBlend(params, 0.0)
    glances = Glances(np.random.default_rng(seed), head_speed_rad_s)
    glances.start(0.0, blend)
    rows = []
    for k in range(int(duration_s / DT_S)):
        g = glances.sample(k * DT_S, blend)
        rows.append((g.gaze_yaw_rad, g.gaze_pitch_rad, g.trunk_yaw_rad))
    return np.array(rows)


def _fixations_s(track: np.ndarray) -> np.ndarray:
    moving = np.linalg.norm(np.diff(track[:, :2], axis=0), axis=1) > 1e-9
    # Lengths of still runs between moves.
    edges = np.flatnonzero(np.diff(moving.astype(int)))
    runs = np.diff(edges)
    starts_still = ~moving[edges[:-1] + 1]
    return runs[starts_still] * DT_S


def test_saccades_respect_the_head_speed_limit() -> None:
    for mood, limit in (("alert", 3.0), ("nervous", 2.0), ("curious", 6.0)):
        track = _glance_track(mood, limit, 120.0)
        speed = np.linalg.norm(np.diff(track[:, :2], axis=0), axis=1) / DT_S
        mood_speed = load_mood_library().get(mood).gaze.saccade_speed_rad_s
        assert speed.max() <= min(mood_speed, SACCADE_SPEED_SHARE * limit) * 1.001
        assert speed.max() > 0.5 * min(mood_speed, SACCADE_SPEED_SHARE * limit)  # they are quick, too


def test_fixations_last_from_a_fraction_of_a_second_to_seconds() -> None:
    for mood in ("calm", "nervous"):
        fixation_min_s = load_mood_library().get(mood).gaze.fixation_min_s
        fixations = _fixations_s(_glance_track(mood, 4.0, 300.0, seed=3))
        assert len(fixations) > 20
        assert fixations.min() >= fixation_min_s - 2 * DT_S
        assert fixations.min() >= 0.2 - 2 * DT_S
    calm = _fixations_s(_glance_track("calm", 4.0, 300.0, seed=3))
    assert calm.max() > 3.0 and np.median(calm) > 2.0
    nervous = _fixations_s(_glance_track("nervous", 4.0, 300.0, seed=3))
    assert np.median(nervous) < 1.5


def test_the_trunk_joins_only_big_glances_and_the_head_turns_back() -> None:
    gaze = load_mood_library().get("curious").gaze
    track = _glance_track("curious", 4.0, 300.0, seed=5)
    settled = np.linalg.norm(np.diff(track, axis=0), axis=1) < 1e-12  # gaze and trunk both at rest
    yaw, trunk = track[1:][settled, 0], track[1:][settled, 2]
    small = np.abs(yaw) < gaze.trunk_join_above_rad - 0.1
    big = np.abs(yaw) > gaze.trunk_join_above_rad + 0.1
    assert small.sum() > 100 and big.sum() > 100
    assert np.abs(trunk[small]).max() < 0.01
    expected = gaze.trunk_join_fraction * np.sign(yaw[big]) * (np.abs(yaw[big]) - gaze.trunk_join_above_rad)
    np.testing.assert_allclose(trunk[big], expected, atol=0.01)
    assert np.all(np.sign(trunk[big]) == np.sign(yaw[big]))


def test_mixed_head_yaw_is_gaze_minus_trunk_and_within_speed() -> None:
    limits = GestureLimits(head_max_speed_rad_s=3.0)
    gestures = Gestures(load_mood_library(), "curious", 5, limits)
    x = np.array([gestures.sample(k * 0.01, False).to_vector() for k in range(12_000)])
    head_speed = np.abs(np.diff(x[:, :2], axis=0)).max(0) / 0.01
    assert np.all(head_speed <= 3.0 * (1 + 1e-9))
    # Looking far to a side, the trunk has turned part of the way: the head alone turns less than the gaze.
    gaze_yaw = x[:, 0] + x[:, 7]
    far = np.abs(gaze_yaw) > 0.45
    assert far.sum() > 200
    assert np.mean(np.abs(x[far, 0])) < np.mean(np.abs(gaze_yaw[far])) - 0.03
