"""How the tests hold a compiled kernel to the numpy expression it stands in for.

The tick's kernels (geometry/vectors.py and those built on it) copy the summing order of the OpenBLAS kernels that
numpy's wheels pick on AVX-512 x86-64 hosts (SkylakeX's ddot: a chain of fused multiply-adds), so that a trajectory
stays bit-identical there to the numpy code it replaced, and the tests ask for every bit. OpenBLAS picks its kernel
by the CPU at run time, and others sum otherwise: on an AVX2 AMD EPYC host it takes Haswell's, whose ddot adds
plain products, and an ARM build on a Raspberry Pi may differ again. There the same tests ask for agreement to the
rounding of the sum instead, which still catches a wrong term, sign or order of magnitude. Which case holds is
measured on this host's numpy (random vectors against exact fused sums), not guessed from the machine's name."""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction

import numpy as np


def _fma(a: float, b: float, c: float) -> float:
    """a * b + c rounded once (exact rationals, then one correctly rounded division)."""
    return float(Fraction(a) * Fraction(b) + Fraction(c))


def _numpy_sums_as_the_kernels() -> bool:
    """Whether this host's numpy dot and 3x3 gemv give the kernels' fused orders (geometry/vectors.py) on every
    one of a few hundred random inputs: dot = fma(a_i, b_i, dot) from the first product rounded alone, and each
    gemv row from its middle product, then the first and the last fused."""
    rng = np.random.default_rng(0)
    for _ in range(300):
        a, b, m = rng.normal(size=3), rng.normal(size=3), rng.normal(size=(3, 3))
        if float(a[:2] @ b[:2]) != _fma(a[1], b[1], a[0] * b[0]):
            return False
        if float(a @ b) != _fma(a[2], b[2], _fma(a[1], b[1], a[0] * b[0])):
            return False
        row = m @ a
        if any(row[i] != _fma(m[i, 2], a[2], _fma(m[i, 0], a[0], m[i, 1] * a[1])) for i in range(3)):
            return False
    return True


SAME_BLAS_ORDER = _numpy_sums_as_the_kernels()

# A few roundings of the largest term: a 3-term sum of products, a square root, a division.
_ROUNDINGS = 8.0 * float(np.finfo(float).eps)


def assert_rounds_as_numpy(ours: float | Sequence[float], numpys: float | Sequence[float], scale: float) -> None:
    """``ours`` equals ``numpys`` bit for bit here, or within the rounding of ``scale`` (the sum's largest term
    or the result's size) on hardware whose BLAS sums otherwise."""
    a, b = np.atleast_1d(np.asarray(ours, dtype=float)), np.atleast_1d(np.asarray(numpys, dtype=float))
    if SAME_BLAS_ORDER:
        assert a.tobytes() == b.tobytes(), (a, b)
    else:
        assert np.all(np.abs(a - b) <= _ROUNDINGS * max(abs(scale), float(np.max(np.abs(b))))), (a, b)
