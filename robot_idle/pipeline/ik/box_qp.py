"""The IK iteration's QP, a small box-constrained one, solved exactly inside the compiled tick.

    min  1/2 x' H x + f' x    s.t.  lower <= x <= upper,    lower <= 0 <= upper

H symmetric positive definite (the damped Gauss-Newton Hessian), n = the robot's joints (10-30).
A primal active-set method from x = 0, which the box always holds (the joints start inside
their limits and their speed cap): each pass solves for the free joints with the bound ones
held, by a Cholesky factorisation of H's free block; a full step ends on that solution, one that
would cross a bound stops there and holds that joint; at a solution, the held joint whose
multiplier says the cost falls by letting it go is freed. The cost never rises, and falls at
every pass that moves, so the method ends at the QP's unique minimum, with every bound met
exactly (a held joint sits on its bound, not an ulp past it).

The solution on the final set of held joints is the same linear solve whatever path led there,
so it equals another exact solver's to round-off: DAQP's (which the solver used before) within
1e-13 relative once DAQP's primal tolerance (1e-6 by default: a bound crossed by less is let be)
is tightened (tests/test_ik_box_qp.py). On the IK's problems no bound is held in most ticks. Done
in the kernel, it costs a few microseconds instead of a call into a Python wrapper per iteration.
"""

from __future__ import annotations

import math

import numpy as np

from robot_idle.compiled import kernel

# A held joint is freed only when its multiplier is below this (in the cost's units per radian):
# round-off of a multiplier that is truly zero must not free and re-hold it. DAQP's dual tolerance.
DUAL_TOLERANCE = 1e-12
# Passes allowed per joint: each frees or holds one joint, and the IK's QPs need a few at most;
# the bound only guards against a loop that round-off could make in a degenerate problem.
PASSES_PER_JOINT = 4
FREE, AT_LOWER, AT_UPPER = 0, 1, 2


@kernel()
def _free_solution(
    h: np.ndarray, f: np.ndarray, held: np.ndarray, x: np.ndarray, free: np.ndarray, out: np.ndarray
) -> int:
    """Solve H_FF y = -(f_F + H_FB x_B) for the free joints (listed into ``free``), y into
    ``out``; returns how many are free. Cholesky, column by column, then two triangular solves."""
    n = f.shape[0]
    m = 0
    for j in range(n):
        if held[j] == FREE:
            free[m] = j
            m += 1
    chol = np.empty((m, m))
    for a in range(m):
        i = free[a]
        s = -f[i]
        for j in range(n):
            if held[j] != FREE:
                s -= h[i, j] * x[j]
        out[a] = s
    for a in range(m):
        for b in range(a + 1):
            s = h[free[a], free[b]]
            for k in range(b):
                s -= chol[a, k] * chol[b, k]
            if a == b:
                chol[a, a] = math.sqrt(s)
            else:
                chol[a, b] = s / chol[b, b]
    for a in range(m):
        s = out[a]
        for k in range(a):
            s -= chol[a, k] * out[k]
        out[a] = s / chol[a, a]
    for a in range(m - 1, -1, -1):
        s = out[a]
        for k in range(a + 1, m):
            s -= chol[k, a] * out[k]
        out[a] = s / chol[a, a]
    return m


@kernel()
def box_qp(h: np.ndarray, f: np.ndarray, lower: np.ndarray, upper: np.ndarray, x: np.ndarray) -> bool:
    """The minimum into ``x``; True when it is optimal. False only past the pass bound, with
    ``x`` then a point inside the box of lower cost than x = 0 (the cost falls at every pass)."""
    n = f.shape[0]
    held = np.zeros(n, dtype=np.int64)
    free = np.empty(n, dtype=np.int64)
    target = np.empty(n)
    for j in range(n):
        x[j] = 0.0
    for _ in range(PASSES_PER_JOINT * n + 1):
        m = _free_solution(h, f, held, x, free, target)
        # How far toward the free joints' solution before the first bound.
        fraction = 1.0
        blocking = -1
        blocking_side = FREE
        for a in range(m):
            i = free[a]
            if target[a] > upper[i]:
                reach = (upper[i] - x[i]) / (target[a] - x[i])
                if reach < fraction:
                    fraction, blocking, blocking_side = reach, i, AT_UPPER
            elif target[a] < lower[i]:
                reach = (lower[i] - x[i]) / (target[a] - x[i])
                if reach < fraction:
                    fraction, blocking, blocking_side = reach, i, AT_LOWER
        if blocking >= 0:
            for a in range(m):
                i = free[a]
                x[i] += fraction * (target[a] - x[i])
            x[blocking] = upper[blocking] if blocking_side == AT_UPPER else lower[blocking]
            held[blocking] = blocking_side
            continue
        for a in range(m):
            x[free[a]] = target[a]
        # At the solution for this set: free the held joint whose multiplier is most negative.
        worst = -1
        worst_multiplier = -DUAL_TOLERANCE
        for j in range(n):
            if held[j] == FREE:
                continue
            g = f[j]
            for k in range(n):
                g += h[j, k] * x[k]
            multiplier = g if held[j] == AT_LOWER else -g
            if multiplier < worst_multiplier:
                worst, worst_multiplier = j, multiplier
        if worst < 0:
            return True
        held[worst] = FREE
    return False
