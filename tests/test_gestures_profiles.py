"""Smooth profiles and the parameter blend they build."""

from __future__ import annotations

import numpy as np
import pytest

from robot_idle.pipeline.gestures.blending import ParamBlend
from robot_idle.profiles import (
    Quintic,
    bump,
    cruise_step,
    min_jerk_duration_s,
    paced_duration_s,
    quintic_fade,
    smootherstep,
    smootherstep_array,
    smootherstep_integral,
    smootherstep_integral_array,
)


def test_quintic_meets_its_boundary_conditions() -> None:
    p0, v0, a0, p1 = np.array([0.1, -0.2]), np.array([0.5, 0.0]), np.array([-1.0, 3.0]), np.array([-0.3, 0.4])
    q = Quintic.between(2.0, 0.8, p0, p1, v0, a0)
    np.testing.assert_allclose(q.position(2.0), p0)
    np.testing.assert_allclose(q.velocity(2.0), v0)
    np.testing.assert_allclose(q.acceleration(2.0), a0)
    np.testing.assert_allclose(q.position(2.8), p1, atol=1e-12)
    np.testing.assert_allclose(q.velocity(2.8 - 1e-9), 0.0, atol=1e-6)
    np.testing.assert_allclose(q.acceleration(2.8 - 1e-9), 0.0, atol=1e-5)
    np.testing.assert_allclose(q.position(10.0), p1, atol=1e-12)
    # Velocity and acceleration are the derivatives of position.
    t, h = 2.37, 1e-6
    np.testing.assert_allclose((q.position(t + h) - q.position(t - h)) / (2 * h), q.velocity(t), rtol=1e-5)
    np.testing.assert_allclose((q.velocity(t + h) - q.velocity(t - h)) / (2 * h), q.acceleration(t), rtol=1e-5)


def test_rest_to_rest_quintic_peaks_where_min_jerk_duration_says() -> None:
    duration = min_jerk_duration_s(0.6, peak_speed=3.0, shortest_s=0.05)
    q = Quintic.between(0.0, duration, np.zeros(1), np.array([0.6]))
    speeds = [abs(q.velocity(t)[0]) for t in np.linspace(0.0, duration, 2001)]
    assert max(speeds) == pytest.approx(3.0, rel=1e-4)
    assert min_jerk_duration_s(0.001, 3.0, 0.12) == 0.12


def test_paced_duration_slows_a_move_longer_than_the_mood_makes() -> None:
    assert paced_duration_s(np.array([0.01]), np.array([0.02]), 1.0, drawn_s=1.2) == 1.2
    assert paced_duration_s(np.array([0.04]), np.array([0.02]), 1.0, drawn_s=1.2) == pytest.approx(2.0)
    assert paced_duration_s(np.array([0.04]), np.array([0.0]), 1.0, drawn_s=1.2) == 1.2


def test_bump_and_smootherstep_integral() -> None:
    assert bump(0.5) == pytest.approx(1.0)
    assert bump(0.0) == bump(1.0) == bump(-1.0) == 0.0
    u = np.linspace(0.0, 1.0, 100_001)
    s = u**3 * (u * (u * 6 - 15) + 10)
    assert smootherstep_integral(1.0) == pytest.approx(np.trapezoid(s, u), abs=1e-9)
    assert smootherstep_integral(3.0) == pytest.approx(2.5)


def test_the_array_and_float_profiles_are_the_same_polynomial() -> None:
    # Gradient noise and the parameter blend use the array forms, swings and bring-up the float ones:
    # they must agree bit for bit, and with 6u^5 - 15u^4 + 10u^3 written out, to rounding (the expanded form cancels to ~5e-15).
    u = np.concatenate([np.linspace(-0.5, 1.5, 4001), np.random.default_rng(3).random(4000)])
    scalar = np.array([smootherstep(float(x)) for x in u])
    assert np.array_equal(smootherstep_array(u), scalar)
    inside = np.clip(u, 0.0, 1.0)
    np.testing.assert_allclose(scalar, 6 * inside**5 - 15 * inside**4 + 10 * inside**3, rtol=0, atol=1e-14)
    assert np.array_equal(quintic_fade(inside), scalar)
    assert smootherstep(-1.0) == 0.0 and smootherstep(2.0) == 1.0
    integral = np.array([smootherstep_integral(float(x)) for x in np.abs(u)])
    # Bit for bit too: u^4 is multiplied out (numpy's array u**4 rounds apart from Python's libm pow on AVX-512).
    assert np.array_equal(smootherstep_integral_array(np.abs(u)), integral)


def test_param_blend_value_and_exact_integral() -> None:
    blend = ParamBlend(np.array([1.0, 2.0]), t0_s=0.0)
    blend.retarget(np.array([3.0, 0.0]), t_s=1.0, durations_s=np.array([2.0, 0.5]))
    ts = np.linspace(0.0, 5.0, 50_001)
    values = np.array([blend.value(t) for t in ts])
    np.testing.assert_allclose(values[0], [1.0, 2.0])
    np.testing.assert_allclose(values[-1], [3.0, 0.0])
    numeric = np.trapezoid(values, ts, axis=0)
    np.testing.assert_allclose(blend.integral(5.0), numeric, rtol=1e-6)
    assert blend.integral_of(0, 5.0) == pytest.approx(numeric[0], rel=1e-6)
    # A retarget mid-blend starts from the present value: no jump.
    mid = blend.value(1.7)
    blend.retarget(np.array([0.0, 0.0]), t_s=1.7, durations_s=1.0)
    np.testing.assert_allclose(blend.value(1.7), mid)


@pytest.mark.parametrize("ramp", [0.1, 0.2, 0.5])
def test_cruise_step_cruises_at_its_peak_speed_and_starts_and_stops_at_rest(ramp: float) -> None:
    u = np.linspace(0.0, 1.0, 20001)
    y = np.array([cruise_step(float(x), ramp) for x in u])
    speed = np.gradient(y, u)
    assert y[0] == 0.0 and y[-1] == pytest.approx(1.0, abs=1e-12)
    assert cruise_step(-0.5, ramp) == 0.0 and cruise_step(1.5, ramp) == 1.0
    assert np.all(np.diff(y) >= 0.0)
    assert np.max(speed) == pytest.approx(1.0 / (1.0 - ramp), rel=1e-3)  # smootherstep's is 1.875
    assert speed[0] == pytest.approx(0.0, abs=1e-3) and speed[-1] == pytest.approx(0.0, abs=1e-3)
    assert np.max(np.abs(np.diff(speed))) < 0.01  # the speed has no jumps (finite acceleration)
    middle = (u > ramp + 0.01) & (u < 1.0 - ramp - 0.01)
    assert np.allclose(speed[middle], 1.0 / (1.0 - ramp), rtol=1e-6)
    assert np.allclose(y + y[::-1], 1.0, atol=1e-12)  # symmetric: speeds up as it slows down
