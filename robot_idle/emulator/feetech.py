"""Feetech SCS/STS protocol: Protocol-1.0-style frames, the servo side of SMS/STS and SCS firmware.

Framing is the same for STS and SCS (FF FF ID LEN INSTR PARAMS ~sum); they differ in the
byte order of multi-byte registers, which lives in the servo's memory (big-endian on SCS),
so the codec never reorders bytes. Instructions: ping, read, write, reg write, action,
reset, sync read (0x82, answered by each servo in request order) and sync write (0x83).
The error byte is the servo's fault bits (voltage 1, angle sensor 2, overheat 4, over
current 8, overload 32). Feetech servos do not answer a frame with a bad checksum.
"""

from __future__ import annotations

from robot_idle.emulator.dynamixel1 import Protocol1Parser, build_frame
from robot_idle.emulator.packets import (
    BROADCAST_ID,
    BusContext,
    ChecksumFailure,
    Codec,
    Instruction,
    Reply,
    StreamParser,
    send_status,
    sync_write,
    targets,
)
from robot_idle.emulator.servo import EmulatedServo

PING, READ, WRITE, REG_WRITE, ACTION, RESET = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06
SYNC_READ, SYNC_WRITE = 0x82, 0x83


class Feetech(Codec):
    """Feetech STS/SMS (little-endian words) and SCS (big-endian words) servos."""

    def parser(self) -> StreamParser:
        return Protocol1Parser()

    def respond(self, packet: Instruction | ChecksumFailure, bus: BusContext) -> list[Reply]:
        if isinstance(packet, ChecksumFailure):
            return []
        handler = self.handlers.get(packet.instruction)
        return [] if handler is None else handler(self, packet, bus)

    @staticmethod
    def _answers(servo: EmulatedServo, instruction: int) -> bool:
        # Response Status Level 0: only PING and READ answer; 1: every instruction does.
        return instruction in (PING, READ, SYNC_READ) or servo.value("status_return_level") >= 1

    def _status(self, bus: BusContext, servo: EmulatedServo, params: bytes = b"") -> list[Reply]:
        return send_status(bus, servo, build_frame(servo.servo_id, servo.error_bits() & 0x7F, params))

    def _ping(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        replies: list[Reply] = []
        for servo in targets(packet, bus):
            replies += self._status(bus, servo)
        return replies

    def _read(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        servo = bus.listening().get(packet.servo_id)
        if servo is None or len(packet.params) != 2:
            return []
        data = servo.host_read(packet.params[0], packet.params[1])
        return [] if data is None else self._status(bus, servo, data)

    def _write(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        if len(packet.params) < 2:
            return []
        address, data = packet.params[0], packet.params[1:]
        replies: list[Reply] = []
        for servo in targets(packet, bus):
            if packet.instruction == WRITE:
                bus.write(servo, address, data)
            else:
                servo.register_write(address, data)
            if packet.servo_id != BROADCAST_ID and self._answers(servo, WRITE):
                replies += self._status(bus, servo)
        return replies

    def _action(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        replies: list[Reply] = []
        for servo in targets(packet, bus):
            pending = servo.take_registered_write()
            if pending is not None:
                bus.write(servo, *pending)
            if packet.servo_id != BROADCAST_ID and self._answers(servo, ACTION):
                replies += self._status(bus, servo)
        return replies

    def _reset(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        servo = bus.listening().get(packet.servo_id)
        if servo is None:
            return []
        replies = self._status(bus, servo) if self._answers(servo, RESET) else []
        servo.factory_reset(keep_id=True, keep_baud=True)
        return replies

    def _sync_read(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        params = packet.params
        if packet.servo_id != BROADCAST_ID or len(params) < 3:
            return []
        address, length = params[0], params[1]
        servos = bus.listening()
        replies: list[Reply] = []
        for servo_id in params[2:]:
            servo = servos.get(servo_id)
            data = None if servo is None else servo.host_read(address, length)
            if servo is not None and data is not None:
                replies += self._status(bus, servo, data)
        return replies

    def _sync_write(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        if packet.servo_id != BROADCAST_ID or len(packet.params) < 2:
            return []
        return sync_write(bus, packet.params[0], packet.params[1], packet.params[2:])

    handlers = {
        PING: _ping,
        READ: _read,
        WRITE: _write,
        REG_WRITE: _write,
        ACTION: _action,
        RESET: _reset,
        SYNC_READ: _sync_read,
        SYNC_WRITE: _sync_write,
    }
