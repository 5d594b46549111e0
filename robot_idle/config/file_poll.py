"""Cheap change detection for live tuning: stat a set of files at most every so often.

Called from the loop thread every tick; at most every ``interval_s`` of wall time it
stats the files and says whether anything changed since the last look. No file is read here.

A file's state is its modification time, size, inode and change time: a save that replaces the
file changes the inode; an in-place save of the same size whose modification time is put back
(``cp -p``, ``rsync -t``, ``touch -r``, an unpacked archive) changes only the change time, which
the kernel sets on every write and no call can set back.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterable
from pathlib import Path

POLL_INTERVAL_S = 0.25

_FileState = tuple[str, int, int, int, int]


class FilePoll:
    def __init__(self, paths: Callable[[], Iterable[Path]], interval_s: float = POLL_INTERVAL_S) -> None:
        self._paths = paths
        self._interval_s = interval_s
        self._seen = self._states()
        self._last_s = -float("inf")

    def _states(self) -> tuple[_FileState, ...]:
        states: list[_FileState] = []
        for path in self._paths():
            try:
                st = os.stat(path)
            except FileNotFoundError:
                continue  # removed since the listing: simply gone from the set
            states.append((str(path), st.st_mtime_ns, st.st_size, st.st_ino, st.st_ctime_ns))
        return tuple(states)

    def changed(self, now_s: float | None = None) -> bool:
        """True once per change. ``now_s``: wall-clock seconds (default ``time.monotonic()``),
        since edits happen in real time even when a simulation runs faster or slower."""
        now = time.monotonic() if now_s is None else now_s
        if now - self._last_s < self._interval_s:
            return False
        self._last_s = now
        states = self._states()
        if states == self._seen:
            return False
        self._seen = states
        return True
