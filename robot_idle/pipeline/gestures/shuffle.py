"""Settling shuffles of a foot that carries no weight.

While the pipeline reports a free foot, small shuffles come at the mood's rate (never
sooner than ``settle_s`` after the foot was unloaded; one that came due while the foot
was loaded happens then, a settling shuffle): the foot lifts a few
millimetres, moves out and comes back, each coordinate a C2 bump that starts and ends
at rest on the nominal target. The offset is exactly zero whenever the foot is loaded.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robot_idle.pipeline.gestures.blending import ParamBlend
from robot_idle.pipeline.gestures.events import EventStream
from robot_idle.pipeline.gestures.mood_vector import LAYOUT
from robot_idle.profiles import bump

_I_RATE = LAYOUT.index("shuffle.shuffles_per_min")
_I_REGULARITY = LAYOUT.index("shuffle.regularity")
_I_SETTLE = LAYOUT.index("shuffle.settle_s")
_I_STEP = LAYOUT.index("shuffle.step_m")
_I_LIFT = LAYOUT.index("shuffle.lift_m")
_I_DURATION = LAYOUT.index("shuffle.duration_s")


@dataclass(frozen=True)
class ShuffleStatus:
    """What the shuffles want, for a controller that frees the foot for them."""

    due: bool  # a shuffle is waiting for the foot to be free
    start_s: float = -np.inf  # when the latest shuffle started (-inf: none since the foot was freed)
    duration_s: float = 0.0
    excursion_m: np.ndarray = field(default_factory=lambda: np.zeros(3))  # its peak offset (x, y, lift)

    @property
    def end_s(self) -> float:
        return self.start_s + self.duration_s


class Shuffle:
    """Free-foot offset over time."""

    def __init__(self, rng: np.random.Generator) -> None:
        self._rng = rng
        self._events = EventStream(rng, _I_RATE, _I_REGULARITY)
        self._start_s = -np.inf
        self._duration_s = 1.0
        self._excursion_m = np.zeros(3)
        self._earliest_s = -np.inf
        self._free = False

    def _shuffle(self, t_s: float, blend: ParamBlend) -> None:
        p = blend.value(t_s)
        direction = self._rng.uniform(0.0, 2.0 * np.pi)
        reach = float(p[_I_STEP]) * self._rng.uniform(0.3, 1.0)
        lift = float(p[_I_LIFT]) * self._rng.uniform(0.6, 1.0)
        self._excursion_m = np.array([reach * np.cos(direction), reach * np.sin(direction), lift])
        self._start_s = t_s
        self._duration_s = float(p[_I_DURATION])
        self._earliest_s = t_s + self._duration_s

    def status(self, t_s: float, blend: ParamBlend) -> ShuffleStatus:
        """Whether a shuffle is due at ``t_s``, and the latest one (a look: nothing changes)."""
        return ShuffleStatus(self._events.is_due(t_s, blend), self._start_s, self._duration_s, self._excursion_m.copy())

    # pack's layout: the event stream; the foot free (1.0 or 0.0) at the last sample; the latest shuffle's
    # start, duration and excursion (x, y, lift); the earliest next one.
    PACKED_FREE = EventStream.PACKED_SIZE
    PACKED_EXCURSION = PACKED_FREE + 3
    PACKED_EARLIEST = PACKED_EXCURSION + 3
    PACKED_SIZE = PACKED_EARLIEST + 1

    def pack(self, out: np.ndarray) -> None:
        """The state a tick without a new shuffle nor a change of the foot's load reads (for the compiled tick)."""
        self._events.pack(out[: self.PACKED_FREE])
        out[self.PACKED_FREE : self.PACKED_EXCURSION] = (float(self._free), self._start_s, self._duration_s)
        out[self.PACKED_EXCURSION : self.PACKED_EARLIEST] = self._excursion_m
        out[self.PACKED_EARLIEST] = self._earliest_s

    @property
    def events(self) -> EventStream:
        return self._events

    def sample(self, t_s: float, blend: ParamBlend, free_foot: bool) -> np.ndarray:
        if not self._events.running:
            self._events.start(t_s, blend)
        if not free_foot:
            # The event clock keeps running: a shuffle that came due while the foot was
            # loaded happens once it is free and settled (the longer loaded, the likelier).
            self._start_s = -np.inf
            self._free = False
            return np.zeros(3)
        if not self._free:
            self._free = True
            self._earliest_s = t_s + float(blend.value(t_s)[_I_SETTLE])
        while (due := self._events.pop_due(t_s, blend, self._earliest_s)) is not None:
            self._shuffle(due, blend)
        return self._excursion_m * bump((t_s - self._start_s) / self._duration_s)
