"""Mood changes blend: no step at a switch, and the new mood is reached."""

from __future__ import annotations

import numpy as np
import pytest
from test_gestures_coherence import ACCELERATION_BOUND, LOOSE, SPEED_BOUND

from robot_idle.errors import ConfigError
from robot_idle.pipeline.gestures.gestures import Gestures
from robot_idle.pipeline.gestures.mood_vector import LAYOUT
from robot_idle.pipeline.gestures.moods import load_mood_library
from robot_idle.pipeline.gestures.offsets import CHANNEL_NAMES

RATE_HZ = 100.0
DT_S = 1.0 / RATE_HZ
SWITCH_S = 12.0
# The most different pairs, both ways: slumped/slow against upright/fast, still against fidgety.
PAIRS = [
    ("tired", "alert"),
    ("alert", "tired"),
    ("nervous", "calm"),
    ("calm", "nervous"),
    ("bored", "curious"),
    ("curious", "tired"),
    ("tired", "nervous"),
]


def _run_with_switch(first: str, second: str, seed: int, blend_s: float | None = None) -> tuple[np.ndarray, Gestures]:
    gestures = Gestures(load_mood_library(), first, seed, LOOSE)
    rows = []
    for k in range(int((SWITCH_S + 12.0) * RATE_HZ)):
        t = k / RATE_HZ
        if k == int(SWITCH_S * RATE_HZ):
            gestures.set_mood(second, blend_s)
        rows.append(gestures.sample(t, free_foot=False).to_vector())
    return np.array(rows), gestures


@pytest.mark.parametrize(("first", "second"), PAIRS)
def test_no_step_at_a_switch(first: str, second: str) -> None:
    x, _ = _run_with_switch(first, second, seed=21)
    switch = int(SWITCH_S * RATE_HZ)
    steps = np.abs(np.diff(x, axis=0))
    before, around = steps[switch - 800 : switch - 1], steps[switch - 1 : switch + 1]
    # At the switch tick itself nothing moves more than it did in the seconds before.
    assert np.all(around.max(0) <= before.max(0) * 1.05 + 1e-12)
    # Through the whole blend, every channel keeps to the steady-state per-tick bound...
    during = steps[switch - 1 :]
    for i, name in enumerate(CHANNEL_NAMES):
        assert during[:, i].max() <= SPEED_BOUND[i] * DT_S, f"{first}->{second} {name}"
    # ...and to the acceleration bound (a blend that jumped in a few ticks would not).
    acceleration = np.abs(np.diff(x[switch - 2 :], 2, axis=0)).max(0) / DT_S**2
    assert np.all(acceleration <= ACCELERATION_BOUND)


def test_the_blend_reaches_the_new_mood() -> None:
    _, gestures = _run_with_switch("tired", "alert", seed=2)
    np.testing.assert_allclose(gestures.mood_parameters(), LAYOUT.vector(load_mood_library().get("alert")))


def test_a_blend_takes_time() -> None:
    # Ten ticks after the switch the posture has barely started to move; it gets there later.
    x, _ = _run_with_switch("tired", "alert", seed=2, blend_s=2.0)
    switch = int(SWITCH_S * RATE_HZ)
    pitch = CHANNEL_NAMES.index("pelvis_pitch_rad")
    tired_pitch = np.mean(x[switch - 300 : switch, pitch])
    alert_pitch = np.mean(x[-300:, pitch])
    assert alert_pitch < tired_pitch - 0.04  # alert stands up straight (a 0.07 rad posture change)
    assert abs(x[switch + 10, pitch] - tired_pitch) < 0.5 * abs(alert_pitch - tired_pitch)


def test_blend_time_must_be_a_blend() -> None:
    gestures = Gestures(load_mood_library(), "calm", 0, LOOSE)
    with pytest.raises(ConfigError, match="blend_s"):
        gestures.set_mood("tired", blend_s=0.0)
    assert gestures.mood == "calm"


def test_mood_set_before_the_first_sample_is_the_starting_mood() -> None:
    a = Gestures(load_mood_library(), "calm", 4, LOOSE)
    a.set_mood("nervous")
    b = Gestures(load_mood_library(), "nervous", 4, LOOSE)
    for k in range(300):
        np.testing.assert_array_equal(a.sample(k * DT_S, False).to_vector(), b.sample(k * DT_S, False).to_vector())
