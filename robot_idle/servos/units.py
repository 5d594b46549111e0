"""Joint radians <-> servo encoder ticks, per joint.

``ticks = centre_tick + ticks_per_rad * (direction * q_rad + offset_rad)``

The servo's own angle (``direction * q + offset``) is measured from its centre tick, so an
offset of 0 means "the joint's zero is the servo's centre". On servos whose encoder covers a
whole turn, a reading is only known modulo one turn: ``ticks_to_rad`` unwraps it to the
representative nearest the middle of the joint's range, so a joint that calibrates near the
encoder's seam reads continuously instead of jumping by 2 pi.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from robot_idle.servos.catalogue import ServoModel


@dataclass(frozen=True)
class EncoderSpec:
    """What a servo model's position register means.

    ticks_per_rad: encoder steps per radian of output shaft.
    centre_tick: the tick at the servo's mechanical centre.
    min_tick, max_tick: the goal-position range the servo accepts in position mode.
    full_turn_ticks: steps in one revolution if the encoder is continuous over a turn
      (readings wrap), None if it has a dead zone (e.g. 300-degree potentiometer servos).
    """

    ticks_per_rad: float
    centre_tick: int
    min_tick: int
    max_tick: int
    full_turn_ticks: int | None


@dataclass(frozen=True)
class JointUnits:
    """The mapping of one joint: its encoder, its direction and offset, and its limits."""

    encoder: EncoderSpec
    direction: int
    offset_rad: float
    lower_rad: float
    upper_rad: float

    def rad_to_ticks_exact(self, q_rad: float) -> float:
        """Unrounded, unclamped tick value of ``q_rad`` (for range checks)."""
        enc = self.encoder
        return enc.centre_tick + enc.ticks_per_rad * (self.direction * q_rad + self.offset_rad)

    def rad_to_ticks(self, q_rad: float) -> int:
        """Goal ticks for ``q_rad``, never outside the joint limits nor the servo's tick range.

        Rounding to the nearest tick could step past a limit by half a tick; near the limits
        the tick is rounded inwards instead, so what is sent is always within the limits.
        """
        low, high = self.allowed_ticks()
        ticks = int(round(self.rad_to_ticks_exact(q_rad)))
        return min(max(ticks, low), high)

    def allowed_ticks(self) -> tuple[int, int]:
        """The whole ticks whose angles lie inside the joint limits and the encoder's range."""
        return self._allowed_ticks

    @functools.cached_property
    def _allowed_ticks(self) -> tuple[int, int]:
        # Once per joint (the fields are fixed): every goal of every tick is clamped to it.
        low, high = self.tick_range_of_limits()
        inward_low = math.ceil(low - 1e-7)
        inward_high = math.floor(high + 1e-7)
        return max(inward_low, self.encoder.min_tick), min(inward_high, self.encoder.max_tick)

    def ticks_to_rad(self, ticks: int) -> float:
        """Joint angle of a position reading (unwrapped near the joint range's middle)."""
        enc = self.encoder
        servo_rad = (ticks - enc.centre_tick) / enc.ticks_per_rad
        q = self.direction * (servo_rad - self.offset_rad)
        if enc.full_turn_ticks is None:
            return q
        turn_rad = enc.full_turn_ticks / enc.ticks_per_rad
        middle = 0.5 * (self.lower_rad + self.upper_rad)
        return q - turn_rad * round((q - middle) / turn_rad)

    def tick_range_of_limits(self) -> tuple[float, float]:
        """The (low, high) ticks the joint's limits map to, unrounded."""
        a = self.rad_to_ticks_exact(self.lower_rad)
        b = self.rad_to_ticks_exact(self.upper_rad)
        return (min(a, b), max(a, b))

    def limits_fit_encoder(self) -> bool:
        """True when the whole joint range is reachable without crossing the tick range's ends."""
        low, high = self.tick_range_of_limits()
        return low >= self.encoder.min_tick - 0.5 and high <= self.encoder.max_tick + 0.5

    def velocity_to_rad_s(self, servo_rad_s: float) -> float:
        """Joint velocity from the servo's own (signed) shaft velocity."""
        return self.direction * servo_rad_s


def encoder_of(model: ServoModel) -> EncoderSpec:
    """The encoder spec of a catalogue model (a full turn wraps, a 300-degree span does not)."""
    full_turn = model.resolution_ticks if math.isclose(model.span_deg, 360.0) else None
    return EncoderSpec(
        ticks_per_rad=1.0 / model.rad_per_tick,
        centre_tick=model.centre_tick,
        min_tick=model.min_tick,
        max_tick=model.max_tick,
        full_turn_ticks=full_turn,
    )


def offset_for_reference(encoder: EncoderSpec, direction: int, reference_rad: float, ticks: int) -> float:
    """The ``offset_rad`` that makes reading ``ticks`` mean joint angle ``reference_rad``.

    Wrapped into (-pi, pi] on full-turn encoders: any whole number of turns reads the same.
    """
    servo_rad = (ticks - encoder.centre_tick) / encoder.ticks_per_rad
    offset = servo_rad - direction * reference_rad
    if encoder.full_turn_ticks is not None:
        turn = encoder.full_turn_ticks / encoder.ticks_per_rad
        offset = offset - turn * math.floor((offset + turn / 2) / turn)
        if offset <= -turn / 2:
            offset += turn
    return offset


def ticks_array_to_rad(units: tuple[JointUnits, ...], ticks: np.ndarray) -> np.ndarray:
    """Vectorised convenience over a joint tuple."""
    return np.array([u.ticks_to_rad(int(t)) for u, t in zip(units, ticks)], dtype=float)
