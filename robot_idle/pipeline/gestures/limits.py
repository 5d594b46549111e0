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

from robot_idle.compiled import kernel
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
    out = np.array(offset_m, dtype=np.float64)
    _reach_into(out, 0, np.asarray(shoulder_to_hand_m, dtype=np.float64), reach)
    return out


def soft_saturate(values: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """Identity up to 75 % of ``bounds``, then a tanh knee approaching the bound."""
    return SoftSaturation(bounds)(values)


class SoftSaturation:
    """``soft_saturate`` for fixed bounds, the knee and the room above it computed once."""

    def __init__(self, bounds: np.ndarray) -> None:
        self.knee = _KNEE_SHARE * np.asarray(bounds, dtype=np.float64)
        self.room = bounds - self.knee

    def __call__(self, values: np.ndarray) -> np.ndarray:
        out = np.array(values, dtype=np.float64)
        _saturate_into(out, self.knee, self.room)
        return out


class SpeedCap:
    """Caps each channel's change per tick at its speed times the tick's duration."""

    def __init__(self, speeds: np.ndarray) -> None:
        self.speeds = np.asarray(speeds, dtype=np.float64)
        self.last: np.ndarray | None = None
        self.last_t_s = 0.0

    def apply(self, t_s: float, values: np.ndarray) -> np.ndarray:
        out = np.array(values, dtype=np.float64)
        if self.last is not None:
            _cap_into(out, self.last, self.speeds, max(t_s - self.last_t_s, 0.0))
        self.last, self.last_t_s = out, t_s
        return out

    def advance(self, t_s: float) -> None:
        """Take ``last``, written in place, as the capped output at ``t_s``, for a tick capped elsewhere in the
        same arithmetic (the gestures' compiled tick shapes and caps in one pass, from ``last``, then copies its
        output into it)."""
        self.last_t_s = t_s

    def reset_channels(self, mask: np.ndarray, values: np.ndarray) -> None:
        """Let the masked channels take ``values`` as their last output (e.g. a foot reloaded to zero)."""
        if self.last is not None:
            self.last = np.where(mask, values, self.last)


class GestureShaping:
    """The end of a gesture sample in one pass: the hands kept within reach, the fade-in, the soft
    saturation, a foot without a free sole held at zero, the speed cap (what ``within_reach``,
    ``SoftSaturation`` and ``SpeedCap`` do one after the other, the same arithmetic)."""

    def __init__(self, limits: GestureLimits, left_hand: slice, right_hand: slice, foot: slice) -> None:
        self._saturation = SoftSaturation(limits.bounds())
        self._cap = SpeedCap(limits.speeds())
        left, right = limits.shoulder_to_hand_m()
        self._left_arm, self._right_arm = np.array(left, dtype=np.float64), np.array(right, dtype=np.float64)
        self._left_reach = float(np.linalg.norm(self._left_arm))
        self._right_reach = float(np.linalg.norm(self._right_arm))
        self._left, self._right = int(left_hand.start), int(right_hand.start)
        self._foot = (int(foot.start), int(foot.stop))

    # packed_constants' layout: each arm's shoulder-to-hand vector and its length; the first channel of
    # each hand, the foot's channels (start, stop); then per channel the saturation's knee, the room
    # above it and the speed cap.
    PACKED_LEFT_ARM, PACKED_RIGHT_ARM, PACKED_CHANNELS, PACKED_KNEE = 0, 4, 8, 12
    PACKED_ROOM = PACKED_KNEE + len(CHANNEL_NAMES)
    PACKED_SPEEDS = PACKED_ROOM + len(CHANNEL_NAMES)
    PACKED_SIZE = PACKED_SPEEDS + len(CHANNEL_NAMES)

    def packed_constants(self) -> np.ndarray:
        """What ``apply`` shapes with, in the layout above (for a compiled tick that shapes in the same pass)."""
        return np.concatenate(
            (
                self._left_arm,
                [self._left_reach],
                self._right_arm,
                [self._right_reach],
                [self._left, self._right, *self._foot],
                self._saturation.knee,
                self._saturation.room,
                self._cap.speeds,
            )
        )

    @property
    def speed_cap(self) -> SpeedCap:
        return self._cap

    def apply(self, t_s: float, raw: np.ndarray, presence: float, free_foot: bool) -> np.ndarray:
        """``raw`` (float64, CHANNEL_NAMES order, hands as asked) shaped in place and returned; it is
        the cap's last output from now on (callers copy it before handing it out)."""
        cap, saturation = self._cap, self._saturation
        last = cap.last
        shape_into(
            raw,
            self._left,
            self._left_arm,
            self._left_reach,
            self._right,
            self._right_arm,
            self._right_reach,
            presence,
            saturation.knee,
            saturation.room,
            self._foot[0] if not free_foot else 0,
            self._foot[1] if not free_foot else 0,
            cap.speeds,
            last if last is not None else raw,
            last is not None,
            max(t_s - cap.last_t_s, 0.0),
        )
        cap.last, cap.last_t_s = raw, t_s
        return raw


# -- the arithmetic, compiled: one source for the functions above ------------------------------------------
# tanh is libm's (numba's math.tanh); numpy's own SIMD tanh rounds differently in the last bit for
# about a third of arguments, so a squashed channel may differ from numpy's arithmetic by 1 ulp of tanh.


@kernel(inline="always")
def _reach_into(v: np.ndarray, i: int, arm: np.ndarray, reach: float) -> None:
    knee, bound = reach, reach + _REACH_SLACK_M
    h0, h1, h2 = arm[0] + v[i], arm[1] + v[i + 1], arm[2] + v[i + 2]
    distance = math.sqrt(h0 * h0 + h1 * h1 + h2 * h2)
    if distance <= knee:
        return
    room = bound - knee
    scale = (knee + room * math.tanh((distance - knee) / room)) / distance
    v[i], v[i + 1], v[i + 2] = h0 * scale - arm[0], h1 * scale - arm[1], h2 * scale - arm[2]


@kernel(inline="always")
def _saturate_into(v: np.ndarray, knee: np.ndarray, room: np.ndarray) -> None:
    for k in range(v.size):
        magnitude = abs(v[k])
        if magnitude > knee[k]:
            squashed = knee[k] + room[k] * math.tanh((magnitude - knee[k]) / room[k])
            v[k] = squashed if v[k] > 0.0 else -squashed


@kernel(inline="always")
def _cap_into(v: np.ndarray, last: np.ndarray, speeds: np.ndarray, dt_s: float) -> None:
    for k in range(v.size):
        step = speeds[k] * dt_s
        change = v[k] - last[k]
        # np.minimum(np.maximum(change, -step), step), NaN passing through as there
        if change < -step:
            change = -step
        if change > step:
            change = step
        v[k] = last[k] + change


@kernel()
def shape_into(
    v: np.ndarray,
    left: int,
    left_arm: np.ndarray,
    left_reach: float,
    right: int,
    right_arm: np.ndarray,
    right_reach: float,
    presence: float,
    knee: np.ndarray,
    room: np.ndarray,
    zero_from: int,
    zero_to: int,
    speeds: np.ndarray,
    last: np.ndarray,
    has_last: bool,
    dt_s: float,
) -> None:
    """GestureShaping.apply's arithmetic on ``v`` in place (the reach, the fade-in, the saturation, the held
    foot, the speed cap); ``last``'s held-foot channels are set to zero."""
    _reach_into(v, left, left_arm, left_reach)
    _reach_into(v, right, right_arm, right_reach)
    for k in range(v.size):
        v[k] *= presence
    _saturate_into(v, knee, room)
    for k in range(zero_from, zero_to):
        v[k] = 0.0
        last[k] = 0.0
    if has_last:
        _cap_into(v, last, speeds, dt_s)
