"""Dynamixel Protocol 1.0: FF FF ID LEN INSTR PARAMS CHECKSUM (checksum = ~sum, low byte).

The servo side of AX/MX-series firmware: ping, read, write, reg write, action, factory
reset, sync write and (MX) bulk read. The status packet's error byte carries the fault
bits (input voltage 1, overheating 4, overload 32) and the per-instruction bits (angle
limit 2, range 8, checksum 16, instruction 64).
"""

from __future__ import annotations

from robot_idle.emulator.dynamixel_firmware import DynamixelCodec
from robot_idle.emulator.packets import (
    BROADCAST_ID,
    BusContext,
    ChecksumFailure,
    Instruction,
    Reply,
    StreamParser,
    send_status,
    sync_write,
    targets,
)
from robot_idle.emulator.servo import EmulatedServo, WriteStatus

PING, READ, WRITE, REG_WRITE, ACTION, FACTORY_RESET = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06
SYNC_WRITE, BULK_READ = 0x83, 0x92

ERRBIT_ANGLE, ERRBIT_RANGE, ERRBIT_CHECKSUM, ERRBIT_INSTRUCTION = 0x02, 0x08, 0x10, 0x40

_WRITE_ERRORS = {
    WriteStatus.OK: 0,
    WriteStatus.CLAMPED: ERRBIT_ANGLE,
    WriteStatus.DATA_LIMIT: ERRBIT_ANGLE,
    WriteStatus.READ_ONLY: ERRBIT_RANGE,
    WriteStatus.OUT_OF_TABLE: ERRBIT_RANGE,
    WriteStatus.DATA_RANGE: ERRBIT_RANGE,
    WriteStatus.EEPROM_LOCKED: 0,  # locked: ignored silently
}


def checksum(body: bytes | bytearray) -> int:
    """~(ID + LEN + INSTR/ERR + PARAMS) & 0xFF."""
    return (~sum(body)) & 0xFF


def build_frame(servo_id: int, instruction_or_error: int, params: bytes = b"") -> bytes:
    body = bytes([servo_id, len(params) + 2, instruction_or_error]) + params
    return b"\xff\xff" + body + bytes([checksum(body)])


class Protocol1Parser(StreamParser):
    """FF FF framing shared by Dynamixel 1.0 and Feetech."""

    def _next_packet(self) -> Instruction | ChecksumFailure | None:
        buffer = self._buffer
        while True:
            start = buffer.find(b"\xff\xff")
            if start < 0:
                self._discard(len(buffer) - (1 if buffer.endswith(b"\xff") else 0))
                return None
            if start:
                self._discard(start)
            if len(buffer) < 4:
                return None
            # FF FF FF ...: the first FF is noise before a header (ids stop at 0xFE).
            if buffer[2] == 0xFF or buffer[3] < 2:
                self._discard(1)
                continue
            total = buffer[3] + 4
            if len(buffer) < total:
                return None
            frame = bytes(buffer[:total])
            if checksum(frame[2:-1]) != frame[-1]:
                self.checksum_failures += 1
                self._discard(1)
                return ChecksumFailure(frame[2], frame[4])
            del buffer[:total]
            return Instruction(frame[2], frame[4], frame[5:-1])


class Dynamixel1(DynamixelCodec):
    """Dynamixel Protocol 1.0 servos (AX, MX with 1.0 firmware)."""

    checksum_error = ERRBIT_CHECKSUM
    instruction_error = ERRBIT_INSTRUCTION
    read_instructions = frozenset({READ, BULK_READ})
    write_errors = _WRITE_ERRORS

    def parser(self) -> StreamParser:
        return Protocol1Parser()

    def _status(self, bus: BusContext, servo: EmulatedServo, error: int, params: bytes = b"") -> list[Reply]:
        return send_status(bus, servo, build_frame(servo.servo_id, (servo.error_bits() | error) & 0x7F, params))

    def _ping(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        if packet.servo_id == BROADCAST_ID:
            return []  # Protocol 1.0 has no broadcast ping
        servo = bus.listening().get(packet.servo_id)
        return [] if servo is None else self._status(bus, servo, 0)

    def _read(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        servo = bus.listening().get(packet.servo_id)
        if servo is None or not self._answers(servo, READ):
            return []
        if len(packet.params) != 2:
            return self._status(bus, servo, ERRBIT_RANGE)
        data = servo.host_read(packet.params[0], packet.params[1])
        return self._status(bus, servo, ERRBIT_RANGE) if data is None else self._status(bus, servo, 0, data)

    def _write(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        if len(packet.params) < 2:
            return []
        return self._write_each(packet, bus, packet.params[0], packet.params[1:])

    def _action(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        replies: list[Reply] = []
        for servo in targets(packet, bus):
            pending = servo.take_registered_write()
            if pending is None:
                error = ERRBIT_INSTRUCTION  # ACTION without a REG WRITE
            else:
                error = _WRITE_ERRORS[bus.write(servo, *pending)]
            if packet.servo_id != BROADCAST_ID and self._answers(servo, ACTION):
                replies += self._status(bus, servo, error)
        return replies

    def _factory_reset(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        servo = bus.listening().get(packet.servo_id)
        if servo is None:
            return []
        replies = self._status(bus, servo, 0) if self._answers(servo, FACTORY_RESET) else []
        servo.factory_reset(keep_id=False, keep_baud=False)
        return replies

    def _sync_write(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        if packet.servo_id != BROADCAST_ID or len(packet.params) < 2:
            return []
        return sync_write(bus, packet.params[0], packet.params[1], packet.params[2:])

    def _bulk_read(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        """MX bulk read: params 0x00 then (length, id, address) per servo; answers in that order."""
        params = packet.params
        if packet.servo_id != BROADCAST_ID or len(params) < 4 or (len(params) - 1) % 3:
            return []
        servos = bus.listening()
        replies: list[Reply] = []
        for offset in range(1, len(params), 3):
            length, servo_id, address = params[offset], params[offset + 1], params[offset + 2]
            servo = servos.get(servo_id)
            if servo is None or not self._answers(servo, BULK_READ):
                continue
            data = servo.host_read(address, length)
            replies += self._status(bus, servo, ERRBIT_RANGE) if data is None else self._status(bus, servo, 0, data)
        return replies

    handlers = {
        PING: _ping,
        READ: _read,
        WRITE: _write,
        REG_WRITE: _write,
        ACTION: _action,
        FACTORY_RESET: _factory_reset,
        SYNC_WRITE: _sync_write,
        BULK_READ: _bulk_read,
    }
