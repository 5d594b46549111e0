"""Behaviours: what the robot does each tick, from what it senses to joint targets.

A behaviour is ``cycle(measured, dt) -> joint targets``. It never talks to a backend;
the loop does. ``HoldStance`` holds the nominal stance (the position-hold baseline every
controller is measured against).
"""

from __future__ import annotations

import abc

import numpy as np

from robot_idle.robot.model import RobotModel
from robot_idle.runtime.measured import Measured
from robot_idle.runtime.timing import StageTimer


class Behaviour(abc.ABC):
    """Turns a tick's measurements into joint position targets (radians, joint order)."""

    @abc.abstractmethod
    def reset(self, measured: Measured) -> None:
        """Called once before the first tick with the robot's present state."""

    @abc.abstractmethod
    def cycle(self, measured: Measured, dt_s: float, timer: StageTimer) -> np.ndarray:
        """Joint targets for this tick; stages time themselves with ``timer.stage(name)``."""

    def poll_config(self) -> None:
        """Re-read live-tunable files if they changed (cheap when they did not)."""


class HoldStance(Behaviour):
    """Position-hold the robot description's nominal stance."""

    def __init__(self, robot: RobotModel) -> None:
        self._stance = robot.stance_rad.copy()

    def reset(self, measured: Measured) -> None:
        pass

    def cycle(self, measured: Measured, dt_s: float, timer: StageTimer) -> np.ndarray:
        return self._stance.copy()
