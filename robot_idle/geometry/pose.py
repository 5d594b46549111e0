"""Pose: a frame's world position and orientation, immutable."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robot_idle.errors import TargetError


def frozen_array(value: np.ndarray | list | tuple, shape: tuple[int, ...], what: str) -> np.ndarray:
    try:
        array = np.array(value, dtype=float)  # a copy: freezing must not touch the caller's array
    except (TypeError, ValueError):
        raise TargetError(f"{what}: expected numbers of shape {shape}, got {type(value).__name__}") from None
    if array.shape != shape:
        raise TargetError(f"{what}: expected an array of shape {shape}, got shape {array.shape}")
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class Pose:
    """World position (m) and rotation matrix (3x3, columns are the frame's axes in world)."""

    pos_m: np.ndarray
    rot: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "pos_m", frozen_array(self.pos_m, (3,), "Pose.pos_m"))
        object.__setattr__(self, "rot", frozen_array(self.rot, (3, 3), "Pose.rot"))

    @classmethod
    def identity(cls) -> Pose:
        return cls(np.zeros(3), np.eye(3))

    @classmethod
    def taking(cls, pos_m: np.ndarray, rot: np.ndarray) -> Pose:
        """A Pose that takes over float64 arrays of shapes (3,) and (3, 3) which the caller has just made and
        does not change afterwards (made read-only here), without the constructor's copies and checks: the
        poses a controller computes every tick. Anything else goes through the constructor."""
        pos_m.setflags(write=False)
        rot.setflags(write=False)
        return cls._trusted(pos_m, rot)

    @classmethod
    def _trusted(cls, pos_m: np.ndarray, rot: np.ndarray) -> Pose:
        """A Pose of read-only float arrays of the right shapes, taken as they are (no copy)."""
        pose = object.__new__(cls)
        # Straight into the instance dict: what a frozen dataclass's own __init__ ends up doing,
        # without two object.__setattr__ calls (this runs six times per IK solve); item by item, which
        # costs less than an update() with keywords.
        fields = pose.__dict__
        fields["pos_m"] = pos_m
        fields["rot"] = rot
        return pose
