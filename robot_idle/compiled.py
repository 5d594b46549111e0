"""Compiled kernels: numba's ``njit``, cached on disk wherever a cache can be written.

numba compiles a kernel at its first call (about 20 s of CPU for the whole tick's kernels on a
fresh install; robot_idle/runtime/dry_tick.py makes that happen before the servos are powered)
and, with ``cache=True``, keeps the machine code on disk. numba takes a cached kernel as good while
the file that defines it is unchanged, so a kernel whose callee (or a constant it reads) changed in
another file ran its old machine code: a ``git pull`` or an edit could run yesterday's arithmetic
with nothing said. So the cache lives in a directory named by a digest of every source file of the
package (``kernels-<digest>``): in ``NUMBA_CACHE_DIR`` when it is set, else beside the package
(``robot_idle/__pycache__``), else in the user's cache directory; any change of the sources starts
an empty one (the next start compiles everything again), and older ones beyond the last few are
removed. Where none of these can be written (a read-only install run by an account without a
writable home) numba refuses ``cache=True`` at import; there the kernels are compiled without a
cache, at every start, and one note says so and how to keep them.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, Literal, TypeVar, cast

import numba
import numba.core.config
import numpy as np
from numba import types
from numba.core import cgutils
from numba.core.imputils import impl_ret_borrowed
from numba.extending import intrinsic
from numba.np.arrayobj import make_array, populate_array

F = TypeVar("F", bound=Callable[..., Any])

# numba's refusal when no cache directory can be written (numba.core.caching, "cannot cache function ...").
_NO_CACHE_LOCATION = "no locator available"
_noted = False

PACKAGE = Path(__file__).resolve().parent
CACHE_PREFIX = "kernels-"
KEEP_OLD_CACHES = 2  # another version's, switched back to (a second checkout, a branch) without a recompile


def sources_digest(package: Path = PACKAGE) -> str:
    """A digest of every Python source of the package, by path and content (a few milliseconds)."""
    h = hashlib.sha256()
    for path in sorted(package.rglob("*.py")):
        h.update(path.relative_to(package).as_posix().encode())
        h.update(b"\0")
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def _writable(directory: Path) -> bool:
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return os.access(directory, os.W_OK | os.X_OK)


def _prune(parent: Path, keep: Path) -> None:
    """Remove the oldest sibling caches but the newest KEEP_OLD_CACHES (another version's kernels)."""
    others = [d for d in parent.glob(CACHE_PREFIX + "*") if d.is_dir() and d != keep]
    others.sort(key=lambda d: d.stat().st_mtime, reverse=True)
    for stale in others[KEEP_OLD_CACHES:]:
        # Best effort: another process of that version may still be removing or writing it.
        shutil.rmtree(stale, ignore_errors=True)


def choose_cache_dir(digest: str, environ: dict[str, str] | os._Environ[str] = os.environ) -> Path | None:
    """Where this version's kernels are cached: the first writable of NUMBA_CACHE_DIR, the package's
    __pycache__ and the user's cache directory, each in a directory of its own for ``digest``."""
    parents = []
    if environ.get("NUMBA_CACHE_DIR"):
        parents.append(Path(environ["NUMBA_CACHE_DIR"]))
    parents.append(PACKAGE / "__pycache__")
    home = os.path.expanduser("~")
    user_cache = environ.get("XDG_CACHE_HOME") or (os.path.join(home, ".cache") if os.path.isabs(home) else "")
    if user_cache:
        parents.append(Path(user_cache) / "robot_idle")
    for parent in parents:
        directory = parent / (CACHE_PREFIX + digest)
        if _writable(directory):
            _prune(parent, directory)
            return directory
    return None


def _use_versioned_cache() -> None:
    directory = choose_cache_dir(sources_digest())
    if directory is not None:
        # What NUMBA_CACHE_DIR sets; numba reads it as each kernel is made.
        numba.core.config.CACHE_DIR = str(directory)  # type: ignore[attr-defined]  # set at numba's import


_use_versioned_cache()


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


@intrinsic
def _view_as(typingctx: Any, flat: Any, shape: Any) -> Any:
    """``flat[...].reshape(shape)`` inside a kernel, for a 1-D C-contiguous ``flat``: the same view
    (C order, ``flat``'s memory), ValueError unless ``shape`` holds exactly its elements.

    numba's reshape goes through a general helper that costs about 30 ns a call; the IK's and the
    estimator's kernels make some fifty views of their packed buffers a tick, each of a
    contiguous run, which need only their shape and strides: about 2 ns each here."""
    if not (isinstance(flat, types.Array) and flat.ndim == 1 and flat.layout == "C"):
        return None
    if not isinstance(shape, types.BaseTuple):
        return None
    dim_types: tuple[Any, ...] = tuple(cast(Any, shape))
    if not all(isinstance(d, types.Integer) for d in dim_types):
        return None
    ndim = len(dim_types)
    result = types.Array(flat.dtype, ndim, "C")

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        source = make_array(signature.args[0])(context, builder, args[0])
        dims = [
            context.cast(builder, d, t, types.intp)
            for d, t in zip(cgutils.unpack_tuple(builder, args[1], ndim), dim_types)
        ]
        size = context.get_constant(types.intp, 1)
        for d in dims:
            size = builder.mul(size, d)
        (n_items,) = cgutils.unpack_tuple(builder, source.shape, 1)
        with cgutils.if_unlikely(builder, builder.icmp_signed("!=", size, n_items)):
            context.call_conv.return_user_exc(builder, ValueError, ("a view's shape must hold its buffer's elements",))
        strides = [source.itemsize] * ndim
        for i in range(ndim - 2, -1, -1):
            strides[i] = builder.mul(strides[i + 1], dims[i + 1])
        view = make_array(result)(context, builder)
        populate_array(
            view,
            data=source.data,
            shape=cgutils.pack_array(builder, dims),
            strides=cgutils.pack_array(builder, strides),
            itemsize=source.itemsize,
            meminfo=source.meminfo,
            parent=source.parent,
        )
        return impl_ret_borrowed(context, builder, result, view._getvalue())

    return result(flat, shape), codegen


# As the kernels call it (numba supplies the typing context).
view_as = cast(Callable[[np.ndarray, tuple[int, ...]], np.ndarray], _view_as)
