"""The robot's own sizes a mood's lengths are given in, and their metres on one robot.

A mood that moves the pelvis 10 mm is a lot on a small robot and nothing on a big one, so the
mood files give every length as a multiple of a size of the robot it runs on, the one the
motion is bounded by (docs/moods.md, "Units"):

- leg lengths (hip to sole in the stance) for what the legs make: the pelvis rising, crouching or
  leaning as the joints turn (a joint angle moves the pelvis by the leg's length times it), a
  foot's lift;
- sole widths for what moves the weight or a foot sideways over the soles: a weight shift toward a
  foot and a shuffle's reach are kept a share of the foot's narrower side, the room the centre of
  mass and the stance have (as the settling shuffle's margins and home radius are);
- arm lengths (shoulder to hand in the stance) for the hands: an arm's swing moves the hand by the
  arm's length times the shoulder's angle.

``BodyUnits`` holds the three in metres for one robot; the mood vector (mood_vector.py) turns a
mood's lengths into that robot's metres once, where the mood meets the robot.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from robot_idle.errors import ConfigError


class Length(enum.Enum):
    """A size of the robot a mood's length is a multiple of; the value is the key's name suffix."""

    LEG = "legs"
    SOLE_WIDTH = "soles"
    ARM = "arms"


@dataclass(frozen=True)
class BodyUnits:
    """One robot's leg length, sole width and arm length, in metres."""

    leg_m: float
    sole_width_m: float
    arm_m: float

    def __post_init__(self) -> None:
        for name in ("leg_m", "sole_width_m", "arm_m"):
            value = getattr(self, name)
            if not math.isfinite(value) or value <= 0.0:
                raise ConfigError("body units", name, f"must be a finite length > 0, got {value!r}")

    def metres(self, length: Length) -> float:
        """The metres one unit of ``length`` is on this robot."""
        if length is Length.LEG:
            return self.leg_m
        if length is Length.SOLE_WIDTH:
            return self.sole_width_m
        return self.arm_m
