"""The walking gait's state machine: its modes and where it is in them (walk.py drives it).

    STAND --(a command)---------------------------------------------> START
    START --(a period, the capture point onto the first stance foot)-> STEP
    STEP --(a period: the next step, or both feet together at rest)--> STEP | STOP
    STEP --(a push puts the capture point past the stance sole's outer edge, the other foot up)--> CATCH
    CATCH --(the free foot set down wide)---------------------------> CAUGHT
    CAUGHT --(the body onto the wide base)----------------------------> START (on the landed foot)
    STOP --(a command)----------------------------------------------> STEP
    STOP | CAUGHT --(at rest, no command)------------------------------> STAND

The catch's two modes (walk_catch_mode.py) stop the gait's clock: ``step_start_s`` moves on with the time.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from robot_idle.geometry.side import Side


class GaitMode(enum.Enum):
    STAND = "stand"
    START = "start"  # both feet down, the capture point moving onto the first stance foot
    STEP = "step"
    STOP = "stop"  # both feet down after the last step, coming to rest
    CATCH = "catch"  # a sideways push: the free foot held out wide, then set down (walk_catch_mode.py)
    CAUGHT = "caught"  # both feet down after a catch, the body coming onto the wide base


@dataclass(frozen=True)
class GaitStatus:
    mode: GaitMode
    stance: Side
    step_start_s: float
    steps: int


CATCH_MODES = (GaitMode.CATCH, GaitMode.CAUGHT)  # the pelvis crouches (walk_catch.py)
