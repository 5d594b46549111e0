"""The IK's box-constrained QP (pipeline/ik/box_qp.py) against DAQP and the optimality conditions.

Random strictly convex QPs of the IK's sizes, scales and shapes (bounds on both sides of zero,
some at zero, as a joint on its limit or a speed cap gives): the compiled solver's minimum must
meet every bound exactly, satisfy the KKT conditions, and equal DAQP's with DAQP's primal
tolerance tightened (at its default, 1e-6, DAQP lets a bound crossed by less stand, so its
answer is an approximation of the same minimum).
"""

from __future__ import annotations

import daqp
import numpy as np
import pytest

from robot_idle.pipeline.ik.box_qp import box_qp

TIGHT_PRIMAL_TOLERANCE = 1e-13
ROUND_OFF = 1e-11


def _problem(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    n = int(rng.integers(4, 31))
    jacobian = rng.normal(size=(n + 6, n)) * rng.uniform(0.1, 10.0, size=n)
    hessian = jacobian.T @ jacobian + 1e-3 * np.eye(n)
    gradient = rng.normal(size=n) * 10.0 ** rng.uniform(-2, 2)
    lower = -rng.uniform(0, 1, size=n) * 10.0 ** rng.uniform(-3, 0)
    upper = rng.uniform(0, 1, size=n) * 10.0 ** rng.uniform(-3, 0)
    lower[rng.random(n) < 0.1] = 0.0  # a joint on its lower limit cannot move down
    upper[rng.random(n) < 0.1] = 0.0
    return hessian, gradient, lower, upper


def _daqp(h: np.ndarray, f: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    model = daqp.Model()
    model.settings = {"primal_tol": TIGHT_PRIMAL_TOLERANCE}
    n = f.shape[0]
    model.setup(h, f, np.zeros((0, n)), upper, lower, np.zeros(n, dtype=np.int32))
    x, _, exitflag, _ = model.solve()
    assert exitflag >= 1
    return np.asarray(x)


@pytest.mark.parametrize("seed", range(4))
def test_the_minimum_meets_the_bounds_exactly_and_equals_daqps(seed: int) -> None:
    rng = np.random.default_rng(seed)
    held_seen = 0
    for _ in range(250):
        h, f, lower, upper = _problem(rng)
        x = np.empty(f.shape[0])
        assert box_qp(h, f, lower, upper, x)
        assert np.all(x >= lower) and np.all(x <= upper)
        # KKT: on a free joint the gradient is zero; on a held one it pushes against its bound.
        g = h @ x + f
        scale = np.abs(h).max() * np.abs(x).max() + np.abs(f).max()
        at_lower, at_upper = x == lower, x == upper
        free = ~(at_lower | at_upper)
        assert np.all(np.abs(g[free]) <= ROUND_OFF * scale)
        assert np.all(g[at_lower & ~at_upper] >= -ROUND_OFF * scale)
        assert np.all(g[at_upper & ~at_lower] <= ROUND_OFF * scale)
        reference = _daqp(h, f, lower, upper)
        assert np.abs(x - reference).max() <= 1e-9 * max(np.abs(reference).max(), 1e-12)
        held_seen += int(np.count_nonzero(~free))
    assert held_seen > 100  # the problems do hold joints on their bounds


def test_an_unbounded_minimum_is_the_newton_step() -> None:
    rng = np.random.default_rng(7)
    h, f, _, _ = _problem(rng)
    n = f.shape[0]
    x = np.empty(n)
    wide = np.full(n, 1e9)
    assert box_qp(h, f, -wide, wide, x)
    np.testing.assert_allclose(x, np.linalg.solve(h, -f), rtol=1e-10, atol=1e-14)


def test_a_box_of_zero_width_holds_every_joint_still() -> None:
    rng = np.random.default_rng(3)
    h, f, _, _ = _problem(rng)
    n = f.shape[0]
    x = np.full(n, np.nan)
    assert box_qp(h, f, np.zeros(n), np.zeros(n), x)
    assert np.all(x == 0.0)
