"""The status margin a read waits in silence, set by the silences the replies really took.

A fixed margin has to choose between two hosts. On a quiet one the replies follow the request
within a latency timer, and a margin of a few ms (``bus.status_timeout_ms``, the floor) is what
a lost reply should cost. On a loaded one (the bus's own USB stack, or a servo emulator on the
same cores) they come 5-20 ms late in bursts, and a 4 ms margin calls them missing: five in a
row stop a robot that was fine (the 10-minute soak under load stopped in 17 / 34 s at 4 ms, and
ran its 600 s at a fixed 25 ms, paying 25 ms for every lost reply at any load).

So the margin follows what is measured: each silence that ended with bytes (before the first
reply, between replies) and each reply that came after its read gave up (the silence from the
last byte to where it was found, its upper bound) is a sample; the margin is ``HEADROOM`` times
the longest sample of the last ``WINDOW_S`` seconds, never below the file's
``status_timeout_ms`` nor above its ``status_timeout_max_ms``. A quiet host stays at the floor;
a burst of late replies raises it for the window's length, then it falls back. Safety is as
before: a read still waits at most the ceiling, a servo that does not answer is still missing
(five in a row still stop the robot), every request still feeds the servos' watchdog.
"""

from __future__ import annotations

import bisect
import collections
import math

#: The margin is this many times the longest silence measured: the next burst may run longer.
HEADROOM = 1.5
#: How long a long silence keeps the margin up (a host's load comes and goes over seconds).
WINDOW_S = 10.0
#: The window is kept as the longest silence of each of this many slices of it.
_SLICES = 10
#: Upper edges (ms) of the bins the measured silences are counted in, for the report (the last bin: longer).
SILENCE_BINS_MS = (1.0, 2.0, 4.0, 8.0, 16.0, 25.0, 50.0)


class ReplyMargin:
    """The margin from the silences of the last ``WINDOW_S`` seconds, between a floor and a ceiling."""

    def __init__(self, floor_ms: float, ceiling_ms: float) -> None:
        if not 0.0 < floor_ms <= ceiling_ms:
            raise ValueError(f"a status margin needs 0 < floor <= ceiling, got {floor_ms} and {ceiling_ms} ms")
        self.floor_ms = float(floor_ms)
        self.ceiling_ms = float(ceiling_ms)
        self._slice_ms = 1000.0 * WINDOW_S / _SLICES
        #: (slice number, the longest silence in it), oldest first.
        self._slices: collections.deque[tuple[int, float]] = collections.deque()
        self._current_ms = self.floor_ms
        #: The highest margin any read was given (for the report).
        self.highest_ms = self.floor_ms
        #: How many measured silences fell in each bin of ``SILENCE_BINS_MS`` (and past the last).
        self.silence_counts = [0] * (len(SILENCE_BINS_MS) + 1)

    def observe(self, silence_ms: float, now_ms: float) -> None:
        """A silence the line kept before bytes came (or before a late reply was found), at ``now_ms``.
        Counted whatever its length; one longer than twice the ceiling is no reply the margin could
        have waited for, and leaves the margin as it is."""
        if not silence_ms > 0.0 or math.isinf(silence_ms):
            return
        self.silence_counts[bisect.bisect_left(SILENCE_BINS_MS, silence_ms)] += 1
        if silence_ms > 2.0 * self.ceiling_ms:
            return
        number = int(now_ms // self._slice_ms)
        slices = self._slices
        if slices and slices[-1][0] == number:
            if silence_ms <= slices[-1][1]:
                return
            slices[-1] = (number, silence_ms)
        else:
            slices.append((number, silence_ms))
        self._update(number)

    def margin_ms(self, now_ms: float) -> float:
        """The silence a read that starts at ``now_ms`` waits for its next byte."""
        slices = self._slices
        if slices and slices[0][0] <= now_ms // self._slice_ms - _SLICES:
            self._update(int(now_ms // self._slice_ms))
        return self._current_ms

    def _update(self, number: int) -> None:
        slices = self._slices
        while slices and slices[0][0] <= number - _SLICES:
            slices.popleft()
        longest = max((silence for _, silence in slices), default=0.0)
        self._current_ms = min(self.ceiling_ms, max(self.floor_ms, HEADROOM * longest))
        self.highest_ms = max(self.highest_ms, self._current_ms)


def silence_histogram(counts: list[int]) -> dict[str, int]:
    """The silence counts by bin, named by their range in ms ("<1", "1-2", ..., ">50")."""
    edges = ("0",) + tuple(f"{edge:g}" for edge in SILENCE_BINS_MS)
    names = [f"<{edges[1]}"] + [f"{edges[k]}-{edges[k + 1]}" for k in range(1, len(SILENCE_BINS_MS))]
    names.append(f">{edges[-1]}")
    return dict(zip(names, counts))
