"""GestureLimits: smooth saturation, speed caps, validation and scaling with the robot's size."""

from __future__ import annotations

import numpy as np
import pytest

from robot_idle.errors import ConfigError
from robot_idle.pipeline.gestures.arm_geometry import shoulder_to_hand_at_stance
from robot_idle.pipeline.gestures.limits import (
    GestureLimits,
    SpeedCap,
    soft_saturate,
    within_reach,
)
from robot_idle.pipeline.gestures.offsets import CHANNEL_NAMES, GestureOffsets


def test_soft_saturation_is_identity_below_the_knee_and_never_reaches_the_bound() -> None:
    bound = np.array([0.02])
    x = np.linspace(-0.1, 0.1, 200_001)
    y = np.array([soft_saturate(np.array([v]), bound)[0] for v in x[::50]])
    small = np.abs(x[::50]) <= 0.015
    np.testing.assert_array_equal(y[small], x[::50][small])
    assert np.all(np.abs(y) < 0.02)
    assert np.all(np.diff(y) >= 0)  # monotone: never folds back
    near = np.abs(x[::50]) < 0.035
    assert np.all(np.diff(y[near]) > 0)
    slope = np.diff(y) / np.diff(x[::50])
    assert np.abs(np.diff(slope)).max() < 0.01  # no kink at the knee


def test_speed_cap_limits_each_step() -> None:
    cap = SpeedCap(np.array([1.0, 10.0]))
    cap.apply(0.0, np.array([0.0, 0.0]))
    np.testing.assert_allclose(cap.apply(0.01, np.array([1.0, 0.05])), [0.01, 0.05])
    np.testing.assert_allclose(cap.apply(0.02, np.array([-1.0, 0.05])), [0.0, 0.05])


def test_limits_are_validated() -> None:
    with pytest.raises(ConfigError, match="head_max_speed_rad_s"):
        GestureLimits(head_max_speed_rad_s=0.0)
    with pytest.raises(ConfigError, match="hand_offset_max_m"):
        GestureLimits(head_max_speed_rad_s=3.0, hand_offset_max_m=float("nan"))


def test_limits_scale_with_robot_height() -> None:
    small = GestureLimits.for_robot_height(0.4, 3.0)
    big = GestureLimits.for_robot_height(1.6, 3.0)
    assert big.pelvis_offset_max_m == pytest.approx(4 * small.pelvis_offset_max_m)
    assert big.hand_max_speed_m_s == pytest.approx(2 * small.hand_max_speed_m_s)
    assert big.head_yaw_max_rad == small.head_yaw_max_rad
    assert small.bounds().shape == small.speeds().shape == (len(CHANNEL_NAMES),)


def test_offsets_are_immutable_values() -> None:
    offsets = GestureOffsets.from_vector(np.arange(17.0))
    np.testing.assert_array_equal(offsets.to_vector(), np.arange(17.0))
    with pytest.raises(ValueError):
        offsets.pelvis_pos_m[0] = 1.0
    zero = GestureOffsets.zero()
    assert zero.head_yaw_rad == 0.0 and not zero.free_foot_pos_m.any()


def test_hands_never_stretch_the_arm_beyond_the_stance() -> None:
    arm = np.array([0.018, 0.029, -0.146])  # the default robot's left shoulder-to-hand at the stance
    reach = np.linalg.norm(arm)
    rng = np.random.default_rng(0)
    for offset in rng.uniform(-0.04, 0.04, (2000, 3)):
        kept = within_reach(offset, arm)
        assert np.linalg.norm(arm + kept) <= reach + 0.0015 + 1e-12
        # The direction from the shoulder is kept: the hand slides over the sphere.
        np.testing.assert_allclose(np.cross(arm + kept, arm + offset), 0.0, atol=1e-12)
    small = np.array([0.0, 0.0, 0.01])  # raising the hand shortens the arm: left alone
    np.testing.assert_array_equal(within_reach(small, arm), small)
    # Forward from a hanging arm rises on a circle, smoothly.
    path = np.array([within_reach(np.array([x, 0.0, 0.0]), arm) for x in np.linspace(0.0, 0.03, 301)])
    assert path[-1, 2] > 0.0015
    np.testing.assert_array_equal(within_reach(np.zeros(3), arm), np.zeros(3))
    assert np.abs(np.diff(path, 2, axis=0)).max() < 1e-5


def test_shoulder_geometry_of_the_default_robot(default_robot) -> None:  # type: ignore[no-untyped-def]
    left, right = shoulder_to_hand_at_stance(default_robot)
    assert left[2] < -0.12 and left[1] > 0.0 and right[1] < 0.0  # hands hang below, each on its own side
    np.testing.assert_allclose(left, np.array(right) * [1, -1, 1], atol=1e-9)  # the robot is symmetric
    limits = GestureLimits.for_robot_height(0.44, 3.6, left, right)
    np.testing.assert_array_equal(limits.shoulder_to_hand_m()[0], left)
    with pytest.raises(ConfigError, match="left_shoulder_to_hand_m"):
        GestureLimits(3.0, left_shoulder_to_hand_m=(0.0, 0.0, 0.0))
