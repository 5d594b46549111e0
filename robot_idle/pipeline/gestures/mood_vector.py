"""A mood as a flat vector of numbers, so moods blend by plain interpolation.

Every number in a Mood gets a slot named by its dotted path ("gaze.glances_per_min",
"trunk_sway.amplitude_rpy_rad[1]"). A length the mood gives in one of the robot's sizes
(body_units.Length, "pelvis_sway.amplitude_xyz_legs[1]") is that robot's metres in the
vector, its slot named so ("pelvis_sway.amplitude_xyz_m[1]"): ``MoodLayout.vector`` turns it
once, with the robot's ``BodyUnits``, and every part reads metres. Each noise section also gets derived slots
"<section>.octave_weight[k]" (persistence**k for the octaves in use): interpolating
those, rather than the integer octave count, fades octaves in and out smoothly.

Slots that scale a body part's offsets directly (its posture, ranges, amplitudes,
breathing gains) belong to that part ("head", "trunk", "pelvis", "hands"): a blend
moves them no faster than the part's blend speed, so a big posture change takes as
long as it needs instead of jolting.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydantic import BaseModel
from pydantic.fields import FieldInfo

from robot_idle.pipeline.gestures.body_units import BodyUnits, Length
from robot_idle.pipeline.gestures.moods import MAX_OCTAVES, Mood
from robot_idle.pipeline.gestures.noise import octave_weights


class _Slot(NamedTuple):
    path: str  # where the mood holds it ("shuffle.step_soles")
    name: str  # the vector's name for it ("shuffle.step_m")
    length: Length | None  # the robot's size it is a multiple of (None: not a length)


def length_of(field: FieldInfo) -> Length | None:
    """The robot's size a field's length is given in (its ``Length`` marker), None for anything else."""
    marks = [m for m in field.metadata if isinstance(m, Length)]
    return marks[0] if marks else None


def metres_name(name: str, length: Length) -> str:
    """A length's key with its size's suffix turned into metres ("step_soles" -> "step_m")."""
    suffix = f"_{length.value}"
    if not name.endswith(suffix):
        # The key's name says its unit (docs/config.md reads it from there): a marker and a suffix that
        # disagree is a schema written wrong, found when the module loads.
        raise ValueError(f"mood key {name!r} is in {length.name} but does not end in {suffix!r}")
    return name.removesuffix(suffix) + "_m"


def _numeric_slots(model: type[BaseModel], prefix: str) -> list[_Slot]:
    slots: list[_Slot] = []
    for name, field in model.model_fields.items():
        path = f"{prefix}{name}"
        default = field.get_default(call_default_factory=True)
        length = length_of(field)
        named = f"{prefix}{metres_name(name, length)}" if length is not None else path
        if isinstance(default, BaseModel):
            slots += _numeric_slots(type(default), path + ".")
        elif isinstance(default, tuple):
            slots += [_Slot(f"{path}[{i}]", f"{named}[{i}]", length) for i in range(len(default))]
        elif isinstance(default, (int, float)) and not isinstance(default, bool):
            slots.append(_Slot(path, named, length))
    return slots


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
        self._slots = _numeric_slots(Mood, "")
        names = [slot.name for slot in self._slots]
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

    def vector(self, mood: Mood, units: BodyUnits) -> np.ndarray:
        """The mood's numbers in slot order, its lengths in ``units``' robot's metres."""
        values = [
            _lookup(mood, slot.path) * (units.metres(slot.length) if slot.length is not None else 1.0)
            for slot in self._slots
        ]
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
