"""The compiled tick gives what the reference gives, to the bit, whatever happens around it.

Two Gestures with the same seed, one sampled through ``sample`` (the compiled tick where nothing starts,
the reference where something does), the other through ``sample_reference`` only, on random schedules:
uneven and repeated sample times, the foot freed and loaded, mood changes with their blend times, live
edits of the moods (amplitudes, frequencies, octaves, posture) and limits tight enough that the reach,
the saturation and the speed cap all engage. Every offset, the pelvis offset, the shuffle status and the
blended mood must be the same bytes (numpy's element-wise arithmetic, Python's and numba's are all
rounded per IEEE operation, and the profiles use no powers, so this holds on any hardware).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from robot_idle.pipeline.gestures.gestures import Gestures
from robot_idle.pipeline.gestures.limits import GestureLimits
from robot_idle.pipeline.gestures.moods import GestureSettings, Mood, MoodLibrary, load_mood_library

LIBRARY = load_mood_library()


def _edited(library: MoodLibrary, rng: np.random.Generator) -> MoodLibrary:
    """The library with one mood's sway, breathing and posture changed (a live edit), maybe a new mood.

    Built through validation, so a key the moods no longer have fails here instead of editing nothing."""
    name = str(rng.choice(library.names))
    data = library.get(name).model_dump()
    data["trunk_sway"] |= {"frequency_hz": float(rng.uniform(0.1, 2.0)), "octaves": int(rng.integers(1, 6))}
    data["hand_sway"] |= {"amplitude_xyz_m": tuple(float(x) for x in rng.uniform(0.0, 0.04, 3))}
    data["posture"] |= {"hands_xyz_m": tuple(float(x) for x in rng.uniform(-0.03, 0.03, 3))}
    data["breathing"] |= {"rate_per_min": float(rng.uniform(10.0, 60.0))}
    mood = Mood.model_validate(data)
    settings = library.settings
    if rng.random() < 0.5:
        settings = GestureSettings.model_validate(
            {
                **settings.model_dump(),
                "mood": str(rng.choice(library.names)),
                "blend_s": float(rng.uniform(1.0, 4.0)),
            }
        )
    return MoodLibrary({**library.moods, name: mood}, settings)


def _limits(rng: np.random.Generator) -> GestureLimits:
    """Limits of a robot 0.25-0.6 m tall, some tight enough that every stage of the shaping acts."""
    height = float(rng.uniform(0.25, 0.6))
    arm = (float(rng.uniform(-0.02, 0.02)), float(rng.uniform(0.01, 0.04)), float(rng.uniform(-0.15, -0.06)))
    limits = GestureLimits.for_robot_height(height, float(rng.uniform(1.0, 6.0)), arm, (arm[0], -arm[1], arm[2]))
    if rng.random() < 0.5:
        limits = dataclasses.replace(
            limits,
            pelvis_offset_max_m=float(rng.uniform(0.002, 0.02)),
            hand_offset_max_m=float(rng.uniform(0.005, 0.05)),
            head_yaw_max_rad=float(rng.uniform(0.1, 0.8)),
            hand_max_speed_m_s=float(rng.uniform(0.01, 0.25)),
            pelvis_max_angular_speed_rad_s=float(rng.uniform(0.02, 0.6)),
        )
    return limits


def _same(a: Gestures, b: Gestures, t: float) -> None:
    assert a.pelvis_offset_m().tobytes() == b.pelvis_offset_m().tobytes(), t
    assert a.mood_parameters().tobytes() == b.mood_parameters().tobytes(), t
    sa, sb = a.shuffle_status(), b.shuffle_status()
    assert (sa.due, sa.start_s, sa.duration_s) == (sb.due, sb.start_s, sb.duration_s), t
    assert sa.excursion_m.tobytes() == sb.excursion_m.tobytes(), t


@pytest.mark.parametrize("seed", range(6))
def test_the_compiled_tick_equals_the_reference_on_random_schedules(seed: int) -> None:
    rng = np.random.default_rng(seed)
    limits = _limits(rng)
    mood = str(rng.choice(LIBRARY.names))
    compiled, reference = Gestures(LIBRARY, mood, seed, limits), Gestures(LIBRARY, mood, seed, limits)
    t, free, library = float(rng.uniform(0.0, 100.0)), False, LIBRARY
    ticks = 4000
    for k in range(ticks):
        if rng.random() < 0.004:
            free = not free
        if rng.random() < 0.002:
            name, blend = str(rng.choice(library.names)), float(rng.uniform(0.25, 5.0))
            compiled.set_mood(name, blend)
            reference.set_mood(name, blend)
        if rng.random() < 0.001:
            library = _edited(library, rng)
            compiled.reload(library)
            reference.reload(library)
        a, b = compiled.sample(t, free), reference.sample_reference(t, free)
        assert a.to_vector().tobytes() == b.to_vector().tobytes(), (k, t, a.to_vector() - b.to_vector())
        if k % 97 == 0:
            _same(compiled, reference, t)
        # Mostly the loop's 10 ms, sometimes a late tick, a short one or the same time again.
        t += float(rng.choice([0.01, 0.0, 0.001, 0.037, 0.2], p=[0.9, 0.02, 0.03, 0.04, 0.01]))
    _same(compiled, reference, t)
    # Most ticks took the compiled path (it is not the reference every time).
    assert compiled.compiled_ticks > 0.9 * ticks


def test_the_compiled_tick_leaves_the_reference_where_it_would_be() -> None:
    """Alternating the two paths on one object changes nothing: each leaves the state the other reads."""
    limits = GestureLimits.for_robot_height(0.4, 3.0)
    alternating, reference = Gestures(LIBRARY, "nervous", 11, limits), Gestures(LIBRARY, "nervous", 11, limits)
    rng = np.random.default_rng(11)
    free = False
    for k in range(3000):
        t = 0.01 * k
        if k % 250 == 0:
            free = not free
        a = (alternating.sample if rng.random() < 0.7 else alternating.sample_reference)(t, free)
        b = reference.sample_reference(t, free)
        assert a.to_vector().tobytes() == b.to_vector().tobytes(), k
    _same(alternating, reference, 30.0)
