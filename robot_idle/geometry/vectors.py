"""Small-vector arithmetic at the cost of the arithmetic, with numpy's own rounding.

The control stage works on 2- and 3-vectors many times a tick, where numpy's per-call checks cost
more than the sums. These give the same floats as the numpy calls they stand for (so trajectories
do not change), only without the wrapper: ``np.linalg.norm`` of a 1-D float array is
``sqrt(x.dot(x))`` (its own fast path), ``x.dot(x)`` the same BLAS sum.

Not the plain ``sqrt(x[0] * x[0] + x[1] * x[1])``: BLAS fuses the multiply-adds, which rounds differently
on about one vector in twelve here, and one ulp is another trajectory.
"""

from __future__ import annotations

import math

import numpy as np


def norm(v: np.ndarray) -> float:
    """``float(np.linalg.norm(v))`` for a 1-D float array, bit for bit (numpy's fast path: sqrt(v . v))."""
    return math.sqrt(v.dot(v))
