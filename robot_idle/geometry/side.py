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
