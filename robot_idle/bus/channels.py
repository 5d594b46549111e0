"""The servos of one bus as the backend sees them: one channel per joint, and the shared registers.

A channel ties a joint to its servo id, model and radians <-> ticks mapping. ``BusRegisters``
is the control-table layout every servo on the bus must share for group reads and writes
(goal, present position and velocity, torque enable), with the span the per-tick read covers.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from robot_idle.bus.hardware_file import HardwareConfig, joint_units
from robot_idle.errors import ConfigError
from robot_idle.servos.catalogue import Register, ServoModel
from robot_idle.servos.units import JointUnits


@dataclass(frozen=True)
class ServoChannel:
    """One joint's servo on the bus."""

    index: int
    joint: str
    servo_id: int
    model: ServoModel
    units: JointUnits

    def label(self) -> str:
        return f"servo {self.servo_id} ({self.joint}, {self.model.name})"


def build_channels(
    hardware: HardwareConfig,
    hardware_file: str,
    joint_names: Sequence[str],
    lower_rad: np.ndarray,
    upper_rad: np.ndarray,
) -> tuple[ServoChannel, ...]:
    """One channel per joint in the loop's joint order; the joint range must fit the encoder."""
    units = joint_units(hardware, hardware_file, joint_names, lower_rad, upper_rad)
    return tuple(
        ServoChannel(index, joint, hardware.joints[joint].id, hardware.servo_model(joint), units[joint])
        for index, joint in enumerate(joint_names)
    )


def shared_register(channels: Sequence[ServoChannel], name: str, hardware_file: str) -> Register:
    """The register every servo on the bus has at the same address and size."""
    first = channels[0].model.register(name)
    for ch in channels[1:]:
        other = ch.model.register(name)
        if (other.address, other.size_bytes) != (first.address, first.size_bytes):
            raise ConfigError(
                hardware_file,
                f"joints.{ch.joint}.model",
                f"{ch.model.name} keeps {name} at {other.address} ({other.size_bytes} bytes) but "
                f"{channels[0].model.name} at {first.address} ({first.size_bytes} bytes); one bus needs one control-table layout",
            )
    return first


def span(registers: Sequence[Register]) -> tuple[int, int]:
    """(start address, length) of the smallest block holding all ``registers``."""
    start = min(r.address for r in registers)
    return start, max(r.end for r in registers) - start


@dataclass(frozen=True)
class BusRegisters:
    """The registers the per-tick transactions use, shared by every servo on the bus."""

    goal: Register
    position: Register
    torque: Register
    #: None when the file says not to read velocity (it is then differentiated from positions).
    velocity: Register | None
    #: The block read each tick (position, and velocity if read).
    state_start: int
    state_length: int

    @classmethod
    def for_channels(
        cls, channels: Sequence[ServoChannel], hardware: HardwareConfig, hardware_file: str
    ) -> BusRegisters:
        # In this order, so a mixed bus is named by the first register the tick needs.
        goal = shared_register(channels, "goal_position", hardware_file)
        position = shared_register(channels, "present_position", hardware_file)
        torque = shared_register(channels, "torque_enable", hardware_file)
        velocity = shared_register(channels, "present_velocity", hardware_file) if hardware.bus.read_velocity else None
        start, length = span([position] if velocity is None else [position, velocity])
        return cls(goal, position, torque, velocity, state_start=start, state_length=length)
