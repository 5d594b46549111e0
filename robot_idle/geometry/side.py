"""Side: left or right, for feet, hands and anything else that comes in a pair."""

from __future__ import annotations

import enum


class Side(enum.Enum):
    LEFT = "left"
    RIGHT = "right"

    @property
    def other(self) -> Side:
        return Side.RIGHT if self is Side.LEFT else Side.LEFT
