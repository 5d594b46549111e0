"""Seeded coherent 1-D noise: Perlin-style gradient noise, summed over octaves.

Gradients live on an integer lattice and come from an integer hash of (key, lattice
index), so the noise never repeats (the hash has a 2**64 period) and any point can be
evaluated on its own, in any order: the same key and x always give the same value.
The quintic fade 6u^5 - 15u^4 + 10u^3 (robot_idle/profiles.py) makes the noise twice continuously
differentiable. Compiled (numba): a sample of all channels and octaves is one call.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from robot_idle.compiled import kernel
from robot_idle.profiles import quintic_fade

_MASK64 = (1 << 64) - 1
# Octave frequency ratio. Not exactly 2, so the lattices of successive octaves never
# line up (gradient noise is zero at its lattice points; aligned zeros would beat).
LACUNARITY = 1.93
# The one smootherstep polynomial, compiled for the kernels below (profiles.py stays plain Python:
# the bus tools import it, and importing numba mid-run would stall a real-time loop).
_fade: Callable[[float], float] = kernel(inline="always")(quintic_fade)


def stream_key(seed: int, *labels: int) -> int:
    """A 64-bit key for one independent noise stream, from a seed and integer labels."""
    z = seed & _MASK64
    for label in labels:
        z = int(_splitmix64(np.uint64(z ^ (label & _MASK64))))  # the kernel returns a plain int
    return int(_splitmix64(np.uint64(z)))


@kernel()
def _noise_at(x: float, key: np.uint64) -> float:
    """Gradient noise of stream ``key`` at ``x``: the one definition, compiled (numba)."""
    cell = math.floor(x)
    u = x - cell
    fade = _fade(u)
    lattice = np.int64(cell)
    g0 = _lattice_gradient(key, np.uint64(lattice))
    g1 = _lattice_gradient(key, np.uint64(lattice + 1))
    # Each lattice point contributes g * (distance); the blend peaks at 0.5, scaled to 1.
    g0u = g0 * u
    return 2.0 * (g0u + fade * (g1 * (u - 1.0) - g0u))


@kernel()
def _lattice_gradient(key: np.uint64, lattice: np.uint64) -> float:
    """Gradient in [-1, 1) at an integer lattice point (its int64 bits) of a keyed stream."""
    h = _splitmix64(key ^ _splitmix64(lattice))
    return np.float64(h >> np.uint64(11)) * (2.0 / 2.0**53) - 1.0


@kernel()
def _splitmix64(z: np.uint64) -> np.uint64:
    """Stateless 64-bit mixer (Steele et al. 2014); uint64 arithmetic wraps by design."""
    z = z + np.uint64(0x9E3779B97F4A7C15)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@kernel()
def _noise_many(x: np.ndarray, keys: np.ndarray, out: np.ndarray) -> None:
    for i in range(x.size):
        out[i] = _noise_at(x[i], keys[i])


def gradient_noise(x: np.ndarray, keys: np.ndarray) -> np.ndarray:
    """1-D gradient noise in [-1, 1] at positions ``x`` for streams ``keys`` (same shape).

    One lattice cell per unit of x: the noise has about one swing per unit.
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    out = np.empty(x.shape)
    _noise_many(
        x.reshape(-1),
        np.ascontiguousarray(np.broadcast_to(keys, x.shape), dtype=np.uint64).reshape(-1),
        out.reshape(-1),
    )
    return out


@kernel()
def _octaves(
    phase: np.ndarray, scales: np.ndarray, offsets: np.ndarray, keys: np.ndarray, weights: np.ndarray
) -> np.ndarray:
    n_channels, n_octaves = keys.shape
    out = np.empty(n_channels)
    for c in range(n_channels):
        total = 0.0
        weighted = 0.0
        for k in range(n_octaves):
            w = weights[c, k]
            total += w
            weighted += _noise_at(phase[c] * scales[k] + offsets[c, k], keys[c, k]) * w
        # A channel with no weight at all is silent.
        out[c] = weighted / total if total > 0.0 else 0.0
    return out


@kernel()
def octaves_gathered(
    source: np.ndarray,
    phase_index: np.ndarray,
    params: np.ndarray,
    weight_index: np.ndarray,
    amplitude_index: np.ndarray,
    scales: np.ndarray,
    offsets: np.ndarray,
    keys: np.ndarray,
) -> np.ndarray:
    """``params[amplitude_index] * _octaves(source[phase_index], ..., params[weight_index])`` in one call."""
    n_channels, n_octaves = weight_index.shape
    phase = np.empty(n_channels)
    weights = np.empty((n_channels, n_octaves))
    for c in range(n_channels):
        phase[c] = source[phase_index[c]]
        for k in range(n_octaves):
            weights[c, k] = params[weight_index[c, k]]
    out = _octaves(phase, scales, offsets, keys, weights)
    for c in range(n_channels):
        out[c] = params[amplitude_index[c]] * out[c]
    return out


class OctaveNoise:
    """Several channels of fractal (multi-octave) gradient noise, each in [-1, 1].

    Channel ``c`` at phase ``x`` sums octaves ``k`` of gradient noise at
    ``x * LACUNARITY**k`` weighted by ``weights[c, k]`` and divides by the weights'
    sum, so the result stays in [-1, 1] whatever the weights (a weight may be
    fractional, which lets the number of octaves blend smoothly between moods).
    """

    def __init__(self, seed: int, n_channels: int, max_octaves: int) -> None:
        self.n_channels = n_channels
        self.max_octaves = max_octaves
        keys = [[stream_key(seed, 0x6E6F, c, k) for k in range(max_octaves)] for c in range(n_channels)]
        self._keys = np.array(keys, dtype=np.uint64)
        # A per-stream lattice offset, so channels sharing a phase do not cross zero together.
        offsets = (self._keys >> np.uint64(40)).astype(np.float64) / float(1 << 24)
        self._offsets = offsets * 1000.0
        self._scales = LACUNARITY ** np.arange(max_octaves, dtype=np.float64)

    def tables(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Octave scales (K,), lattice offsets (C, K) and stream keys (C, K), for kernels that call ``_octaves``."""
        return self._scales, self._offsets, self._keys

    def sample(self, phase: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """Noise of every channel; ``phase`` (C,) in cycles, ``weights`` (C, K) >= 0."""
        return _octaves(
            np.asarray(phase, dtype=np.float64),
            self._scales,
            self._offsets,
            self._keys,
            np.asarray(weights, dtype=np.float64),
        )

    def sample_gathered(
        self,
        source: np.ndarray,
        phase_index: np.ndarray,
        params: np.ndarray,
        weight_index: np.ndarray,
        amplitude_index: np.ndarray,
    ) -> np.ndarray:
        """``params[amplitude_index] * sample(source[phase_index], params[weight_index])``, the slots
        gathered inside the kernel (float64 vectors; integer index arrays)."""
        return octaves_gathered(
            source, phase_index, params, weight_index, amplitude_index, self._scales, self._offsets, self._keys
        )


def octave_weights(octaves: float, persistence: float, max_octaves: int) -> np.ndarray:
    """Weights persistence**k for the first ``octaves`` octaves (the last may be partial)."""
    k = np.arange(max_octaves, dtype=np.float64)
    presence = np.clip(octaves - k, 0.0, 1.0)
    return presence * persistence**k
