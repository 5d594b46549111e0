"""The backend interface: the loop's only door to a robot, simulated or real.

A backend holds no loop of its own. The loop calls ``read`` once per tick, then
``write`` once with safety-filtered joint targets, then waits on ``clock``.
"""

from __future__ import annotations

import abc

import numpy as np

from robot_idle.runtime.clock import Clock
from robot_idle.runtime.measured import Measured


class Backend(abc.ABC):
    """A robot the loop can sense and command, in radians, in ``joint_names`` order."""

    @property
    @abc.abstractmethod
    def joint_names(self) -> tuple[str, ...]:
        """Joint order of every array passed through this backend."""

    @property
    @abc.abstractmethod
    def clock(self) -> Clock:
        """The time base of this backend (simulated time for a simulator)."""

    @abc.abstractmethod
    def read(self) -> Measured:
        """Encoders (quantised) and IMU as the robot senses them now."""

    @abc.abstractmethod
    def write(self, q_target_rad: np.ndarray) -> np.ndarray:
        """Send joint position targets; returns what was actually sent (after quantisation)."""

    def close(self) -> None:
        """Release the robot (torque policy is the backend's, per its config)."""

    def __enter__(self) -> Backend:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
