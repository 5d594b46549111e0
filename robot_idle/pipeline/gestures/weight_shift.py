"""Weight shifts: now and then the pelvis moves slowly toward one foot (or back between
both) and the trunk settles into a slightly different posture.

A shift toward a foot raises that side's hip a little (``hip_roll_rad``), as people do
when they stand on one leg more than the other. Each shift is a quintic from the
present state, so it may interrupt the last one without a kink. A mood change makes
the next shift due at once; a shift from farther than the mood's own range is slowed
to the mood's own pace.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from robot_idle.pipeline.gestures.blending import ParamBlend
from robot_idle.pipeline.gestures.events import EventStream, pack_events_and_move
from robot_idle.pipeline.gestures.mood_vector import LAYOUT
from robot_idle.profiles import Quintic, paced_duration_s

_I_RATE = LAYOUT.index("weight_shift.shifts_per_min")
_I_REGULARITY = LAYOUT.index("weight_shift.regularity")
_I_DURATION = LAYOUT.index("weight_shift.duration_s")
_I_CENTRE = LAYOUT.index("weight_shift.centre_fraction")
# Range of each coordinate: pelvis y (m), trunk roll, pitch, yaw (rad).
_I_RANGES = LAYOUT.indices(
    "weight_shift.range_m",
    "weight_shift.hip_roll_rad",
    "weight_shift.posture_pitch_range_rad",
    "weight_shift.posture_yaw_range_rad",
)
# Chance that a shift to a foot goes to the other foot rather than further onto the same one.
_SWITCH_SIDE_PROBABILITY = 0.75
# Each shift's duration is the mood's duration_s times a factor in this range.
_DURATION_SPREAD = (0.7, 1.3)


class Stance(NamedTuple):
    """Pelvis offset toward a foot (y, + = left) and the trunk posture that goes with it."""

    pelvis_y_m: float
    trunk_rpy_rad: tuple[float, float, float]


class WeightShift:
    """Pelvis weight shifts and posture changes over time."""

    def __init__(self, rng: np.random.Generator) -> None:
        self._rng = rng
        self._events = EventStream(rng, _I_RATE, _I_REGULARITY)
        self._move = Quintic.hold(np.zeros(4))  # pelvis y (m), trunk roll, pitch, yaw (rad)
        self._side = 0.0

    def start(self, t_s: float, blend: ParamBlend) -> None:
        self._events.start(t_s, blend)

    def expedite(self, t_s: float, blend: ParamBlend) -> None:
        self._events.expedite(t_s, blend)

    def _new_target(self, p: np.ndarray) -> np.ndarray:
        """(shift, lean, turn) in units of the ranges; the shift's sign is the foot."""
        rng = self._rng
        if rng.random() < p[_I_CENTRE]:
            self._side = 0.0
            return np.array([rng.normal(0.0, 0.1), 0.3 * rng.uniform(-1, 1), 0.3 * rng.uniform(-1, 1)])
        side = self._side or float(rng.choice((-1.0, 1.0)))
        if rng.random() < _SWITCH_SIDE_PROBABILITY:
            side = -side
        self._side = side
        return np.array([side * rng.uniform(0.5, 1.0), rng.uniform(-1, 1), rng.uniform(-1, 1)])

    def _shift(self, t_s: float, blend: ParamBlend) -> None:
        p = blend.value(t_s)
        ranges = p[_I_RANGES]
        shift, lean, turn = np.clip(self._new_target(p), -1.0, 1.0)
        target = np.array([shift, shift, lean, turn]) * ranges
        position, velocity, acceleration = self._move.state(t_s)
        low, high = _DURATION_SPREAD
        normal_s = float(p[_I_DURATION])
        drawn_s = normal_s * self._rng.uniform(low, high)
        duration = paced_duration_s(target - position, 2.0 * np.abs(ranges), low * normal_s, drawn_s)
        self._move = Quintic.between(t_s, duration, position, target, velocity, acceleration)

    # pack's layout (pack_events_and_move): the event stream, then the present move.
    PACKED_MOVE = EventStream.PACKED_SIZE
    PACKED_SIZE = PACKED_MOVE + Quintic.packed_size(4)

    def pack(self, out: np.ndarray) -> None:
        """The state a tick without a new move reads, in the layout above (for the compiled tick)."""
        pack_events_and_move(out, self._events, self._move)

    @property
    def events(self) -> EventStream:
        return self._events

    def sample(self, t_s: float, blend: ParamBlend) -> Stance:
        while (due := self._events.pop_due(t_s, blend)) is not None:
            self._shift(due, blend)
        y, roll, pitch, yaw = self._move.position_values(t_s)
        return Stance(y, (roll, pitch, yaw))
