"""compiled.view_as: the view numba's reshape makes of a contiguous run, without its general helper."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from robot_idle.compiled import view_as


@numba.njit(cache=False)
def _views(buffer: np.ndarray, o: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    n = np.int64(3)
    return (
        view_as(buffer[o : o + 6], (2, 3)),
        buffer[o : o + 6].reshape((2, 3)),
        view_as(buffer[o : o + 24], (n, 2, 4)),
        buffer[o : o + 24].reshape((n, 2, 4)),
    )


@numba.njit(cache=False)
def _wrong(buffer: np.ndarray) -> np.ndarray:
    return view_as(buffer[:5], (2, 3))


def test_a_view_is_the_reshape_of_the_same_memory() -> None:
    buffer = np.arange(40.0)
    a, a_reshaped, b, b_reshaped = _views(buffer, 7)
    for view, reshaped in ((a, a_reshaped), (b, b_reshaped)):
        assert view.shape == reshaped.shape and view.strides == reshaped.strides
        assert np.array_equal(view, reshaped)
    b[2, 1, 3] = -1.0  # writes the buffer
    assert buffer[7 + 2 * 8 + 1 * 4 + 3] == -1.0


def test_a_shape_that_does_not_hold_the_run_raises() -> None:
    with pytest.raises(ValueError, match="shape"):
        _wrong(np.arange(10.0))
