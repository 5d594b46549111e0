"""Smooth time profiles: smootherstep, its integral, quintic moves and a C2 bump.

Every profile here is twice continuously differentiable where it joins a constant,
so gestures built from them have bounded acceleration and jerk.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import TypeVar

import numpy as np

# A profile polynomial takes a float or an array (evaluated element-wise) and returns the same kind.
FloatOrArray = TypeVar("FloatOrArray", float, np.ndarray)


def quintic_fade(u: FloatOrArray) -> FloatOrArray:
    """6u^5 - 15u^4 + 10u^3, not clamped: the one definition of the smootherstep polynomial.

    Gradient noise calls it on arrays of lattice fractions (already in [0, 1)); the
    clamped profiles below call it on floats and arrays. Horner form: 6 multiplications.
    """
    return u * u * u * (u * (u * 6.0 - 15.0) + 10.0)


def quintic_fade_integral(u: FloatOrArray) -> FloatOrArray:
    """u^6 - 3u^5 + 2.5u^4: the integral of ``quintic_fade`` from 0, not clamped.

    u^4 as two squares, not a power: numpy's array power is its own SIMD code on AVX-512 processors and
    rounds differently from libm's ``pow`` (about 5 % of arguments), products round alike everywhere.
    """
    squared = u * u
    return squared * squared * (u * (u - 3.0) + 2.5)


def smootherstep(u: float) -> float:
    """6u^5 - 15u^4 + 10u^3 on [0, 1], clamped outside: 0 -> 1 with zero slope and curvature at both ends."""
    return quintic_fade(min(max(u, 0.0), 1.0))


def smootherstep_array(u: np.ndarray) -> np.ndarray:
    """``smootherstep`` element-wise."""
    return quintic_fade(np.clip(u, 0.0, 1.0))


def smootherstep_integral(u: float) -> float:
    """Integral of smootherstep from 0 to ``u`` (u >= 0): u^6 - 3u^5 + 2.5u^4, then linear."""
    if u >= 1.0:
        return 0.5 + (u - 1.0)
    return quintic_fade_integral(max(u, 0.0))


def smootherstep_integral_array(u: np.ndarray) -> np.ndarray:
    """``smootherstep_integral`` element-wise."""
    return quintic_fade_integral(np.clip(u, 0.0, 1.0)) + np.maximum(u - 1.0, 0.0)


def cruise_step(u: float, ramp: float) -> float:
    """0 -> 1 on [0, 1], clamped outside, at a constant speed between two raised-cosine speed ramps of
    ``ramp`` (0 < ramp <= 0.5) each: zero speed and acceleration at both ends, and a peak speed of
    1 / (1 - ramp) times the mean (smootherstep's is 1.875). For a move limited by a top speed
    (a servo's), it is the profile that gets there soonest for a given peak acceleration share."""
    a = min(max(ramp, 1e-6), 0.5)
    u = min(max(u, 0.0), 1.0)
    top = 1.0 / (1.0 - a)
    if u > 0.5:
        return 1.0 - cruise_step(1.0 - u, a)
    if u < a:
        return top * (0.5 * u - a / (2.0 * math.pi) * math.sin(math.pi * u / a))
    return top * (0.5 * a + (u - a))


def bump(u: float) -> float:
    """0 -> 1 -> 0 on [0, 1] (64 u^3 (1-u)^3), zero slope and curvature at both ends; 0 outside."""
    if u <= 0.0 or u >= 1.0:
        return 0.0
    w = u * (1.0 - u)
    return 64.0 * w * w * w


@dataclass(frozen=True)
class Quintic:
    """A move from a state (position, velocity, acceleration) to rest at a target in ``duration_s``.

    Vector-valued (each coefficient is an array); before ``t0_s`` it holds the start,
    after the end it holds the target.
    """

    t0_s: float
    duration_s: float
    coeffs: tuple[np.ndarray, ...]  # c0..c5 of p(tau) = sum c_i tau^i, tau = t - t0_s

    @staticmethod
    def hold(position: np.ndarray, t0_s: float = 0.0) -> Quintic:
        p = np.asarray(position, dtype=np.float64)
        zero = np.zeros_like(p)
        return Quintic(t0_s, 1.0, (p, zero, zero, zero, zero, zero))

    @staticmethod
    def between(
        t0_s: float,
        duration_s: float,
        start: np.ndarray,
        target: np.ndarray,
        start_velocity: np.ndarray | None = None,
        start_acceleration: np.ndarray | None = None,
    ) -> Quintic:
        """The minimum-jerk-like quintic meeting the start state and ending at rest on ``target``."""
        p0 = np.asarray(start, dtype=np.float64)
        v0 = np.zeros_like(p0) if start_velocity is None else np.asarray(start_velocity, dtype=np.float64)
        a0 = np.zeros_like(p0) if start_acceleration is None else np.asarray(start_acceleration, dtype=np.float64)
        h = np.asarray(target, dtype=np.float64) - p0
        t = duration_s
        c3 = (20.0 * h - 12.0 * v0 * t - 3.0 * a0 * t * t) / (2.0 * t**3)
        c4 = (-30.0 * h + 16.0 * v0 * t + 3.0 * a0 * t * t) / (2.0 * t**4)
        c5 = (12.0 * h - 6.0 * v0 * t - a0 * t * t) / (2.0 * t**5)
        return Quintic(t0_s, duration_s, (p0, v0, 0.5 * a0, c3, c4, c5))

    def _tau(self, t_s: float) -> float:
        return min(max(t_s - self.t0_s, 0.0), self.duration_s)

    def position(self, t_s: float) -> np.ndarray:
        if t_s <= self.t0_s:
            return self.coeffs[0]
        if t_s >= self.t0_s + self.duration_s:
            return self.target
        tau = t_s - self.t0_s
        c = self.coeffs
        return c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5]))))

    def velocity(self, t_s: float) -> np.ndarray:
        c = self.coeffs
        if t_s >= self.t0_s + self.duration_s or t_s < self.t0_s:
            return np.zeros_like(c[0])
        tau = self._tau(t_s)
        return c[1] + tau * (2.0 * c[2] + tau * (3.0 * c[3] + tau * (4.0 * c[4] + tau * 5.0 * c[5])))

    def acceleration(self, t_s: float) -> np.ndarray:
        c = self.coeffs
        if t_s >= self.t0_s + self.duration_s or t_s < self.t0_s:
            return np.zeros_like(c[0])
        tau = self._tau(t_s)
        return 2.0 * c[2] + tau * (6.0 * c[3] + tau * (12.0 * c[4] + tau * 20.0 * c[5]))

    def position_values(self, t_s: float) -> list[float]:
        """``position(t_s)`` as plain floats, each component by the same operations in the same order
        (so the same to the bit): on a handful of components numpy's per-operation cost dominates."""
        if t_s <= self.t0_s:
            return self._coeff_values[0]
        if t_s >= self.t0_s + self.duration_s:
            return self._target_values
        tau = t_s - self.t0_s
        return [
            c0 + tau * (c1 + tau * (c2 + tau * (c3 + tau * (c4 + tau * c5))))
            for c0, c1, c2, c3, c4, c5 in self._columns
        ]

    @functools.cached_property
    def _coeff_values(self) -> list[list[float]]:
        return [c.tolist() for c in self.coeffs]

    @functools.cached_property
    def _columns(self) -> list[tuple[float, ...]]:
        return list(zip(*self._coeff_values))

    @functools.cached_property
    def _target_values(self) -> list[float]:
        return self.target.tolist()

    @functools.cached_property
    def target(self) -> np.ndarray:
        tau = self.duration_s
        c = self.coeffs
        return c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5]))))

    @property
    def end_s(self) -> float:
        return self.t0_s + self.duration_s

    def state(self, t_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity and acceleration at ``t_s``: the start state of a move that interrupts this one."""
        return self.position(t_s), self.velocity(t_s), self.acceleration(t_s)

    def pack(self, out: np.ndarray) -> None:
        """Into ``out`` (``packed_size(n)`` floats for n components): t0_s, duration_s, then each component's
        c0..c5 (the layout a compiled evaluation reads)."""
        out[0], out[1] = self.t0_s, self.duration_s
        out[2:].reshape(-1, 6)[:] = np.array(self.coeffs).T

    @staticmethod
    def packed_size(components: int) -> int:
        return 2 + 6 * components


def min_jerk_duration_s(distance: float, peak_speed: float, shortest_s: float) -> float:
    """Duration of a rest-to-rest quintic over ``distance`` whose peak speed stays at or below ``peak_speed``."""
    # A rest-to-rest quintic peaks at 1.875 * distance / duration, at mid-move.
    return max(shortest_s, 1.875 * abs(distance) / peak_speed)


def paced_duration_s(delta: np.ndarray, normal_span: np.ndarray, normal_shortest_s: float, drawn_s: float) -> float:
    """Duration of a move by ``delta`` that is no faster than the mood's own fastest move.

    The mood's moves cover at most ``normal_span`` (per coordinate) in no less than
    ``normal_shortest_s``; a longer move (e.g. from where another mood left the body)
    is slowed to the same peak speed. Coordinates with no span do not constrain it.
    """
    span = np.asarray(normal_span, dtype=np.float64)
    moving = span > 1e-12
    if not np.any(moving):
        return drawn_s
    needed = normal_shortest_s * np.abs(np.asarray(delta)[moving]) / span[moving]
    return max(drawn_s, float(needed.max()))
