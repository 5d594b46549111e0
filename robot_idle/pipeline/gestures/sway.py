"""Sway: coherent noise on every continuous channel (pelvis, trunk, hands, gaze drift).

Each channel is its section's amplitude times multi-octave gradient noise whose phase is
the integral of the section's frequency, so a frequency that blends to a new value
speeds the motion up or slows it down without a jump.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robot_idle.pipeline.gestures.blending import ParamBlend
from robot_idle.pipeline.gestures.mood_vector import LAYOUT
from robot_idle.pipeline.gestures.moods import MAX_OCTAVES
from robot_idle.pipeline.gestures.noise import OctaveNoise

# (section, amplitude slot) per channel, in output order.
_CHANNELS: tuple[tuple[str, str], ...] = (
    ("pelvis_sway", "amplitude_xyz_m[0]"),
    ("pelvis_sway", "amplitude_xyz_m[1]"),
    ("pelvis_sway", "amplitude_xyz_m[2]"),
    ("trunk_sway", "amplitude_rpy_rad[0]"),
    ("trunk_sway", "amplitude_rpy_rad[1]"),
    ("trunk_sway", "amplitude_rpy_rad[2]"),
    ("hand_sway", "amplitude_xyz_m[0]"),
    ("hand_sway", "amplitude_xyz_m[1]"),
    ("hand_sway", "amplitude_xyz_m[2]"),
    ("hand_sway", "amplitude_xyz_m[0]"),
    ("hand_sway", "amplitude_xyz_m[1]"),
    ("hand_sway", "amplitude_xyz_m[2]"),
    ("gaze_drift", "amplitude_rad"),
    ("gaze_drift", "amplitude_rad"),
)
_I_AMPLITUDE = LAYOUT.indices(*(f"{section}.{slot}" for section, slot in _CHANNELS))
_I_FREQUENCY = LAYOUT.indices(*(f"{section}.frequency_hz" for section, _ in _CHANNELS))
_I_OCTAVES = np.stack([LAYOUT.octave_indices(section) for section, _ in _CHANNELS])


@dataclass(frozen=True)
class SwaySample:
    """Noise offsets: pelvis xyz (m), trunk rpy (rad), hands xyz (m, anatomical), gaze drift yaw/pitch (rad)."""

    pelvis_m: np.ndarray
    trunk_rpy_rad: np.ndarray
    left_hand_m: np.ndarray
    right_hand_m: np.ndarray
    gaze_drift_rad: np.ndarray


class Sway:
    """All noise channels at once."""

    # Per channel: the mood slots of its frequency, of its octave weights (C, K) and of its amplitude.
    FREQUENCY_SLOTS, OCTAVE_SLOTS, AMPLITUDE_SLOTS = _I_FREQUENCY, _I_OCTAVES, _I_AMPLITUDE

    def __init__(self, seed: int) -> None:
        self._noise = OctaveNoise(seed, len(_CHANNELS), MAX_OCTAVES)

    @property
    def noise(self) -> OctaveNoise:
        return self._noise

    def sample(self, t_s: float, blend: ParamBlend, p: np.ndarray) -> SwaySample:
        values = self.sample_values(t_s, blend, p)
        return SwaySample(values[0:3], values[3:6], values[6:9], values[9:12], values[12:14])

    def sample_values(self, t_s: float, blend: ParamBlend, p: np.ndarray) -> np.ndarray:
        """The 14 channels in one array, in SwaySample's order (the mixer reads them as floats)."""
        return self._noise.sample_gathered(blend.integral(t_s), _I_FREQUENCY, p, _I_OCTAVES, _I_AMPLITUDE)
