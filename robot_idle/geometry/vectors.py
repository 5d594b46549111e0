"""Small-vector arithmetic at the cost of the arithmetic, with numpy's own rounding.

The control stage works on 2- and 3-vectors many times a tick, where numpy's per-call checks cost
more than the sums. These give the same floats as the numpy calls they stand for (so trajectories
do not change), only without the wrapper: ``np.linalg.norm`` of a 1-D float array is
``sqrt(x.dot(x))`` (its own fast path), and ``x.dot(y)`` of two 2-vectors is BLAS's fused
multiply-add ``fma(x1, y1, x0 * y0)`` (as OpenBLAS's SkylakeX kernels sum, which numpy's wheels pick on AVX-512
x86-64 hosts; elsewhere OpenBLAS may add plain products, and the tests hold the kernels to numpy bit for bit
where this host's numpy sums as they do and to the sum's rounding elsewhere, tests/rounding_support.py).

Not the plain ``x0 * y0 + x1 * y1``: the fused multiply-add rounds once where the plain sum rounds
twice, which differs on about one pair in four here, and one ulp is another trajectory.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, cast

import numpy as np
from numba import types
from numba.extending import intrinsic

from robot_idle.compiled import kernel


def norm(v: np.ndarray) -> float:
    """``float(np.linalg.norm(v))`` for a 1-D float array, bit for bit (numpy's fast path: sqrt(v . v))."""
    return math.sqrt(v.dot(v))


def _fma_typed(typingctx: Any, a: Any, b: Any, c: Any) -> Any:
    signature = types.float64(types.float64, types.float64, types.float64)

    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        return builder.fma(*args)

    return signature, codegen


# a * b + c rounded once (LLVM's fma: the processor's instruction, or libm's exact fma without one); callable
# inside kernels only.
_fma = cast(Callable[[float, float, float], float], intrinsic(_fma_typed))


@kernel()
def dot2(ax: float, ay: float, bx: float, by: float) -> float:
    """``float(np.array([ax, ay]) @ np.array([bx, by]))`` bit for bit, from floats (no arrays made)."""
    return _fma(ay, by, ax * bx)


@kernel()
def dot3(a: np.ndarray, b: np.ndarray) -> float:
    """``float(a @ b)`` for two 3-vectors (views or strided columns too), bit for bit: OpenBLAS's ddot sums
    ``dot = fma(a_i, b_i, dot)`` in order, its first product rounded alone."""
    return _fma(a[2], b[2], _fma(a[1], b[1], a[0] * b[0]))


@kernel(inline="always")
def matvec3_into(m: np.ndarray, v: np.ndarray, out: np.ndarray) -> None:
    """``out[:] = m @ v`` for a 3x3 matrix and a 3-vector, bit for bit: OpenBLAS's gemv kernel for this shape
    starts each row from its middle product, then fuses the first and the last (as numpy's OpenBLAS does on
    AVX-512 hosts: tests/rounding_support.py)."""
    for i in range(3):
        out[i] = _fma(m[i, 2], v[2], _fma(m[i, 0], v[0], m[i, 1] * v[1]))
