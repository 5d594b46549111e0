"""Side: left or right, for feet, hands and anything else that comes in a pair."""

from __future__ import annotations

import enum
from functools import cached_property


class Side(enum.Enum):
    LEFT = "left"
    RIGHT = "right"

    # Enum hashes by name in Python code (~0.5 us), and sides key dicts all through the tick
    # (dozens of lookups a tick). Members are singletons compared by identity, so the identity
    # hash is consistent; it is computed in C. (Set order was never fixed: names hash randomly
    # per process too.)
    __hash__ = object.__hash__

    # Cached on the member (a plain attribute read after the first, not a property call): asked a dozen times a tick.
    @cached_property
    def other(self) -> Side:
        return Side.RIGHT if self is Side.LEFT else Side.LEFT


# The members as module globals, for the tick's paths: on Python 3.10 and 3.11 (Raspberry Pi OS's) every read of an
# enum class's attribute, Side.LEFT, goes through the slot hook EnumType.__getattr__ puts on the class (about 0.18 us
# here, a global about 0.01 us; 3.12 has no such hook). The controller's quiet tick made some thirty such reads.
LEFT = Side.LEFT
RIGHT = Side.RIGHT
