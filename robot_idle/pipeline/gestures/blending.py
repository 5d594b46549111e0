"""Mood parameters over time: a vector that glides to a new value along a smootherstep.

Each slot may take its own time to get there (a large posture change glides slower).

Besides the value, the blend gives the exact time integral of every parameter. Noise
phases are integrals of frequencies and event clocks are integrals of rates, so a
frequency or rate that changes during a blend bends the motion smoothly instead of
making the phase jump, and the result does not depend on the tick rate.
"""

from __future__ import annotations

import numpy as np

from robot_idle.profiles import smootherstep, smootherstep_array, smootherstep_integral, smootherstep_integral_array


class ParamBlend:
    """Piecewise parameter trajectory: constant, or gliding from one vector to another."""

    def __init__(self, start: np.ndarray, t0_s: float) -> None:
        self._t0_s = t0_s
        self._from = np.array(start, dtype=np.float64)
        self._to = self._from.copy()
        self._durations_s = np.ones_like(self._from)
        self._integral0 = np.zeros_like(self._from)
        self._settle()

    def _settle(self) -> None:
        """Precompute the state after the last slot has arrived: a constant vector, a linear integral."""
        self._end_s = self._t0_s + float(self._durations_s.max())
        elapsed = self._durations_s  # each slot's glide ends after its own duration
        ends = self._integral0 + self._from * elapsed + (self._to - self._from) * 0.5 * elapsed
        # Integral at _end_s: each slot then runs at its target value from its own arrival on.
        self._integral_end = ends + self._to * (self._end_s - self._t0_s - elapsed)
        # The same slots as floats, for the one-slot reads the event clocks make several times a tick.
        self._from_f: list[float] = self._from.tolist()
        self._to_f: list[float] = self._to.tolist()
        self._durations_f: list[float] = self._durations_s.tolist()
        self._integral0_f: list[float] = self._integral0.tolist()

    @property
    def target(self) -> np.ndarray:
        return self._to

    @property
    def blend_end_s(self) -> float:
        return self._end_s

    def value(self, t_s: float) -> np.ndarray:
        if t_s >= self._end_s:
            return self._to.copy()
        u = (t_s - self._t0_s) / self._durations_s
        return self._from + (self._to - self._from) * smootherstep_array(u)

    def integral(self, t_s: float) -> np.ndarray:
        """Integral of every parameter from the first start time to ``t_s``."""
        if t_s >= self._end_s:
            return self._integral_end + self._to * (t_s - self._end_s)
        elapsed = max(t_s - self._t0_s, 0.0)
        gliding = self._durations_s * smootherstep_integral_array(elapsed / self._durations_s)
        return self._integral0 + self._from * elapsed + (self._to - self._from) * gliding

    def integral_of(self, index: int, t_s: float) -> float:
        elapsed = t_s - self._t0_s
        if elapsed < 0.0:  # max(elapsed, 0.0) without the call (the event clocks ask several times a tick)
            elapsed = 0.0
        duration = self._durations_f[index]
        gliding = duration * smootherstep_integral(elapsed / duration)
        a = self._from_f[index]
        return self._integral0_f[index] + a * elapsed + (self._to_f[index] - a) * gliding

    def value_of(self, index: int, t_s: float) -> float:
        a = self._from_f[index]
        u = (t_s - self._t0_s) / self._durations_f[index]
        return a + (self._to_f[index] - a) * smootherstep(u)

    @staticmethod
    def packed_size(slots: int) -> int:
        """The floats ``pack`` writes for a blend of ``slots`` parameters."""
        return 2 + 5 * slots

    def pack(self, out: np.ndarray) -> None:
        """Into ``out`` (``packed_size(slots)`` floats): the glide's start time and end, then its start vector,
        target, per-slot durations, integral at the start and integral at the end (what a compiled
        ``value``/``integral``/``integral_of`` reads)."""
        n = self._from.size
        out[0], out[1] = self._t0_s, self._end_s
        out[2:].reshape(5, n)[:] = (self._from, self._to, self._durations_s, self._integral0, self._integral_end)

    def retarget(self, target: np.ndarray, t_s: float, durations_s: np.ndarray | float) -> None:
        """From ``t_s`` on, glide from the present value to ``target``, each slot over its duration."""
        value, integral = self.value(t_s), self.integral(t_s)
        self._from, self._integral0 = value, integral
        self._to = np.array(target, dtype=np.float64)
        self._durations_s = np.broadcast_to(np.asarray(durations_s, dtype=np.float64), self._to.shape).copy()
        self._t0_s = t_s
        self._settle()
