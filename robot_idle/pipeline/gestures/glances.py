"""Glances: the gaze jumps to a new point of interest, then holds it.

Each glance is a rest-to-rest quintic (a saccade) whose duration keeps its peak speed
at or below the mood's saccade speed and the head servos' limit; a fixation of at
least ``fixation_min_s`` follows (the gaps between glances come from an EventStream, so
fixations last from a fraction of a second to seconds). Small fixation drift is
coherent noise added by the mixer.

The robot's head is its eyes. A person's eyes make small gaze shifts alone and the head
joins beyond about 15-20 degrees; here the head makes every shift and the trunk joins
beyond ``trunk_join_above_rad``, taking ``trunk_join_fraction`` of the excess, more
slowly (``trunk_follow_s``), while the head turns back by as much so the gaze stays put.

A mood change (or a live edit) makes the next glance due at once, into the new mood's
range at the new mood's speed.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from robot_idle.pipeline.gestures.blending import ParamBlend
from robot_idle.pipeline.gestures.events import EventStream
from robot_idle.pipeline.gestures.mood_vector import LAYOUT
from robot_idle.profiles import Quintic, min_jerk_duration_s

# Share of the head's speed limit a saccade may use: fixation drift and trunk motion
# ride on top of it.
SACCADE_SPEED_SHARE = 0.85
# Width of the smooth knee where the trunk starts to join (radians).
_JOIN_KNEE_RAD = 0.05

_I_RATE = LAYOUT.index("gaze.glances_per_min")
_I_REGULARITY = LAYOUT.index("gaze.regularity")
_I_FIX_MIN = LAYOUT.index("gaze.fixation_min_s")
_I_RANGE = LAYOUT.indices("gaze.range_yaw_rad", "gaze.range_pitch_rad")
_I_CENTRE = LAYOUT.index("gaze.centre_fraction")
_I_SPEED = LAYOUT.index("gaze.saccade_speed_rad_s")
_I_SACCADE_MIN = LAYOUT.index("gaze.saccade_min_s")
_I_JOIN_ABOVE = LAYOUT.index("gaze.trunk_join_above_rad")
_I_JOIN_FRACTION = LAYOUT.index("gaze.trunk_join_fraction")
_I_FOLLOW = LAYOUT.index("gaze.trunk_follow_s")


class Glance(NamedTuple):
    """Gaze (yaw + left, pitch + down, about the posture's head pitch) and the trunk's share of the yaw."""

    gaze_yaw_rad: float
    gaze_pitch_rad: float
    trunk_yaw_rad: float


def _soft_excess(x: float, threshold: float) -> float:
    """Smooth version of sign(x) * max(0, |x| - threshold)."""

    def softplus(z: float) -> float:
        return 0.5 * (z + np.hypot(z, _JOIN_KNEE_RAD))

    return softplus(x - threshold) - softplus(-x - threshold)


class Glances:
    """Gaze target over time."""

    def __init__(self, rng: np.random.Generator, head_max_speed_rad_s: float) -> None:
        self._rng = rng
        self._speed_cap_rad_s = SACCADE_SPEED_SHARE * head_max_speed_rad_s
        self._events = EventStream(rng, _I_RATE, _I_REGULARITY)
        self._gaze = Quintic.hold(np.zeros(2))  # yaw, pitch (rad)
        self._trunk = Quintic.hold(np.zeros(1))  # radians
        self._earliest_next_s = -np.inf

    def start(self, t_s: float, blend: ParamBlend) -> None:
        self._events.start(t_s, blend)
        self._earliest_next_s = t_s

    def _new_target(self, p: np.ndarray) -> np.ndarray:
        if self._rng.random() < p[_I_CENTRE]:
            unit = self._rng.normal(0.0, 0.12, 2)
        else:
            unit = np.array([self._rng.uniform(-1.0, 1.0), self._rng.normal(0.0, 0.5)])
        return np.clip(unit, -1.0, 1.0) * p[_I_RANGE]

    def expedite(self, t_s: float, blend: ParamBlend) -> None:
        self._events.expedite(t_s, blend)

    def _glance(self, t_s: float, blend: ParamBlend) -> None:
        p = blend.value(t_s)
        start = self._gaze.position(t_s)
        target = self._new_target(p)
        distance_rad = float(np.linalg.norm(target - start))
        speed = min(float(p[_I_SPEED]), self._speed_cap_rad_s)
        duration = min_jerk_duration_s(distance_rad, speed, float(p[_I_SACCADE_MIN]))
        self._gaze = Quintic.between(t_s, duration, start, target, *self._gaze.state(t_s)[1:])
        trunk_target = p[_I_JOIN_FRACTION] * _soft_excess(float(target[0]), float(p[_I_JOIN_ABOVE]))
        trunk_duration = max(float(p[_I_FOLLOW]), 2.0 * duration)
        position, velocity, acceleration = self._trunk.state(t_s)
        self._trunk = Quintic.between(t_s, trunk_duration, position, np.array([trunk_target]), velocity, acceleration)
        self._earliest_next_s = t_s + duration + float(p[_I_FIX_MIN])

    # pack's layout: the event stream, the earliest next glance, the gaze's move (yaw, pitch), the trunk's.
    PACKED_EARLIEST = EventStream.PACKED_SIZE
    PACKED_GAZE = PACKED_EARLIEST + 1
    PACKED_TRUNK = PACKED_GAZE + Quintic.packed_size(2)
    PACKED_SIZE = PACKED_TRUNK + Quintic.packed_size(1)

    def pack(self, out: np.ndarray) -> None:
        """The state a tick without a new glance reads, in the layout above (for the compiled tick)."""
        self._events.pack(out[: self.PACKED_EARLIEST])
        out[self.PACKED_EARLIEST] = self._earliest_next_s
        self._gaze.pack(out[self.PACKED_GAZE : self.PACKED_TRUNK])
        self._trunk.pack(out[self.PACKED_TRUNK : self.PACKED_SIZE])

    @property
    def events(self) -> EventStream:
        return self._events

    def sample(self, t_s: float, blend: ParamBlend) -> Glance:
        """Advance to ``t_s`` (firing due glances) and return the gaze."""
        while (due := self._events.pop_due(t_s, blend, self._earliest_next_s)) is not None:
            self._glance(due, blend)
        yaw, pitch = self._gaze.position_values(t_s)
        return Glance(yaw, pitch, self._trunk.position_values(t_s)[0])
