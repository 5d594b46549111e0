"""Mood files: the shipped six load and are safe; bad files give one-line errors."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from test_gestures_coherence import LOOSE

from robot_idle.errors import ConfigError
from robot_idle.pipeline.gestures.gestures import Gestures
from robot_idle.pipeline.gestures.limits import GestureLimits
from robot_idle.pipeline.gestures.mood_vector import LAYOUT
from robot_idle.pipeline.gestures.moods import (
    Mood,
    default_moods_dir,
    default_settings_file,
    load_mood_library,
)

SHIPPED = ("alert", "bored", "calm", "curious", "nervous", "tired")


def _copy_configs(tmp_path: Path) -> tuple[Path, Path]:
    moods = tmp_path / "moods"
    shutil.copytree(default_moods_dir(), moods)
    settings = tmp_path / "gestures.yaml"
    shutil.copy(default_settings_file(), settings)
    return moods, settings


def test_shipped_moods_load() -> None:
    library = load_mood_library()
    assert set(SHIPPED) <= set(library.names)
    assert library.settings.mood in library.names
    assert library.settings.blend_s >= 1.0


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_mood_amplitudes_are_safe_for_a_40_cm_robot(name: str) -> None:
    mood = load_mood_library().get(name)
    assert max(mood.pelvis_sway.amplitude_xyz_m) <= 0.005  # a few mm of sway
    assert mood.weight_shift.range_m <= 0.015  # weight shifts up to ~1.5 cm
    pelvis_y = mood.weight_shift.range_m + mood.pelvis_sway.amplitude_xyz_m[1] + abs(mood.posture.pelvis_xyz_m[1])
    assert pelvis_y <= 0.018
    hands = np.add(np.add(mood.arm_poses.range_xyz_m, mood.hand_sway.amplitude_xyz_m), np.abs(mood.posture.hands_xyz_m))
    assert hands.max() <= 0.05  # hands a few cm
    gaze_yaw = mood.gaze.range_yaw_rad + mood.gaze_drift.amplitude_rad
    gaze_pitch = mood.gaze.range_pitch_rad + mood.gaze_drift.amplitude_rad + abs(mood.posture.head_pitch_rad)
    assert gaze_yaw <= 0.62 and gaze_pitch <= 0.62  # gaze up to ~0.6 rad
    assert 4.0 <= mood.breathing.rate_per_min <= 45.0


# Motion features of a mood: for each body part, log of its spread (RMS deviation over time)
# and of its mean speed, from the gestures' own output over MOTION_S seconds at MOTION_HZ.
MOTION_HZ = 50.0
MOTION_S = 40.0
SETTLE_S = 5.0  # the start-up fade-in is left out
PARTS = {"head": slice(0, 2), "pelvis": slice(2, 5), "trunk": slice(5, 8), "hands": slice(8, 14)}


def _motion_features(mood: str, seed: int) -> np.ndarray:
    # Loose speed caps, so the features are the mood's own motion, not the caps.
    gestures = Gestures(load_mood_library(), mood, seed, LOOSE)
    x = np.array(
        [gestures.sample(k / MOTION_HZ, free_foot=False).to_vector() for k in range(int(MOTION_S * MOTION_HZ))]
    )
    x = x[int(SETTLE_S * MOTION_HZ) :]
    v = np.diff(x, axis=0) * MOTION_HZ
    features = []
    for part in PARTS.values():
        features.append(np.log(np.sqrt(np.sum(x[:, part].var(axis=0)))))
        features.append(np.log(np.mean(np.linalg.norm(v[:, part], axis=1))))
    return np.array(features)


def _separation(a: np.ndarray, b: np.ndarray) -> float:
    """Largest over features of |mean difference| / (seed range of a + seed range of b); rows are seeds."""
    difference = np.abs(a.mean(axis=0) - b.mean(axis=0))
    seed_variation = np.ptp(a, axis=0) + np.ptp(b, axis=0)
    return float(np.max(difference / seed_variation))


@pytest.fixture(scope="module")
def motion_by_mood() -> dict[str, np.ndarray]:
    return {name: np.array([_motion_features(name, seed) for seed in range(3)]) for name in SHIPPED}


def test_the_measure_does_not_separate_a_mood_from_itself(motion_by_mood: dict[str, np.ndarray]) -> None:
    # Other seeds of the same mood: the difference stays within the seeds' own variation (0.5-0.7 measured).
    for name in ("calm", "nervous"):
        again = np.array([_motion_features(name, seed) for seed in range(3, 6)])
        assert _separation(motion_by_mood[name], again) < 1.0, name


def test_moods_differ_from_each_other_in_motion(motion_by_mood: dict[str, np.ndarray]) -> None:
    # Every pair of moods differs in some part's spread or speed by more than the seeds vary
    # within either mood (2.3-15x measured): each mood looks like itself, whatever the seed.
    for a in SHIPPED:
        for b in SHIPPED:
            if a < b:
                assert _separation(motion_by_mood[a], motion_by_mood[b]) > 1.0, (a, b)


def test_unknown_key_names_the_file_and_key(tmp_path: Path) -> None:
    moods, settings = _copy_configs(tmp_path)
    path = moods / "calm.yaml"
    path.write_text(path.read_text().replace("glances_per_min:", "glance_per_min:"))
    with pytest.raises(ConfigError) as error:
        load_mood_library(moods, settings)
    message = str(error.value)
    assert "\n" not in message
    assert str(path) in message and "gaze.glance_per_min" in message and "unknown key" in message


def test_out_of_range_value_names_the_key_and_the_bound(tmp_path: Path) -> None:
    moods, settings = _copy_configs(tmp_path)
    (moods / "jumpy.yaml").write_text("breathing:\n  rate_per_min: -3\n")
    with pytest.raises(ConfigError) as error:
        load_mood_library(moods, settings)
    assert error.value.key == "breathing.rate_per_min"
    assert "jumpy.yaml" in error.value.file
    assert "greater than or equal to 4" in str(error.value)


def test_a_partial_mood_file_takes_defaults(tmp_path: Path) -> None:
    moods, settings = _copy_configs(tmp_path)
    (moods / "sleepy.yaml").write_text("breathing:\n  rate_per_min: 16\nposture:\n  head_pitch_rad: 0.3\n")
    mood = load_mood_library(moods, settings).get("sleepy")
    assert mood.breathing.rate_per_min == 16.0 and mood.posture.head_pitch_rad == 0.3
    assert mood.gaze == Mood().gaze


def test_unknown_mood_lists_the_valid_ones(tmp_path: Path) -> None:
    library = load_mood_library()
    limits = GestureLimits(head_max_speed_rad_s=4.0)
    with pytest.raises(ConfigError) as error:
        Gestures(library, "grumpy", 0, limits)
    assert "grumpy" in str(error.value) and "calm" in str(error.value) and "nervous" in str(error.value)
    gestures = Gestures(library, "calm", 0, limits)
    with pytest.raises(ConfigError, match="valid moods: alert, bored, calm"):
        gestures.set_mood("Calm")
    assert gestures.mood == "calm"


def test_settings_naming_a_missing_mood_is_an_error(tmp_path: Path) -> None:
    moods, settings = _copy_configs(tmp_path)
    settings.write_text("mood: sulky\nblend_s: 2.0\n")
    with pytest.raises(ConfigError) as error:
        load_mood_library(moods, settings)
    assert error.value.file == str(settings) and error.value.key == "mood"


def test_blend_shorter_than_a_second_is_rejected_in_settings(tmp_path: Path) -> None:
    moods, settings = _copy_configs(tmp_path)
    settings.write_text("mood: calm\nblend_s: 0.2\n")
    with pytest.raises(ConfigError) as error:
        load_mood_library(moods, settings)
    assert error.value.key == "blend_s"


def test_empty_moods_directory_is_an_error(tmp_path: Path) -> None:
    _, settings = _copy_configs(tmp_path)
    (tmp_path / "none").mkdir()
    with pytest.raises(ConfigError, match="no mood files"):
        load_mood_library(tmp_path / "none", settings)


def test_layout_has_a_slot_for_every_number() -> None:
    mood = load_mood_library().get("nervous")
    vector = LAYOUT.vector(mood)
    assert vector.size == LAYOUT.size
    assert vector[LAYOUT.index("gaze.glances_per_min")] == mood.gaze.glances_per_min
    assert vector[LAYOUT.index("hand_sway.amplitude_xyz_m[2]")] == mood.hand_sway.amplitude_xyz_m[2]
    weights = vector[LAYOUT.octave_indices("pelvis_sway")]
    np.testing.assert_allclose(
        weights[: mood.pelvis_sway.octaves], mood.pelvis_sway.persistence ** np.arange(mood.pelvis_sway.octaves)
    )
    assert np.all(weights[mood.pelvis_sway.octaves :] == 0.0)
