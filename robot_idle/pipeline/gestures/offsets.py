"""What the gestures hand to the behaviour pipeline each tick: offsets on end-effector targets."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Order of GestureOffsets.to_vector(), for recording and analysis.
CHANNEL_NAMES: tuple[str, ...] = (
    "head_yaw_rad",
    "head_pitch_rad",
    "pelvis_x_m",
    "pelvis_y_m",
    "pelvis_z_m",
    "pelvis_roll_rad",
    "pelvis_pitch_rad",
    "pelvis_yaw_rad",
    "left_hand_x_m",
    "left_hand_y_m",
    "left_hand_z_m",
    "right_hand_x_m",
    "right_hand_y_m",
    "right_hand_z_m",
    "free_foot_x_m",
    "free_foot_y_m",
    "free_foot_z_m",
)


def _frozen(values: np.ndarray) -> np.ndarray:
    if (
        isinstance(values, np.ndarray)
        and values.dtype == np.float64
        and values.shape == (3,)
        and not values.flags.writeable
    ):
        return values  # already a read-only view (from_vector)
    array = np.array(values, dtype=np.float64).reshape(3)
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class GestureOffsets:
    """Offsets added to the controller's nominal end-effector targets before IK.

    head_yaw_rad: gaze relative to the trunk's forward (+ = left).
    head_pitch_rad: + = look down.
    pelvis_pos_m: (3,) x forward, y left, z up, heading-aligned, about the nominal pelvis
        (sway, weight shift toward a foot along y, breathing height).
    pelvis_rpy_rad: (3,) roll, pitch (+ = lean forward), yaw (+ = turn left) of the trunk.
    left_hand_pos_m, right_hand_pos_m: (3,) in the trunk frame, about the nominal hands.
    free_foot_pos_m: (3,) settling shuffles; zero unless the foot carries no weight.
    """

    head_yaw_rad: float
    head_pitch_rad: float
    pelvis_pos_m: np.ndarray
    pelvis_rpy_rad: np.ndarray
    left_hand_pos_m: np.ndarray
    right_hand_pos_m: np.ndarray
    free_foot_pos_m: np.ndarray

    def __post_init__(self) -> None:
        for name in ("pelvis_pos_m", "pelvis_rpy_rad", "left_hand_pos_m", "right_hand_pos_m", "free_foot_pos_m"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        object.__setattr__(self, "head_yaw_rad", float(self.head_yaw_rad))
        object.__setattr__(self, "head_pitch_rad", float(self.head_pitch_rad))

    @staticmethod
    def zero() -> GestureOffsets:
        z = np.zeros(3)
        return GestureOffsets(0.0, 0.0, z, z, z, z, z)

    def to_vector(self) -> np.ndarray:
        """All 17 channels in CHANNEL_NAMES order."""
        return np.concatenate(
            (
                [self.head_yaw_rad, self.head_pitch_rad],
                self.pelvis_pos_m,
                self.pelvis_rpy_rad,
                self.left_hand_pos_m,
                self.right_hand_pos_m,
                self.free_foot_pos_m,
            )
        )

    @staticmethod
    def from_vector(values: np.ndarray) -> GestureOffsets:
        return GestureOffsets.owning(np.array(values, dtype=np.float64).reshape(len(CHANNEL_NAMES)))

    @staticmethod
    def owning(v: np.ndarray) -> GestureOffsets:
        """Offsets that are views of ``v`` (float64, CHANNEL_NAMES order, held by no one else: it is made
        read-only here, not copied)."""
        v.setflags(write=False)
        yaw, pitch = v.item(0), v.item(1)
        # Every tick: the fields are already what __post_init__ would make of them (read-only
        # float64 views of shape (3,), plain floats), so they go in without its checks.
        offsets = object.__new__(GestureOffsets)
        fields = offsets.__dict__  # item by item: less than an update() with keywords
        fields["head_yaw_rad"] = yaw
        fields["head_pitch_rad"] = pitch
        fields["pelvis_pos_m"] = v[2:5]
        fields["pelvis_rpy_rad"] = v[5:8]
        fields["left_hand_pos_m"] = v[8:11]
        fields["right_hand_pos_m"] = v[11:14]
        fields["free_foot_pos_m"] = v[14:17]
        return offsets
