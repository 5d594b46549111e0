"""A tick's conversions over every servo of the bus at once: register bytes <-> values, ticks <-> radians.

The per-tick read decodes two registers of 20 servos and the goal write encodes one; done
joint by joint (``Register.from_raw``, ``JointUnits.ticks_to_rad`` and their inverses) that
was about 200 Python calls a tick, the larger part of the host's CPU on the bus path. Here
each step is one numpy operation over all servos, with the same IEEE operations in the same
order as the per-joint methods (``JointUnits`` stays the reference, and the definition of
each mapping): the ticks on the wire and the radians the loop sees are bit for bit the same
(tests/test_bus_tick_codec.py checks them against the per-joint methods).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from robot_idle.servos.catalogue import Encoding, Register
from robot_idle.servos.units import JointUnits


@dataclass(frozen=True)
class RegisterCodec:
    """One register's bytes <-> signed values for many servos (the link's byte order)."""

    register: Register
    big_endian: bool

    @property
    def _dtype(self) -> np.dtype:
        return np.dtype(f"{'>' if self.big_endian else '<'}u{self.register.size_bytes}")

    def decode(self, block: np.ndarray, offset: int) -> np.ndarray:
        """Signed values (int64) of the register in each row of ``block`` (uint8, one row per
        servo), the register starting ``offset`` bytes into each row; as ``Register.from_raw``."""
        size = self.register.size_bytes
        raw = np.ascontiguousarray(block[:, offset : offset + size]).view(self._dtype).ravel().astype(np.int64)
        encoding = self.register.encoding
        sign_bit = encoding.sign_bit
        if encoding is Encoding.TWOS:
            bits = 8 * size
            return np.where(raw & (1 << (bits - 1)), raw - (1 << bits), raw)
        if sign_bit is not None:
            magnitude = raw & ((1 << sign_bit) - 1)
            return np.where(raw & (1 << sign_bit), -magnitude, magnitude)
        return raw

    def encode(self, values: np.ndarray) -> bytes:
        """The register's bytes for each value, servo after servo; as ``Register.to_raw``."""
        bits = 8 * self.register.size_bytes
        sign_bit = self.register.encoding.sign_bit
        values = values.astype(np.int64)
        if self.register.encoding is Encoding.TWOS:
            raw = values & ((1 << bits) - 1)
        elif sign_bit is not None:
            magnitude = np.minimum(np.abs(values), (1 << sign_bit) - 1)
            raw = np.where(values < 0, magnitude | (1 << sign_bit), magnitude)
        else:
            raw = np.clip(values, 0, (1 << bits) - 1)
        return raw.astype(self._dtype).tobytes()


class JointTicks:
    """Every joint's radians <-> ticks mapping as arrays (``JointUnits`` of each, in order)."""

    def __init__(self, units: Sequence[JointUnits], velocity_units_rad_s: Sequence[float]) -> None:
        encoders = [u.encoder for u in units]
        self._centre = np.array([e.centre_tick for e in encoders], dtype=np.int64)
        self._ticks_per_rad = np.array([e.ticks_per_rad for e in encoders], dtype=float)
        self._direction = np.array([u.direction for u in units], dtype=float)
        self._offset = np.array([u.offset_rad for u in units], dtype=float)
        allowed = [u.allowed_ticks() for u in units]
        self._low = np.array([a[0] for a in allowed], dtype=float)
        self._high = np.array([a[1] for a in allowed], dtype=float)
        wraps = [e.full_turn_ticks is not None for e in encoders]
        self._wraps = np.array(wraps, dtype=bool)
        self._any_wraps = any(wraps)
        # Only read where the encoder wraps; 1.0 elsewhere keeps the arithmetic finite.
        self._turn_rad = np.array(
            [e.full_turn_ticks / e.ticks_per_rad if e.full_turn_ticks is not None else 1.0 for e in encoders],
            dtype=float,
        )
        self._middle = np.array([0.5 * (u.lower_rad + u.upper_rad) for u in units], dtype=float)
        self._velocity_unit = np.array(velocity_units_rad_s, dtype=float)

    def to_rad(self, ticks: np.ndarray) -> np.ndarray:
        """Joint angles of position readings; ``JointUnits.ticks_to_rad`` of each."""
        servo_rad = (ticks - self._centre) / self._ticks_per_rad
        q = self._direction * (servo_rad - self._offset)
        if not self._any_wraps:
            return q
        turn = self._turn_rad
        unwrapped = q - turn * np.round((q - self._middle) / turn)
        return np.where(self._wraps, unwrapped, q)

    def to_ticks(self, q_rad: np.ndarray) -> np.ndarray:
        """Goal ticks (int64) of joint angles, inside the joint limits and the encoder's range;
        ``JointUnits.rad_to_ticks`` of each (clamped before the cast, so any finite angle works)."""
        exact = self._centre + self._ticks_per_rad * (self._direction * q_rad + self._offset)
        return np.clip(np.rint(exact), self._low, self._high).astype(np.int64)

    def velocity_to_rad_s(self, raw: np.ndarray) -> np.ndarray:
        """Joint velocities of velocity readings (the model's unit per step, the joint's direction)."""
        return self._direction * (raw * self._velocity_unit)
