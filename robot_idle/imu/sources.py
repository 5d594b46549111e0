"""Pluggable IMU sources for real robots.

A source is opened once, then polled once per tick with ``latest()``, which never blocks: it
takes what has arrived since the last tick and returns the newest complete sample. The
hardware file's ``imu.kind`` picks the class from ``IMU_SOURCES``.
"""

from __future__ import annotations

import abc

from robot_idle.runtime.measured import ImuReading


class ImuSource(abc.ABC):
    """An IMU the servo-bus backend reads beside the servos."""

    #: Whether the loop can sense pushes and tilt from this source.
    push_sensing: bool = True

    @abc.abstractmethod
    def describe(self) -> str:
        """One line for the start-up banner (what it is, where, at what rate)."""

    def open(self) -> None:
        """Open the device; raises BackendError naming the port on failure."""

    @abc.abstractmethod
    def latest(self, now_s: float) -> ImuReading | None:
        """The newest complete sample, or None if there is no IMU.

        Raises BackendError when the IMU has gone silent for longer than allowed.
        """

    def close(self) -> None:
        """Release the device."""


class NoImu(ImuSource):
    """No IMU: joint encoders only. Push and tilt sensing are off, and the banner says so."""

    push_sensing = False

    def describe(self) -> str:
        return "IMU: none; push sensing and tilt feedback are disabled (joint encoders only)"

    def latest(self, now_s: float) -> ImuReading | None:
        return None
