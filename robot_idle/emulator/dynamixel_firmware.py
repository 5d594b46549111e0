"""What Dynamixel Protocol 1.0 and 2.0 firmware do alike, whatever the framing.

The Status Return Level (0: only ping answers, 1: reads too, 2: every instruction), an error
status for a frame whose checksum/CRC failed (if that instruction would be answered), and an
instruction error for an instruction the firmware does not know.
"""

from __future__ import annotations

import abc
from collections.abc import Callable, Mapping
from typing import ClassVar

from robot_idle.emulator.packets import (
    BROADCAST_ID,
    BusContext,
    ChecksumFailure,
    Codec,
    Instruction,
    Reply,
    targets,
)
from robot_idle.emulator.servo import EmulatedServo, WriteStatus

PING, WRITE = 0x01, 0x03  # the same on both protocols


class DynamixelCodec(Codec):
    """A Dynamixel protocol's answers, given its error codes, read instructions and handlers."""

    #: The error a servo answers a frame with a bad checksum/CRC with.
    checksum_error: ClassVar[int]
    #: The error a servo answers an unknown instruction with.
    instruction_error: ClassVar[int]
    #: Instructions answered from Status Return Level 1 on.
    read_instructions: ClassVar[frozenset[int]]
    #: The error byte a write's outcome sets.
    write_errors: ClassVar[Mapping[WriteStatus, int]]
    #: instruction -> the codec's method carrying it out.
    handlers: ClassVar[Mapping[int, Callable[..., list[Reply]]]]

    def respond(self, packet: Instruction | ChecksumFailure, bus: BusContext) -> list[Reply]:
        servos = bus.listening()
        if isinstance(packet, ChecksumFailure):
            servo = servos.get(packet.servo_id)
            if servo is None or not self._answers(servo, packet.instruction):
                return []
            return self._status(bus, servo, self.checksum_error)
        handler = self.handlers.get(packet.instruction)
        if handler is None:
            servo = servos.get(packet.servo_id)
            return self._status(bus, servo, self.instruction_error) if servo is not None else []
        return handler(self, packet, bus)

    def _answers(self, servo: EmulatedServo, instruction: int) -> bool:
        level = servo.value("status_return_level")
        if instruction == PING:
            return True
        if instruction in self.read_instructions:
            return level >= 1
        return level >= 2

    def _write_each(self, packet: Instruction, bus: BusContext, address: int, data: bytes) -> list[Reply]:
        """WRITE applies ``data`` at once, REG WRITE keeps it for ACTION; each addressed servo
        answers with the outcome (not on broadcast)."""
        replies: list[Reply] = []
        for servo in targets(packet, bus):
            if packet.instruction == WRITE:
                result = bus.write(servo, address, data)
            else:
                result = servo.register_write(address, data)
            if packet.servo_id != BROADCAST_ID and self._answers(servo, WRITE):
                replies += self._status(bus, servo, self.write_errors[result])
        return replies

    @abc.abstractmethod
    def _status(self, bus: BusContext, servo: EmulatedServo, error: int, params: bytes = b"") -> list[Reply]:
        """This servo's status packet with ``error`` (and its own fault bits) and ``params``."""
