"""How the tests hold a compiled kernel to the numpy expression it stands in for.

The tick's kernels (geometry/vectors.py and those built on it) copy the summing order of the x86-64 OpenBLAS
kernels that numpy's wheels ship, a chain of fused multiply-adds, so that a trajectory stays bit-identical to the
numpy code they replaced. On that hardware the tests ask for every bit. Another BLAS (an ARM build on a Raspberry
Pi, say) may round the last bit of a sum differently; there the same tests ask for agreement to the rounding of the
sum instead, which still catches a wrong term, sign or order of magnitude."""

from __future__ import annotations

import platform
from collections.abc import Sequence

import numpy as np

SAME_BLAS_ORDER = platform.machine().lower() in ("x86_64", "amd64")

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
