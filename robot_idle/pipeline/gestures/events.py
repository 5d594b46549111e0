"""Occasional events (glances, weight shifts, pose changes) at a rate that may change.

Events form a renewal process in "event time": the integral of the rate (events per
minute / 60). The gap to the next event is drawn from a gamma distribution with mean
one event and shape ``regularity`` (1 is a Poisson process, larger is steadier). When
the rate changes mid-gap, the next event simply comes sooner or later; its exact time
is found by bisection on the rate's integral, so it does not depend on the tick rate.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from robot_idle.pipeline.gestures.blending import ParamBlend
from robot_idle.profiles import Quintic

_BISECTIONS = 40


class EventTimer:
    """When the next event of one kind is due."""

    def __init__(self, rng: np.random.Generator) -> None:
        self._rng = rng
        self._threshold = np.inf

    def arm(self, level_now: float, regularity: float) -> None:
        """Draw the gap to the next event, counted from the event-time ``level_now``."""
        shape = max(regularity, 1e-3)
        self._threshold = level_now + float(self._rng.gamma(shape, 1.0 / shape))

    @property
    def threshold(self) -> float:
        return self._threshold

    def make_due(self, level_now: float) -> None:
        self._threshold = level_now

    def reached(self, level_now: float) -> bool:
        """Whether the next event is due at event-time ``level_now`` (nothing is consumed)."""
        return level_now >= self._threshold

    def below(self, level_now: float) -> bool:
        """Whether event-time ``level_now`` is short of the threshold (``due_time`` then finds nothing)."""
        return level_now < self._threshold

    def due_time(self, level: Callable[[float], float], t_lo_s: float, t_hi_s: float, level_hi: float) -> float | None:
        """Time in (t_lo_s, t_hi_s] at which the event level reaches the threshold, or None.

        ``level`` is the event time as a (non-decreasing) function of time; ``level_hi`` is its value at ``t_hi_s``.
        """
        if level_hi < self._threshold:
            return None
        lo, hi = t_lo_s, t_hi_s
        if level(lo) >= self._threshold:
            return lo
        for _ in range(_BISECTIONS):
            mid = 0.5 * (lo + hi)
            if level(mid) >= self._threshold:
                hi = mid
            else:
                lo = mid
        return hi


class EventStream:
    """Due times of one kind of event whose rate and regularity are mood parameters.

    ``pop_due`` returns each event time once, in order; an event may be held back until
    ``earliest_s`` (e.g. the end of a minimum fixation) and then happens exactly then.
    """

    def __init__(self, rng: np.random.Generator, rate_per_min_index: int, regularity_index: int) -> None:
        self._timer = EventTimer(rng)
        self._rate_index = rate_per_min_index
        self._regularity_index = regularity_index
        self._t_last_s: float | None = None

    # Rates are per minute: event time is the rate's integral over seconds divided by this.
    S_PER_MIN = 60.0

    def _level(self, blend: ParamBlend, t_s: float) -> float:
        return blend.integral_of(self._rate_index, t_s) / self.S_PER_MIN

    def start(self, t_s: float, blend: ParamBlend) -> None:
        self._t_last_s = t_s
        self._timer.arm(self._level(blend, t_s), float(blend.value(t_s)[self._regularity_index]))

    def expedite(self, t_s: float, blend: ParamBlend) -> None:
        """Make the next event due at ``t_s`` (or as soon after as allowed): a mood change resettles everything."""
        if self._t_last_s is not None:
            self._timer.make_due(self._level(blend, t_s))

    @property
    def running(self) -> bool:
        return self._t_last_s is not None

    # pack's layout: running (1.0 or 0.0), the event-time threshold of the next event, the rate's mood slot.
    PACKED_SIZE = 3

    def pack(self, out: np.ndarray) -> None:
        out[:] = (float(self.running), self._timer.threshold, float(self._rate_index))

    def passed(self, t_s: float) -> None:
        """Nothing came due up to ``t_s`` (what ``pop_due`` returning None leaves behind, found elsewhere: a
        compiled tick that saw the event time short of the threshold, or the event held back)."""
        self._t_last_s = t_s

    def is_due(self, t_s: float, blend: ParamBlend) -> bool:
        """Whether an event is due at ``t_s`` and waiting to be popped (a look, nothing is consumed)."""
        return self._t_last_s is not None and self._timer.reached(self._level(blend, t_s))

    def pop_due(self, t_s: float, blend: ParamBlend, earliest_s: float = -np.inf) -> float | None:
        if self._t_last_s is None:
            return None
        level_now = self._level(blend, t_s)
        if self._timer.below(level_now):  # the common tick: nothing due, no bisection to set up
            self._t_last_s = t_s
            return None
        due = self._timer.due_time(lambda t: self._level(blend, t), self._t_last_s, t_s, level_now)
        if due is None or max(due, earliest_s) > t_s:
            self._t_last_s = t_s
            return None
        due = max(due, earliest_s)
        self._t_last_s = due
        self._timer.arm(self._level(blend, due), float(blend.value(due)[self._regularity_index]))
        return due


def pack_events_and_move(out: np.ndarray, events: EventStream, move: Quintic) -> None:
    """The packed state of a part that is an event stream and one present move (weight shifts, arm poses): the
    stream (``EventStream.PACKED_SIZE`` floats), then the move (``Quintic.pack``), for the compiled tick."""
    events.pack(out[: EventStream.PACKED_SIZE])
    move.pack(out[EventStream.PACKED_SIZE :])
