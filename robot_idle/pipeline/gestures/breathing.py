"""Breathing: a sequence of breath cycles whose rate and depth wander.

Not a fixed sine. Each cycle draws its own duration and depth when it starts: the
mood's rate, bent by slow coherent noise (``rate_wander_fraction`` at
``wander_frequency_hz``) and a breath-to-breath jitter; the depth likewise; now and then
a sigh (deeper and longer). Within a cycle the breath rises over ``inhale_fraction`` of
it, falls over most of the rest, and pauses, each stroke a smootherstep, so the
waveform starts and ends every cycle at rest: depth and duration may change from one
breath to the next without a kink.

The output is the breath level, 0 (breathed out) to about 1 (a full breath; more in a
sigh). The mixer turns it into pelvis height, trunk pitch and a small lift of the hands.
"""

from __future__ import annotations

import numpy as np

from robot_idle.pipeline.gestures.blending import ParamBlend
from robot_idle.pipeline.gestures.mood_vector import LAYOUT
from robot_idle.pipeline.gestures.noise import OctaveNoise
from robot_idle.profiles import smootherstep

# Share of the breathing-out part spent falling; the rest is the pause before the next breath.
_EXHALE_SHARE = 0.8
_SIGH_LENGTH_RATIO = 1.6
_WANDER_WEIGHTS = np.array([[1.0, 0.5, 0.0, 0.0, 0.0]] * 2)

_I_RATE = LAYOUT.index("breathing.rate_per_min")
_I_RATE_WANDER = LAYOUT.index("breathing.rate_wander_fraction")
_I_DEPTH_WANDER = LAYOUT.index("breathing.depth_wander_fraction")
_I_JITTER = LAYOUT.index("breathing.cycle_jitter_fraction")
_I_WANDER_HZ = LAYOUT.index("breathing.wander_frequency_hz")
_I_INHALE = LAYOUT.index("breathing.inhale_fraction")
_I_SIGHS = LAYOUT.index("breathing.sighs_per_min")
_I_SIGH_DEPTH = LAYOUT.index("breathing.sigh_depth_ratio")


def breath_shape(phase: float, inhale_fraction: float) -> float:
    """Level 0..1 over one cycle (phase 0..1): rise, fall, pause."""
    if phase < inhale_fraction:
        return smootherstep(phase / inhale_fraction)
    exhale = (1.0 - inhale_fraction) * _EXHALE_SHARE
    return 1.0 - smootherstep((phase - inhale_fraction) / exhale)


class Breathing:
    """Breath level over time."""

    def __init__(self, rng: np.random.Generator, seed: int) -> None:
        self._rng = rng
        self._wander = OctaveNoise(seed ^ 0xB4EA7, 2, _WANDER_WEIGHTS.shape[1])
        self._cycle_start_s = 0.0
        self._cycle_s = 1.0
        self._depth = 0.0
        self._inhale = 0.4
        self._started = False

    def _begin_cycle(self, t_s: float, blend: ParamBlend) -> None:
        p = blend.value(t_s)
        wander_phase = blend.integral_of(_I_WANDER_HZ, t_s)
        rate_wander, depth_wander = self._wander.sample(np.array([wander_phase, wander_phase]), _WANDER_WEIGHTS)
        # Wander noise sits mostly within +-0.5; scale it so the fraction reads as a typical +- share.
        cycle_s = 60.0 / p[_I_RATE] * (1.0 + 2.0 * p[_I_RATE_WANDER] * rate_wander)
        cycle_s *= 1.0 + p[_I_JITTER] * float(np.clip(self._rng.normal(), -2.0, 2.0))
        depth = 1.0 + 2.0 * p[_I_DEPTH_WANDER] * depth_wander
        if self._rng.random() < p[_I_SIGHS] * cycle_s / 60.0:
            cycle_s *= _SIGH_LENGTH_RATIO
            depth *= p[_I_SIGH_DEPTH]
        self._cycle_start_s = t_s
        self._cycle_s = max(float(cycle_s), 0.5)
        self._depth = max(float(depth), 0.1)
        self._inhale = float(p[_I_INHALE])

    EXHALE_SHARE = _EXHALE_SHARE

    # pack's layout: started (1.0 or 0.0), the cycle's start, duration, depth and inhale fraction.
    PACKED_SIZE = 5

    def pack(self, out: np.ndarray) -> None:
        """The state a tick within the present cycle reads, in the layout above (for the compiled tick)."""
        out[:] = (float(self._started), self._cycle_start_s, self._cycle_s, self._depth, self._inhale)

    def sample(self, t_s: float, blend: ParamBlend) -> float:
        """Advance to ``t_s`` and return the breath level."""
        if not self._started:
            self._started = True
            self._begin_cycle(t_s, blend)
        while t_s >= self._cycle_start_s + self._cycle_s:
            self._begin_cycle(self._cycle_start_s + self._cycle_s, blend)
        phase = (t_s - self._cycle_start_s) / self._cycle_s
        return self._depth * breath_shape(phase, self._inhale)
