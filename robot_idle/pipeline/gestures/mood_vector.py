"""A mood as a flat vector of numbers, so moods blend by plain interpolation.

Every number in a Mood gets a slot named by its dotted path ("gaze.glances_per_min",
"pelvis_sway.amplitude_xyz_m[1]"). Each noise section also gets derived slots
"<section>.octave_weight[k]" (persistence**k for the octaves in use): interpolating
those, rather than the integer octave count, fades octaves in and out smoothly.

Slots that scale a body part's offsets directly (its posture, ranges, amplitudes,
breathing gains) belong to that part ("head", "trunk", "pelvis", "hands"): a blend
moves them no faster than the part's blend speed, so a big posture change takes as
long as it needs instead of jolting.
"""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel

from robot_idle.pipeline.gestures.moods import MAX_OCTAVES, Mood
from robot_idle.pipeline.gestures.noise import octave_weights


def _numeric_paths(model: type[BaseModel], prefix: str) -> list[str]:
    paths: list[str] = []
    for name, field in model.model_fields.items():
        path = f"{prefix}{name}"
        default = field.get_default(call_default_factory=True)
        if isinstance(default, BaseModel):
            paths += _numeric_paths(type(default), path + ".")
        elif isinstance(default, tuple):
            paths += [f"{path}[{i}]" for i in range(len(default))]
        elif isinstance(default, (int, float)) and not isinstance(default, bool):
            paths.append(path)
    return paths


def _noise_sections(model: type[BaseModel]) -> list[str]:
    sections = []
    for name, field in model.model_fields.items():
        default = field.get_default(call_default_factory=True)
        if isinstance(default, BaseModel) and {"octaves", "persistence"} <= set(type(default).model_fields):
            sections.append(name)
    return sections


# Slot-name prefixes of each body part's directly scaling slots.
_PART_PREFIXES: dict[str, tuple[str, ...]] = {
    "head": ("gaze.range_", "gaze_drift.amplitude_rad", "posture.head_pitch_rad"),
    "trunk": (
        "breathing.trunk_pitch_rad",
        "trunk_sway.amplitude_rpy_rad",
        "weight_shift.hip_roll_rad",
        "weight_shift.posture_",
        "posture.trunk_rpy_rad",
    ),
    "pelvis": (
        "breathing.pelvis_lift_m",
        "pelvis_sway.amplitude_xyz_m",
        "weight_shift.range_m",
        "posture.pelvis_xyz_m",
    ),
    "hands": ("breathing.hand_lift_m", "hand_sway.amplitude_xyz_m", "arm_poses.range_xyz_m", "posture.hands_xyz_m"),
}
BODY_PARTS: tuple[str, ...] = tuple(_PART_PREFIXES)
# Breathing gains are multiplied by the breath level, which reaches about 2 in a deep breath or sigh.
_GAIN_OF_BREATHING_SLOTS = 2.0


class MoodLayout:
    """Slot names and indices of the mood vector."""

    def __init__(self) -> None:
        self._noise_sections = _noise_sections(Mood)
        names = _numeric_paths(Mood, "")
        for section in self._noise_sections:
            names += [f"{section}.octave_weight[{k}]" for k in range(MAX_OCTAVES)]
        self.names: tuple[str, ...] = tuple(names)
        self._index = {name: i for i, name in enumerate(self.names)}

    def part_slots(self, part: str) -> tuple[np.ndarray, np.ndarray]:
        """Indices of a body part's directly scaling slots, and each one's largest effect per unit change."""
        prefixes = _PART_PREFIXES[part]
        chosen = [i for i, name in enumerate(self.names) if name.startswith(prefixes)]
        gains = [_GAIN_OF_BREATHING_SLOTS if self.names[i].startswith("breathing.") else 1.0 for i in chosen]
        return np.array(chosen, dtype=np.intp), np.array(gains)

    @property
    def size(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        return self._index[name]

    def indices(self, *names: str) -> np.ndarray:
        return np.array([self._index[n] for n in names], dtype=np.intp)

    def octave_indices(self, section: str) -> np.ndarray:
        return self.indices(*(f"{section}.octave_weight[{k}]" for k in range(MAX_OCTAVES)))

    def vector(self, mood: Mood) -> np.ndarray:
        values: list[float] = []
        for name in self.names:
            if ".octave_weight[" in name:
                break
            values.append(_lookup(mood, name))
        for section in self._noise_sections:
            noise = getattr(mood, section)
            values += list(octave_weights(noise.octaves, noise.persistence, MAX_OCTAVES))
        return np.array(values, dtype=np.float64)


def _lookup(mood: Mood, path: str) -> float:
    obj: object = mood
    for part in path.split("."):
        if part.endswith("]"):
            name, index = part[:-1].split("[")
            obj = getattr(obj, name)[int(index)]
        else:
            obj = getattr(obj, part)
    return float(obj)  # type: ignore[arg-type]


LAYOUT = MoodLayout()
