"""Random arm poses that change slowly: the hands drift forward, out, up, or back to rest.

Poses are drawn in anatomical coordinates (forward, outward, up), so the same pose on
both hands is a mirror image; the mixer flips the right hand's y. Each change is a
quintic from the present state. A mood change makes the next change due at once; a
change from farther than the mood's own range is slowed to the mood's own pace.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from robot_idle.pipeline.gestures.blending import ParamBlend
from robot_idle.pipeline.gestures.events import EventStream, pack_events_and_move
from robot_idle.pipeline.gestures.mood_vector import LAYOUT
from robot_idle.profiles import Quintic, paced_duration_s

_I_RATE = LAYOUT.index("arm_poses.poses_per_min")
_I_REGULARITY = LAYOUT.index("arm_poses.regularity")
_I_RANGE = LAYOUT.indices("arm_poses.range_xyz_m[0]", "arm_poses.range_xyz_m[1]", "arm_poses.range_xyz_m[2]")
_I_TRANSITION = LAYOUT.index("arm_poses.transition_s")
_I_REST = LAYOUT.index("arm_poses.rest_fraction")
_I_MIRROR = LAYOUT.index("arm_poses.mirror_fraction")
# Poses reach only a little inward (toward the body) and hardly down: a hanging arm is
# nearly straight, and lowering the hand would ask for more reach than the arm has.
_LOW = np.array([-1.0, -0.4, -0.15])
_HIGH = np.array([1.0, 1.0, 1.0])
_DURATION_SPREAD = (0.7, 1.3)


class HandPoses(NamedTuple):
    """Hand offsets in anatomical coordinates (forward, outward, up), metres (plain floats: the
    mixer adds them as floats)."""

    left_m: tuple[float, float, float]
    right_m: tuple[float, float, float]


class ArmPoses:
    """Slow random arm poses over time."""

    def __init__(self, rng: np.random.Generator) -> None:
        self._rng = rng
        self._events = EventStream(rng, _I_RATE, _I_REGULARITY)
        self._move = Quintic.hold(np.zeros(6))  # left xyz, right xyz (m, anatomical)

    def start(self, t_s: float, blend: ParamBlend) -> None:
        self._events.start(t_s, blend)

    def expedite(self, t_s: float, blend: ParamBlend) -> None:
        self._events.expedite(t_s, blend)

    def _new_pose(self, p: np.ndarray) -> np.ndarray:
        rng = self._rng
        if rng.random() < p[_I_REST]:
            return np.zeros(6)
        left = rng.uniform(_LOW, _HIGH)
        right = left if rng.random() < p[_I_MIRROR] else rng.uniform(_LOW, _HIGH)
        return np.concatenate((left, right))

    def _change(self, t_s: float, blend: ParamBlend) -> None:
        p = blend.value(t_s)
        span = np.tile(p[_I_RANGE] * (_HIGH - _LOW), 2)
        target = self._new_pose(p) * np.tile(p[_I_RANGE], 2)
        position, velocity, acceleration = self._move.state(t_s)
        low, high = _DURATION_SPREAD
        normal_s = float(p[_I_TRANSITION])
        duration = paced_duration_s(target - position, span, low * normal_s, normal_s * self._rng.uniform(low, high))
        self._move = Quintic.between(t_s, duration, position, target, velocity, acceleration)

    # pack's layout (pack_events_and_move): the event stream, then the present move.
    PACKED_MOVE = EventStream.PACKED_SIZE
    PACKED_SIZE = PACKED_MOVE + Quintic.packed_size(6)

    def pack(self, out: np.ndarray) -> None:
        """The state a tick without a new move reads, in the layout above (for the compiled tick)."""
        pack_events_and_move(out, self._events, self._move)

    @property
    def events(self) -> EventStream:
        return self._events

    def sample(self, t_s: float, blend: ParamBlend) -> HandPoses:
        while (due := self._events.pop_due(t_s, blend)) is not None:
            self._change(due, blend)
        lx, ly, lz, rx, ry, rz = self._move.position_values(t_s)
        return HandPoses((lx, ly, lz), (rx, ry, rz))
