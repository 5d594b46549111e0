"""Coherence: every channel of every mood moves with bounded speed and acceleration."""

from __future__ import annotations

import numpy as np
import pytest

from robot_idle.pipeline.gestures.gestures import Gestures
from robot_idle.pipeline.gestures.limits import GestureLimits
from robot_idle.pipeline.gestures.moods import load_mood_library
from robot_idle.pipeline.gestures.offsets import CHANNEL_NAMES

MOODS = ("alert", "bored", "calm", "curious", "nervous", "tired")
HEAD_SPEED_RAD_S = 4.0
# Speed caps far above the motion, so what is measured is the gestures' own smoothness.
LOOSE = GestureLimits(
    head_max_speed_rad_s=HEAD_SPEED_RAD_S,
    pelvis_max_speed_m_s=10.0,
    pelvis_max_angular_speed_rad_s=100.0,
    hand_max_speed_m_s=10.0,
    free_foot_max_speed_m_s=10.0,
)


def _group_bounds(values_by_group: dict[str, float]) -> np.ndarray:
    group = {
        "head": slice(0, 2),
        "pelvis": slice(2, 5),
        "trunk": slice(5, 8),
        "hands": slice(8, 14),
        "foot": slice(14, 17),
    }
    bounds = np.zeros(len(CHANNEL_NAMES))
    for name, value in values_by_group.items():
        bounds[group[name]] = value
    return bounds


# The steady-state bounds of quiet-stance gestures on a 40 cm robot: glances as fast as the
# head servos allow, everything else slow (a weight shift of 2.6 cm takes well over a second).
SPEED_BOUND = _group_bounds({"head": HEAD_SPEED_RAD_S, "pelvis": 0.05, "trunk": 0.5, "hands": 0.12, "foot": 0.1})
ACCELERATION_BOUND = _group_bounds({"head": 200.0, "pelvis": 0.5, "trunk": 6.0, "hands": 1.5, "foot": 2.0})


def record(
    mood: str, seed: int, rate_hz: float, duration_s: float, limits: GestureLimits = LOOSE, free_foot: bool = False
) -> np.ndarray:
    gestures = Gestures(load_mood_library(), mood, seed, limits)
    return np.array([gestures.sample(k / rate_hz, free_foot).to_vector() for k in range(int(duration_s * rate_hz))])


def derivatives(x: np.ndarray, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    velocity = np.diff(x, axis=0) / dt_s
    return velocity, np.diff(velocity, axis=0) / dt_s


@pytest.mark.parametrize("mood", MOODS)
def test_every_channel_has_bounded_speed_and_acceleration(mood: str) -> None:
    x = record(mood, seed=3, rate_hz=100.0, duration_s=60.0)
    velocity, acceleration = derivatives(x, 0.01)
    speed, accel = np.abs(velocity).max(0), np.abs(acceleration).max(0)
    for i, name in enumerate(CHANNEL_NAMES):
        assert speed[i] <= SPEED_BOUND[i], f"{mood} {name}: speed {speed[i]:.4g} > {SPEED_BOUND[i]}"
        assert accel[i] <= ACCELERATION_BOUND[i], (
            f"{mood} {name}: acceleration {accel[i]:.4g} > {ACCELERATION_BOUND[i]}"
        )


def test_acceleration_converges_as_the_tick_shrinks() -> None:
    # A kink (a velocity step) would show as a largest acceleration growing like 1/dt.
    coarse = derivatives(record("nervous", seed=4, rate_hz=100.0, duration_s=30.0), 0.01)[1]
    fine = derivatives(record("nervous", seed=4, rate_hz=400.0, duration_s=30.0), 0.0025)[1]
    moving = np.abs(coarse).max(0) > 0
    ratio = np.abs(fine).max(0)[moving] / np.abs(coarse).max(0)[moving]
    assert ratio.max() < 1.5, dict(zip(np.array(CHANNEL_NAMES)[moving], ratio.round(2)))


@pytest.mark.parametrize("mood", ("nervous", "bored"))
def test_offsets_stay_inside_the_robots_limits(mood: str) -> None:
    limits = GestureLimits.for_robot_height(0.4, head_max_speed_rad_s=3.0)
    x = record(mood, seed=8, rate_hz=100.0, duration_s=60.0, limits=limits, free_foot=True)
    assert np.all(np.abs(x) < limits.bounds())
    speed = np.abs(np.diff(x, axis=0)).max(0) / 0.01
    assert np.all(speed <= limits.speeds() * (1 + 1e-9))


def test_gestures_fade_in_from_nothing() -> None:
    gestures = Gestures(load_mood_library(), "tired", 0, LOOSE)
    first = gestures.sample(10.0, free_foot=False).to_vector()
    np.testing.assert_array_equal(first, np.zeros(len(CHANNEL_NAMES)))
    fade_in_s = load_mood_library().settings.fade_in_s
    later = np.array(
        [gestures.sample(10.0 + k * 0.01, False).to_vector() for k in range(1, int(fade_in_s * 100) + 200)]
    )
    assert np.abs(later[-1]).max() > 0.05  # tired's head is down by then
    steps = np.abs(np.diff(later, axis=0)).max(0) / 0.01
    assert np.all(steps <= SPEED_BOUND)
