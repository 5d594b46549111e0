"""Python's cyclic garbage collector kept off the objects a run is built from.

A full (generation 2) collection walks every tracked object with the GIL held, so every thread
of the process waits for it: the watchdog feeder as much as the loop. The modules, models and
controllers a run loads are about 250 thousand objects; one walk of them stalled the process for
180-530 ms on a busy two-core host, past the servos' 100 ms bus watchdog (which stopped them).
Frozen once they are built, they are out of the collector's sight; what a run allocates later
is collected as before (a cycle left at the freeze is kept: it is built once, not per tick).
"""

from __future__ import annotations

import gc


def freeze_long_lived() -> None:
    """Move every object alive now out of the collector's generations (cheap: no walk of them)."""
    gc.freeze()
