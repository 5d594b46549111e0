"""Seeded coherent 1-D noise: Perlin-style gradient noise, summed over octaves.

Gradients live on an integer lattice and come from an integer hash of (key, lattice
index), so the noise never repeats (the hash has a 2**64 period) and any point can be
evaluated on its own, in any order: the same key and x always give the same value.
The quintic fade 6u^5 - 15u^4 + 10u^3 (robot_idle/profiles.py) makes the noise twice continuously
differentiable. Everything is vectorised over channels with numpy.
"""

from __future__ import annotations

import numpy as np

from robot_idle.profiles import quintic_fade

_MASK64 = (1 << 64) - 1
# Octave frequency ratio. Not exactly 2, so the lattices of successive octaves never
# line up (gradient noise is zero at its lattice points; aligned zeros would beat).
LACUNARITY = 1.93
# Lattice cells per cached block of gradients.
_BLOCK = 256


def _splitmix64(z: np.ndarray) -> np.ndarray:
    """Stateless 64-bit mixer (Steele et al. 2014); uint64 arithmetic wraps by design."""
    z = z + np.uint64(0x9E3779B97F4A7C15)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


def stream_key(seed: int, *labels: int) -> int:
    """A 64-bit key for one independent noise stream, from a seed and integer labels."""
    z = np.array([seed & _MASK64], dtype=np.uint64)
    for label in labels:
        z = _splitmix64(z ^ np.uint64(label & _MASK64))
    return int(_splitmix64(z)[0])


def _gradient(keys: np.ndarray, lattice: np.ndarray) -> np.ndarray:
    """Gradient in [-1, 1) at each integer lattice point of each keyed stream."""
    h = _splitmix64(keys ^ _splitmix64(lattice.astype(np.int64).view(np.uint64)))
    return (h >> np.uint64(11)).astype(np.float64) * (2.0 / 2.0**53) - 1.0


def gradient_noise(x: np.ndarray, keys: np.ndarray) -> np.ndarray:
    """1-D gradient noise in [-1, 1] at positions ``x`` for streams ``keys`` (same shape).

    One lattice cell per unit of x: the noise has about one swing per unit.
    """
    x = np.asarray(x, dtype=np.float64)
    cell = np.floor(x)
    u = x - cell
    fade = quintic_fade(u)
    g0 = _gradient(keys, cell)
    g1 = _gradient(keys, cell + 1.0)
    # Each lattice point contributes g * (distance); the blend peaks at 0.5, scaled to 1.
    return 2.0 * (g0 * u + fade * (g1 * (u - 1.0) - g0 * u))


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

        # Gradients are hashed a block of lattice cells at a time per stream and looked up
        # from the table; a stream whose phase leaves its block gets the next block.
        self._rows = np.arange(self._keys.size).reshape(self._keys.shape)
        self._base = np.full(self._keys.shape, np.iinfo(np.int64).min // 2, dtype=np.int64)
        self._table = np.zeros((self._keys.size, _BLOCK + 1))
        # Flat lookups (a view of the table, and each stream's row start in it): one take per
        # lattice end instead of a two-array fancy index; the same values.
        self._flat_table = self._table.reshape(-1)
        self._row_start = self._rows * (_BLOCK + 1)

    def _refill(self, stale: np.ndarray, cell: np.ndarray) -> None:
        for row in self._rows[stale]:
            index = np.unravel_index(row, self._keys.shape)
            base = int(cell[index])
            lattice = np.arange(base, base + _BLOCK + 1, dtype=np.float64)
            self._table[row] = _gradient(np.full(_BLOCK + 1, self._keys[index], dtype=np.uint64), lattice)
            self._base[index] = base

    def sample(self, phase: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """Noise of every channel; ``phase`` (C,) in cycles, ``weights`` (C, K) >= 0."""
        x = np.asarray(phase, dtype=np.float64)[:, None] * self._scales + self._offsets
        cell = np.floor(x)
        offset = cell.astype(np.int64) - self._base
        # Negative offsets wrap to huge unsigned ones: one comparison finds both ends of the block
        # (count_nonzero: a reduction without the .any() wrapper's cost).
        if np.count_nonzero(offset.view(np.uint64) >= _BLOCK):
            self._refill((offset < 0) | (offset >= _BLOCK), cell)
            offset = cell.astype(np.int64) - self._base
        flat = self._row_start + offset
        g0 = self._flat_table.take(flat)
        g1 = self._flat_table[1:].take(flat)  # the next lattice point's gradient
        u = x - cell
        fade = quintic_fade(u)
        g0u = g0 * u  # the same product the formula uses twice
        values = 2.0 * (g0u + fade * (g1 * (u - 1.0) - g0u))
        total = weights.sum(axis=1)
        if np.count_nonzero(total > 0.0) == len(total):  # the usual case; a channel with no weight at all is silent
            return (values * weights).sum(axis=1) / total
        safe_total = np.where(total > 0.0, total, 1.0)
        return np.where(total > 0.0, (values * weights).sum(axis=1) / safe_total, 0.0)


def octave_weights(octaves: float, persistence: float, max_octaves: int) -> np.ndarray:
    """Weights persistence**k for the first ``octaves`` octaves (the last may be partial)."""
    k = np.arange(max_octaves, dtype=np.float64)
    presence = np.clip(octaves - k, 0.0, 1.0)
    return presence * persistence**k
