"""The safety filter: limits with margin, per-tick speed cap, NaN/inf held."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robot_idle.errors import BackendError
from robot_idle.runtime.safety import SafetyFilter

LOWER = np.array([-1.0, 0.0, -2.0])
UPPER = np.array([1.0, 2.0, 0.5])
SPEED = np.array([5.0, 5.0, 2.0])
DT = 0.01


def make() -> SafetyFilter:
    f = SafetyFilter(LOWER, UPPER, SPEED, margin_rad=0.02)
    f.reset(np.zeros(3))
    return f


def test_clamps_to_limits_with_margin() -> None:
    f = make()
    for _ in range(200):
        r = f.filter(np.array([10.0, -10.0, 10.0]), DT)
    assert np.allclose(r.q_rad, [0.98, 0.02, 0.48])
    assert r.n_limit_clamped == 3


def test_speed_cap_per_tick() -> None:
    f = make()
    r = f.filter(np.array([0.9, 1.0, -1.0]), DT)
    assert np.allclose(r.q_rad, [0.05, 0.07, -0.02])  # joint 1 starts at its lower limit + margin
    assert r.n_speed_capped == 3


def test_the_travel_per_tick_follows_a_change_of_dt() -> None:
    f = make()
    assert np.allclose(f.filter(np.array([0.9, 1.0, -1.0]), DT).q_rad, [0.05, 0.07, -0.02])
    assert np.allclose(f.filter(np.array([0.9, 1.0, -1.0]), 2 * DT).q_rad, [0.15, 0.17, -0.06])
    assert np.allclose(f.filter(np.array([0.9, 1.0, -1.0]), DT).q_rad, [0.2, 0.22, -0.08])
    assert not f.max_speed_rad_s.flags.writeable  # the cap the travel is worked out from stays put


def test_nan_holds_last_good() -> None:
    f = make()
    good = f.filter(np.array([0.01, 0.03, 0.0]), DT).q_rad
    r = f.filter(np.array([np.nan, 0.0, 0.0]), DT)
    assert r.rejected_non_finite and np.array_equal(r.q_rad, good)
    r = f.filter(np.array([np.inf, 0.0, 0.0]), DT)
    assert r.rejected_non_finite and f.non_finite_events == 2
    r = f.filter(np.zeros(2), DT)
    assert r.rejected_non_finite


def test_reset_start_outside_limits_is_pulled_inside() -> None:
    f = SafetyFilter(LOWER, UPPER, SPEED, margin_rad=0.02)
    f.reset(np.array([5.0, -5.0, 0.0]))
    assert np.all(f.last_rad <= UPPER - 0.02) and np.all(f.last_rad >= LOWER + 0.02)


def test_use_before_reset_is_an_error() -> None:
    with pytest.raises(BackendError, match="before reset"):
        SafetyFilter(LOWER, UPPER, SPEED, margin_rad=0.02).filter(np.zeros(3), DT)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(
        st.lists(st.floats(allow_nan=True, allow_infinity=True, width=64), min_size=3, max_size=3),
        min_size=1,
        max_size=30,
    )
)
def test_any_input_stays_inside_limits_and_speed(seq: list[list[float]]) -> None:
    f = make()
    prev = f.last_rad
    for values in seq:
        q = f.filter(np.array(values), DT).q_rad
        assert np.all(np.isfinite(q))
        assert np.all(q >= LOWER + 0.02 - 1e-12) and np.all(q <= UPPER - 0.02 + 1e-12)
        assert np.all(np.abs(q - prev) <= SPEED * DT + 1e-12)
        prev = q


def test_the_compiled_filter_gives_the_numpy_formulas_floats_and_counts() -> None:
    """The filter's kernel against np.minimum(np.maximum(...)) for the limits and then the step, with
    its counts, on random targets around and far outside the limits (ties at the bounds included)."""
    rng = np.random.default_rng(7)
    f = make()
    last = f.last_rad
    lower, upper = LOWER + 0.02, UPPER - 0.02
    for k in range(3000):
        q = rng.uniform(-3.0, 3.0, 3) * rng.choice([0.01, 1.0, 100.0])
        if k % 7 == 0:
            q[rng.integers(3)] = (lower if k % 2 else upper)[0]  # exactly on a bound
        dt = float(rng.choice([DT, 0.0, 0.5]))
        clamped = np.minimum(np.maximum(q, lower), upper)
        step = SPEED * dt
        expected = np.minimum(np.maximum(clamped, last - step), last + step)
        r = f.filter(q, dt)
        assert r.q_rad.tobytes() == expected.tobytes()
        assert r.n_limit_clamped == np.count_nonzero(clamped != q)
        assert r.n_speed_capped == np.count_nonzero(expected != clamped)
        assert not r.rejected_non_finite
        last = expected
    for bad in (np.inf, -np.inf, np.nan):
        r = f.filter(np.array([0.0, bad, 0.0]), DT)
        assert r.rejected_non_finite and r.q_rad.tobytes() == last.tobytes()
