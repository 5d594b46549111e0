"""No repetition: a long sample does not correlate with itself at lags of 10-150 s."""

from __future__ import annotations

import numpy as np
import pytest

from robot_idle.pipeline.gestures.gestures import Gestures
from robot_idle.pipeline.gestures.limits import GestureLimits
from robot_idle.pipeline.gestures.moods import load_mood_library
from robot_idle.pipeline.gestures.offsets import CHANNEL_NAMES

RATE_HZ = 10.0
DURATION_S = 900.0
LIMITS = GestureLimits(head_max_speed_rad_s=4.0)


def largest_autocorrelation(x: np.ndarray, rate_hz: float, lags_s: tuple[float, float]) -> np.ndarray:
    """Per channel: the largest normalized autocorrelation over the lags, after removing drifts slower than 0.05 Hz."""
    window = int(20.0 * rate_hz)  # a 20 s moving mean: the 0.05 Hz high-pass
    kernel = np.ones(window) / window
    padded = np.pad(x, ((window // 2, window - 1 - window // 2), (0, 0)), mode="edge")
    trend = np.stack([np.convolve(padded[:, c], kernel, mode="valid") for c in range(x.shape[1])], axis=1)
    y = x - trend
    y = y - y.mean(0)
    n = len(y)
    spectrum = np.fft.rfft(y, 2 * n, axis=0)
    acf = np.fft.irfft(spectrum * np.conj(spectrum), axis=0)[:n]
    lags = np.arange(int(lags_s[0] * rate_hz), int(lags_s[1] * rate_hz))
    unbiased = acf[lags] * (n / (n - lags))[:, None]
    return (unbiased / acf[0]).max(0)


@pytest.mark.parametrize("mood", ("alert", "bored", "calm", "curious", "nervous", "tired"))
def test_motion_does_not_repeat(mood: str) -> None:
    gestures = Gestures(load_mood_library(), mood, 17, LIMITS)
    x = np.array([gestures.sample(k / RATE_HZ, False).to_vector()[:14] for k in range(int(DURATION_S * RATE_HZ))])
    x = x[int(5 * RATE_HZ) :]  # after the fade-in
    score = largest_autocorrelation(x, RATE_HZ, (10.0, 150.0))
    assert score.max() < 0.5, dict(zip(CHANNEL_NAMES, score.round(2)))
    # The measure does see repetition: the first 10 s looped scores about 1.
    clip = np.tile(x[: int(10 * RATE_HZ)], (len(x) // int(10 * RATE_HZ), 1))
    assert largest_autocorrelation(clip, RATE_HZ, (10.0, 150.0)).min() > 0.9
