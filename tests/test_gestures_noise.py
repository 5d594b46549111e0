"""Coherent noise: bounded, seeded, smooth, and it never repeats."""

from __future__ import annotations

import numpy as np

from robot_idle.pipeline.gestures.noise import (
    LACUNARITY,
    OctaveNoise,
    gradient_noise,
    octave_weights,
    stream_key,
)


def _stream(seed: int, n: int) -> np.ndarray:
    return np.full(n, stream_key(seed, 1), dtype=np.uint64)


def test_gradient_noise_stays_in_unit_range_and_varies() -> None:
    x = np.linspace(-500.0, 500.0, 400_001)
    values = gradient_noise(x, _stream(3, x.size))
    assert np.all(np.abs(values) <= 1.0)
    assert 0.2 < values.std() < 0.4
    assert values.max() > 0.6 and values.min() < -0.6


def test_same_key_same_values_in_any_order_other_key_other_values() -> None:
    x = np.random.default_rng(0).uniform(-100, 100, 5000)
    a = gradient_noise(x, _stream(7, x.size))
    b = gradient_noise(x[::-1], _stream(7, x.size))[::-1]
    c = gradient_noise(x, _stream(8, x.size))
    np.testing.assert_array_equal(a, b)
    assert abs(np.corrcoef(a, c)[0, 1]) < 0.1


def test_noise_is_twice_differentiable() -> None:
    # Second differences scale as h^2 (a bounded second derivative): the estimate of the
    # largest curvature converges as the step halves instead of growing like 1/h.
    def max_curvature(h: float) -> float:
        x = np.arange(0.0, 200.0, h)
        v = gradient_noise(x, _stream(5, x.size))
        return float(np.abs(np.diff(v, 2)).max() / h**2)

    coarse, fine = max_curvature(1e-3), max_curvature(5e-4)
    assert abs(fine - coarse) / coarse < 0.05
    # Slope bound: two lattice contributions of slope <= |g| (1 + 1.875) each, times the scale 2.
    x = np.arange(0.0, 200.0, 1e-3)
    slope = np.abs(np.diff(gradient_noise(x, _stream(5, x.size)))).max() / 1e-3
    assert slope < 2.0 * 2.0 * 2.875


def test_noise_does_not_repeat() -> None:
    x = np.arange(0.0, 20_000.0, 0.1)
    v = gradient_noise(x, _stream(11, x.size))
    v = v - v.mean()
    spectrum = np.fft.rfft(v, 2 * v.size)
    acf = np.fft.irfft(spectrum * np.conj(spectrum))[: v.size]
    acf /= acf[0]
    assert np.abs(acf[30:2000]).max() < 0.05  # beyond 3 lattice cells, up to 200


def test_octave_weights_fade_the_last_octave() -> None:
    np.testing.assert_allclose(octave_weights(2.5, 0.5, 5), [1.0, 0.5, 0.125, 0.0, 0.0])
    np.testing.assert_allclose(octave_weights(1, 0.3, 3), [1.0, 0.0, 0.0])


def test_octave_noise_matches_direct_evaluation_for_any_phase_order() -> None:
    noise = OctaveNoise(seed=4, n_channels=3, max_octaves=4)
    weights = np.stack([octave_weights(k, 0.5, 4) for k in (1, 2.5, 4)])
    rng = np.random.default_rng(1)
    phases = np.concatenate([np.linspace(0, 30, 600), rng.uniform(-50, 50, 300)])
    got = np.array([noise.sample(np.array([p, p + 1.0, 2.0 * p]), weights) for p in phases])
    # Same sums evaluated from scratch with the module's own keys and offsets.
    keys = np.array([[stream_key(4, 0x6E6F, c, k) for k in range(4)] for c in range(3)], dtype=np.uint64)
    offsets = (keys >> np.uint64(40)).astype(np.float64) / float(1 << 24) * 1000.0
    scales = LACUNARITY ** np.arange(4)
    channel_phase = np.stack([phases, phases + 1.0, 2.0 * phases], axis=1)
    x = channel_phase[:, :, None] * scales + offsets
    direct = (gradient_noise(x, np.broadcast_to(keys, x.shape)) * weights).sum(-1) / weights.sum(1)
    np.testing.assert_allclose(got, direct, atol=1e-12)
    assert np.all(np.abs(got) <= 1.0)


def test_zero_weights_give_silence() -> None:
    noise = OctaveNoise(seed=1, n_channels=2, max_octaves=3)
    np.testing.assert_array_equal(noise.sample(np.array([1.3, 2.7]), np.zeros((2, 3))), [0.0, 0.0])
