"""Same seed, same motion; another seed, another motion; the tick rate does not matter."""

from __future__ import annotations

import numpy as np
import pytest

from robot_idle.errors import TargetError
from robot_idle.pipeline.gestures.gestures import Gestures
from robot_idle.pipeline.gestures.limits import GestureLimits
from robot_idle.pipeline.gestures.moods import load_mood_library

LIMITS = GestureLimits(head_max_speed_rad_s=4.0)


def _record(
    seed: int,
    rate_hz: float,
    duration_s: float,
    switch: tuple[float, str] | None = None,
    mood: str = "curious",
    limits: GestureLimits = LIMITS,
) -> np.ndarray:
    gestures = Gestures(load_mood_library(), mood, seed, limits)
    rows = []
    for k in range(int(duration_s * rate_hz)):
        t = k / rate_hz
        if switch is not None and t == switch[0]:
            gestures.set_mood(switch[1])
        rows.append(gestures.sample(t, free_foot=False).to_vector())
    return np.array(rows)


def test_same_seed_same_motion() -> None:
    a = _record(42, 50.0, 40.0, switch=(20.0, "nervous"))
    b = _record(42, 50.0, 40.0, switch=(20.0, "nervous"))
    np.testing.assert_array_equal(a, b)


def test_other_seed_other_motion() -> None:
    a = _record(1, 50.0, 60.0)[:, :14]
    b = _record(2, 50.0, 60.0)[:, :14]
    assert not np.allclose(a, b)
    # Not merely shifted: the channels of two seeds are uncorrelated (after the common fade-in).
    a, b = a[250:] - a[250:].mean(0), b[250:] - b[250:].mean(0)
    corr = (a * b).sum(0) / np.sqrt((a * a).sum(0) * (b * b).sum(0))
    assert np.median(np.abs(corr)) < 0.3


def test_mood_history_is_part_of_the_motion() -> None:
    a = _record(5, 50.0, 30.0)
    b = _record(5, 50.0, 30.0, switch=(10.0, "tired"))
    np.testing.assert_array_equal(a[:500], b[:500])
    assert not np.allclose(a[600:], b[600:])


def test_motion_does_not_depend_on_the_tick_rate() -> None:
    loose = GestureLimits(
        head_max_speed_rad_s=4.0,
        pelvis_max_speed_m_s=10,
        pelvis_max_angular_speed_rad_s=100,
        hand_max_speed_m_s=10,
        free_foot_max_speed_m_s=10,
    )
    # The head cap still applies; with the glances planned below it, it never engages.
    fast = _record(9, 100.0, 40.0, switch=(20.0, "bored"), limits=loose)
    slow = _record(9, 50.0, 40.0, switch=(20.0, "bored"), limits=loose)
    np.testing.assert_allclose(fast[::2], slow, atol=1e-9)


def test_time_must_not_go_back() -> None:
    gestures = Gestures(load_mood_library(), "calm", 0, LIMITS)
    gestures.sample(1.0, False)
    with pytest.raises(TargetError, match="must not go back"):
        gestures.sample(0.5, False)
    with pytest.raises(TargetError, match="finite"):
        gestures.sample(float("nan"), False)
