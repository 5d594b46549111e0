"""Compiled kernels: numba's ``njit``, cached on disk wherever a cache can be written.

numba compiles a kernel at its first call (about 20 s of CPU for the whole tick's kernels on a
fresh install; robot_idle/runtime/dry_tick.py makes that happen before the servos are powered)
and, with ``cache=True``, keeps the machine code on disk: in ``NUMBA_CACHE_DIR`` when it is set,
else beside the source (``__pycache__``), else in the user's cache directory. Where none of these
can be written (a read-only install run by an account without a writable home) numba refuses
``cache=True`` at import; there the kernels are compiled without a cache, at every start, and
one note says so and how to keep them.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any, Literal, TypeVar, cast

import numba

F = TypeVar("F", bound=Callable[..., Any])

# numba's refusal when no cache directory can be written (numba.core.caching, "cannot cache function ...").
_NO_CACHE_LOCATION = "no locator available"
_noted = False


def kernel(*, inline: Literal["never", "always"] = "never") -> Callable[[F], F]:
    """``numba.njit`` in nopython mode, cached on disk if possible; ``inline="always"`` for small
    helpers the calling kernels take in whole."""

    def compile_lazily(function: F) -> F:
        try:
            return cast(F, numba.njit(cache=True, inline=inline)(function))
        except RuntimeError as exc:
            if _NO_CACHE_LOCATION not in str(exc):
                raise
            _note_no_cache(function)
            return cast(F, numba.njit(cache=False, inline=inline)(function))

    return compile_lazily


def _note_no_cache(function: Callable[..., Any]) -> None:
    global _noted
    if _noted:
        return
    _noted = True
    print(
        f"robot_idle: no writable cache directory for the compiled kernels (beside {function.__code__.co_filename}, "
        "nor the user's cache directory): they compile at every start, before the servos are powered (about 20 s "
        "of CPU); set NUMBA_CACHE_DIR to a writable directory to keep them",
        file=sys.stderr,
        flush=True,
    )
