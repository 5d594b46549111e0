"""What the robot can do, and how the gestures are kept inside it.

Offsets pass a smooth saturation (identity up to 75 % of a channel's bound, then a tanh
knee that never reaches the bound: twice differentiable, so a mood that asks too much is
flattened, not clipped with a kink), then a per-tick speed cap (the head's from its
servos' no-load speed). With the shipped moods neither normally engages; they are the
guarantee for a mood someone writes for a robot we never saw.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from robot_idle.errors import ConfigError
from robot_idle.pipeline.gestures.offsets import CHANNEL_NAMES

_KNEE_SHARE = 0.75
_REFERENCE_HEIGHT_M = 0.40
# Beyond the stance's distance from the shoulder, a hand's distance is squashed to stay
# within this much more (the default robot's arm has about 3 mm left there).
_REACH_SLACK_M = 0.0015
# Shoulder-to-hand length over standing height, roughly, for humans and small humanoids alike.
_ARM_SHARE_OF_HEIGHT = 0.35


@dataclass(frozen=True)
class GestureLimits:
    """Bounds on gesture offsets (each axis) and their speeds, from the robot description.

    head_max_speed_rad_s: the head servos' no-load speed (with any margin the caller wants).
    The other defaults suit a robot of about 40 cm; ``for_robot_height`` scales the lengths.
    """

    head_max_speed_rad_s: float
    head_yaw_max_rad: float = 0.8
    head_pitch_max_rad: float = 0.5
    pelvis_offset_max_m: float = 0.02
    pelvis_rpy_max_rad: float = 0.12
    hand_offset_max_m: float = 0.05
    free_foot_offset_max_m: float = 0.02
    pelvis_max_speed_m_s: float = 0.06
    pelvis_max_angular_speed_rad_s: float = 0.6
    hand_max_speed_m_s: float = 0.25
    free_foot_max_speed_m_s: float = 0.12
    arm_length_m: float = 0.14
    # Each hand's nominal position relative to its shoulder, trunk frame. Hand offsets never
    # stretch the arm beyond this (they slide over the sphere instead, as a swinging arm
    # does), so the IK is never asked for a much straighter arm than the stance's. Without it,
    # the hand is taken to hang arm_length_m straight below the shoulder.
    left_shoulder_to_hand_m: tuple[float, float, float] | None = None
    right_shoulder_to_hand_m: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        for field in fields(self):
            value = getattr(self, field.name)
            if field.name.endswith("shoulder_to_hand_m"):
                if value is not None and (
                    np.shape(value) != (3,) or not np.all(np.isfinite(value)) or np.linalg.norm(value) <= 0
                ):
                    raise ConfigError(
                        "gesture limits", field.name, f"must be None or 3 finite numbers, not all 0, got {value!r}"
                    )
                continue
            if not np.isfinite(value) or value <= 0.0:
                raise ConfigError("gesture limits", field.name, f"must be a finite number > 0, got {value!r}")

    def shoulder_to_hand_m(self) -> tuple[np.ndarray, np.ndarray]:
        """Left and right shoulder-to-hand vectors at the stance (trunk frame)."""
        hanging = np.array([0.0, 0.0, -self.arm_length_m])
        left = (
            hanging
            if self.left_shoulder_to_hand_m is None
            else np.asarray(self.left_shoulder_to_hand_m, dtype=np.float64)
        )
        right = (
            hanging
            if self.right_shoulder_to_hand_m is None
            else np.asarray(self.right_shoulder_to_hand_m, dtype=np.float64)
        )
        return left, right

    @staticmethod
    def for_robot_height(
        height_m: float,
        head_max_speed_rad_s: float,
        left_shoulder_to_hand_m: tuple[float, float, float] | None = None,
        right_shoulder_to_hand_m: tuple[float, float, float] | None = None,
    ) -> GestureLimits:
        """Defaults with lengths and linear speeds scaled to a robot ``height_m`` tall."""
        if not np.isfinite(height_m) or height_m <= 0.0:
            raise ConfigError("gesture limits", "height_m", f"must be a finite number > 0, got {height_m!r}")
        base = GestureLimits(head_max_speed_rad_s)
        scale = height_m / _REFERENCE_HEIGHT_M
        # Froude scaling: lengths with height, linear speeds with its square root.
        speed_scale = float(np.sqrt(scale))
        return GestureLimits(
            head_max_speed_rad_s,
            pelvis_offset_max_m=base.pelvis_offset_max_m * scale,
            hand_offset_max_m=base.hand_offset_max_m * scale,
            free_foot_offset_max_m=base.free_foot_offset_max_m * scale,
            pelvis_max_speed_m_s=base.pelvis_max_speed_m_s * speed_scale,
            hand_max_speed_m_s=base.hand_max_speed_m_s * speed_scale,
            free_foot_max_speed_m_s=base.free_foot_max_speed_m_s * speed_scale,
            arm_length_m=_ARM_SHARE_OF_HEIGHT * height_m,
            left_shoulder_to_hand_m=left_shoulder_to_hand_m,
            right_shoulder_to_hand_m=right_shoulder_to_hand_m,
        )

    def bounds(self) -> np.ndarray:
        """Largest offset per channel, in CHANNEL_NAMES order."""
        return _per_channel(
            [self.head_yaw_max_rad, self.head_pitch_max_rad]
            + [self.pelvis_offset_max_m] * 3
            + [self.pelvis_rpy_max_rad] * 3
            + [self.hand_offset_max_m] * 6
            + [self.free_foot_offset_max_m] * 3
        )

    def speeds(self) -> np.ndarray:
        """Largest speed per channel, in CHANNEL_NAMES order."""
        return _per_channel(
            [self.head_max_speed_rad_s] * 2
            + [self.pelvis_max_speed_m_s] * 3
            + [self.pelvis_max_angular_speed_rad_s] * 3
            + [self.hand_max_speed_m_s] * 6
            + [self.free_foot_max_speed_m_s] * 3
        )


def _per_channel(values: list[float]) -> np.ndarray:
    array = np.array(values, dtype=np.float64)
    if array.shape != (len(CHANNEL_NAMES),):
        raise ValueError(f"per-channel list has {array.size} entries, CHANNEL_NAMES has {len(CHANNEL_NAMES)}")
    return array


def within_reach(offset_m: np.ndarray, shoulder_to_hand_m: np.ndarray, reach_m: float | None = None) -> np.ndarray:
    """A hand offset whose hand is at most 1.5 mm farther from the shoulder than at the stance.

    Up to the stance's distance nothing changes; beyond it the distance is squashed
    smoothly (a tanh knee), keeping the direction: a hand pushed away from the shoulder
    slides over the sphere, as a swinging arm does. ``reach_m``: the norm of
    ``shoulder_to_hand_m`` when the caller has it already (it is fixed per arm).
    """
    reach = float(np.linalg.norm(shoulder_to_hand_m)) if reach_m is None else reach_m
    knee, bound = reach, reach + _REACH_SLACK_M
    hand = shoulder_to_hand_m + offset_m
    distance = math.sqrt(float(hand.dot(hand)))  # np.linalg.norm's own arithmetic, without its wrapper
    if distance <= knee:
        return offset_m
    room = bound - knee
    squashed = knee + room * np.tanh((distance - knee) / room)
    return hand * (squashed / distance) - shoulder_to_hand_m


def soft_saturate(values: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """Identity up to 75 % of ``bounds``, then a tanh knee approaching the bound."""
    return SoftSaturation(bounds)(values)


class SoftSaturation:
    """``soft_saturate`` for fixed bounds, the knee and the room above it computed once."""

    def __init__(self, bounds: np.ndarray) -> None:
        self._knee = _KNEE_SHARE * bounds
        self._room = bounds - self._knee

    def __call__(self, values: np.ndarray) -> np.ndarray:
        knee, room = self._knee, self._room
        magnitude = np.abs(values)
        over = magnitude > knee
        if not over.any():
            return values.copy()  # the usual tick: every channel is inside its knee
        squashed = knee + room * np.tanh((magnitude - knee) / room)
        return np.where(over, np.sign(values) * squashed, values)


class SpeedCap:
    """Caps each channel's change per tick at its speed times the tick's duration."""

    def __init__(self, speeds: np.ndarray) -> None:
        self._speeds = np.asarray(speeds, dtype=np.float64)
        self._last: np.ndarray | None = None
        self._last_t_s = 0.0

    def apply(self, t_s: float, values: np.ndarray) -> np.ndarray:
        if self._last is None:
            out = np.array(values, dtype=np.float64)
        else:
            step = self._speeds * max(t_s - self._last_t_s, 0.0)
            out = self._last + np.minimum(np.maximum(values - self._last, -step), step)  # np.clip, cheaper
        self._last, self._last_t_s = out, t_s
        return out

    def reset_channels(self, mask: np.ndarray, values: np.ndarray) -> None:
        """Let the masked channels take ``values`` as their last output (e.g. a foot reloaded to zero)."""
        if self._last is not None:
            self._last = np.where(mask, values, self._last)
