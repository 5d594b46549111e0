"""Dynamixel Protocol 2.0: framing (header FF FF FD 00, CRC-16, byte stuffing) and the servo side.

Frames match what dynamixel_sdk's Protocol2PacketHandler builds and accepts: CRC-16 with
polynomial 0x8005 (no reflection, initial value 0) over the whole stuffed frame; after any
FF FF FD inside the body an extra FD is inserted. Fast Sync Read / Fast Bulk Read answers
are one frame from all servos (ERR ID DATA CRC per servo, the last CRC closing the frame),
sent unstuffed as the SDK reads them.
"""

from __future__ import annotations

from robot_idle.emulator.dynamixel_firmware import DynamixelCodec
from robot_idle.emulator.packets import (
    BROADCAST_ID,
    BusContext,
    ChecksumFailure,
    Fate,
    Instruction,
    Reply,
    StreamParser,
    corrupt,
    send_status,
    sync_write,
    targets,
)
from robot_idle.emulator.servo import EmulatedServo, WriteStatus

HEADER = b"\xff\xff\xfd\x00"
STATUS = 0x55
MAX_LENGTH = 1024  # the SDK's packet buffer; longer "lengths" are garbage

PING, READ, WRITE, REG_WRITE, ACTION, FACTORY_RESET, REBOOT, CLEAR = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x08, 0x10
SYNC_READ, SYNC_WRITE, FAST_SYNC_READ = 0x82, 0x83, 0x8A
BULK_READ, BULK_WRITE, FAST_BULK_READ = 0x92, 0x93, 0x9A

ERR_RESULT_FAIL, ERR_INSTRUCTION, ERR_CRC, ERR_DATA_RANGE = 0x01, 0x02, 0x03, 0x04
ERR_DATA_LENGTH, ERR_DATA_LIMIT, ERR_ACCESS = 0x05, 0x06, 0x07
ALERT_BIT = 0x80

_WRITE_ERRORS = {
    WriteStatus.OK: 0,
    WriteStatus.CLAMPED: 0,
    WriteStatus.READ_ONLY: ERR_ACCESS,
    WriteStatus.EEPROM_LOCKED: ERR_ACCESS,
    WriteStatus.OUT_OF_TABLE: ERR_ACCESS,
    WriteStatus.DATA_LIMIT: ERR_DATA_LIMIT,
    WriteStatus.DATA_RANGE: ERR_DATA_RANGE,
}
_READ_KINDS = frozenset({READ, SYNC_READ, FAST_SYNC_READ, BULK_READ, FAST_BULK_READ})


def _crc_table() -> tuple[int, ...]:
    table = []
    for byte in range(256):
        crc = byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x8005) if crc & 0x8000 else (crc << 1)
        table.append(crc & 0xFFFF)
    return tuple(table)


_CRC_TABLE = _crc_table()


def crc16(data: bytes | bytearray, crc: int = 0) -> int:
    """CRC-16 as the Dynamixel SDK's updateCRC computes it."""
    for byte in data:
        crc = ((crc << 8) ^ _CRC_TABLE[((crc >> 8) ^ byte) & 0xFF]) & 0xFFFF
    return crc


def stuff(length_bytes: bytes, body: bytes) -> bytes:
    """Insert FD after every FF FF FD in ``body``, looking back into the length field as the SDK does."""
    original = length_bytes + body
    out = bytearray()
    for index in range(2, len(original)):
        out.append(original[index])
        if original[index] == 0xFD and original[index - 1] == 0xFF and original[index - 2] == 0xFF:
            out.append(0xFD)
    return bytes(out)


def unstuff(length_bytes: bytes, stuffed: bytes) -> bytes:
    """Undo ``stuff``: FF FF FD FD -> FF FF FD."""
    data = length_bytes + stuffed
    out = bytearray()
    for index in range(2, len(data)):
        next_is_fd = index + 1 < len(data) and data[index + 1] == 0xFD
        if data[index] == 0xFD and next_is_fd and data[index - 1] == 0xFF and data[index - 2] == 0xFF:
            continue
        out.append(data[index])
    return bytes(out)


def build_frame(servo_id: int, instruction: int, payload: bytes) -> bytes:
    """A complete, stuffed frame: instruction packet or (instruction 0x55) status packet."""
    body = bytes([instruction]) + payload
    raw_length = (len(body) + 2).to_bytes(2, "little")
    stuffed = stuff(raw_length, body)
    frame = HEADER + bytes([servo_id]) + (len(stuffed) + 2).to_bytes(2, "little") + stuffed
    return frame + crc16(frame).to_bytes(2, "little")


def status_frame(servo_id: int, error: int, params: bytes = b"") -> bytes:
    return build_frame(servo_id, STATUS, bytes([error]) + params)


class Dynamixel2Parser(StreamParser):
    def _next_packet(self) -> Instruction | ChecksumFailure | None:
        buffer = self._buffer
        while True:
            start = buffer.find(HEADER[:3])
            if start < 0:
                keep = 2 if buffer.endswith(b"\xff\xff") else 1 if buffer.endswith(b"\xff") else 0
                self._discard(len(buffer) - keep)
                return None
            if start:
                self._discard(start)
            if len(buffer) < 7:
                return None
            length = int.from_bytes(buffer[5:7], "little")
            if buffer[3] != 0x00 or length < 3 or length > MAX_LENGTH:
                self._discard(1)
                continue
            total = 7 + length
            if len(buffer) < total:
                return None
            frame = bytes(buffer[:total])
            if crc16(frame[:-2]) != int.from_bytes(frame[-2:], "little"):
                self.checksum_failures += 1
                self._discard(1)
                return ChecksumFailure(frame[4], frame[7])
            del buffer[:total]
            body = unstuff(frame[5:7], frame[7:-2])
            return Instruction(frame[4], body[0], body[1:])


class Dynamixel2(DynamixelCodec):
    """Dynamixel Protocol 2.0 servos (X series)."""

    checksum_error = ERR_CRC
    instruction_error = ERR_INSTRUCTION
    read_instructions = _READ_KINDS
    write_errors = _WRITE_ERRORS

    def parser(self) -> StreamParser:
        return Dynamixel2Parser()

    # --- helpers -------------------------------------------------------------------------

    @staticmethod
    def _error_byte(servo: EmulatedServo, error: int) -> int:
        return error | (ALERT_BIT if servo.value("hardware_error_status") else 0)

    def _status(self, bus: BusContext, servo: EmulatedServo, error: int, params: bytes = b"") -> list[Reply]:
        return send_status(bus, servo, status_frame(servo.servo_id, self._error_byte(servo, error), params))

    def _unicast(self, packet: Instruction, bus: BusContext) -> EmulatedServo | None:
        return bus.listening().get(packet.servo_id)

    # --- instructions ----------------------------------------------------------------------

    def _ping(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        replies: list[Reply] = []
        for servo in targets(packet, bus):
            params = servo.model.model_number.to_bytes(2, "little") + bytes([servo.value("firmware_version")])
            replies += self._status(bus, servo, 0, params)
        return replies

    def _read(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        servo = self._unicast(packet, bus)
        if servo is None or not self._answers(servo, READ):
            return []
        if len(packet.params) != 4:
            return self._status(bus, servo, ERR_DATA_LENGTH)
        address = int.from_bytes(packet.params[0:2], "little")
        length = int.from_bytes(packet.params[2:4], "little")
        data = servo.host_read(address, length)
        if data is None:
            return self._status(bus, servo, ERR_ACCESS)
        return self._status(bus, servo, 0, data)

    def _write(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        if len(packet.params) < 3:
            servo = self._unicast(packet, bus)
            return self._status(bus, servo, ERR_DATA_LENGTH) if servo and self._answers(servo, WRITE) else []
        address = int.from_bytes(packet.params[0:2], "little")
        return self._write_each(packet, bus, address, packet.params[2:])

    def _action(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        replies: list[Reply] = []
        for servo in targets(packet, bus):
            pending = servo.take_registered_write()
            result = WriteStatus.OK if pending is None else bus.write(servo, *pending)
            if packet.servo_id != BROADCAST_ID and self._answers(servo, ACTION):
                replies += self._status(bus, servo, _WRITE_ERRORS[result])
        return replies

    def _factory_reset(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        servo = self._unicast(packet, bus)
        if servo is None:
            return []
        option = packet.params[0] if packet.params else 0xFF
        if option not in (0x01, 0x02, 0xFF):
            return self._status(bus, servo, ERR_DATA_RANGE) if self._answers(servo, FACTORY_RESET) else []
        replies = self._status(bus, servo, 0) if self._answers(servo, FACTORY_RESET) else []
        servo.factory_reset(keep_id=option in (0x01, 0x02), keep_baud=option == 0x02)
        return replies

    def _reboot(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        replies: list[Reply] = []
        for servo in targets(packet, bus):
            if packet.servo_id != BROADCAST_ID and self._answers(servo, REBOOT):
                replies += self._status(bus, servo, 0)
            servo.reboot()
        return replies

    def _clear(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        servo = self._unicast(packet, bus)
        return self._status(bus, servo, 0) if servo and self._answers(servo, CLEAR) else []

    def _sync_read(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        if packet.servo_id != BROADCAST_ID or len(packet.params) < 5:
            return []
        address = int.from_bytes(packet.params[0:2], "little")
        length = int.from_bytes(packet.params[2:4], "little")
        requests = [(servo_id, address, length) for servo_id in packet.params[4:]]
        return self._read_each(requests, bus)

    def _bulk_read(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        requests = self._bulk_requests(packet)
        return [] if requests is None else self._read_each(requests, bus)

    def _read_each(self, requests: list[tuple[int, int, int]], bus: BusContext) -> list[Reply]:
        servos = bus.listening()
        replies: list[Reply] = []
        for servo_id, address, length in requests:
            servo = servos.get(servo_id)
            if servo is None or not self._answers(servo, SYNC_READ):
                continue
            data = servo.host_read(address, length)
            if data is None:
                replies += self._status(bus, servo, ERR_ACCESS)
            else:
                replies += self._status(bus, servo, 0, data)
        return replies

    @staticmethod
    def _bulk_requests(packet: Instruction) -> list[tuple[int, int, int]] | None:
        params = packet.params
        if packet.servo_id != BROADCAST_ID or not params or len(params) % 5:
            return None
        return [
            (
                params[i],
                int.from_bytes(params[i + 1 : i + 3], "little"),
                int.from_bytes(params[i + 3 : i + 5], "little"),
            )
            for i in range(0, len(params), 5)
        ]

    def _sync_write(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        if packet.servo_id != BROADCAST_ID or len(packet.params) < 4:
            return []
        address = int.from_bytes(packet.params[0:2], "little")
        length = int.from_bytes(packet.params[2:4], "little")
        return sync_write(bus, address, length, packet.params[4:])

    def _bulk_write(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        if packet.servo_id != BROADCAST_ID:
            return []
        params, offset = packet.params, 0
        servos = bus.listening()
        while offset + 5 <= len(params):
            servo_id = params[offset]
            address = int.from_bytes(params[offset + 1 : offset + 3], "little")
            length = int.from_bytes(params[offset + 3 : offset + 5], "little")
            data = params[offset + 5 : offset + 5 + length]
            if len(data) != length:
                return []
            servo = servos.get(servo_id)
            if servo is not None:
                bus.write(servo, address, data)
            offset += 5 + length
        return []

    def _fast_sync_read(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        if packet.servo_id != BROADCAST_ID or len(packet.params) < 5:
            return []
        address = int.from_bytes(packet.params[0:2], "little")
        length = int.from_bytes(packet.params[2:4], "little")
        return self._fast_frame([(i, address, length) for i in packet.params[4:]], bus)

    def _fast_bulk_read(self, packet: Instruction, bus: BusContext) -> list[Reply]:
        requests = self._bulk_requests(packet)
        return [] if requests is None else self._fast_frame(requests, bus)

    def _fast_frame(self, requests: list[tuple[int, int, int]], bus: BusContext) -> list[Reply]:
        """One frame for all: each servo appends ERR ID DATA CRC, the running CRC of the frame.

        A missing servo stops the chain (the ones after it wait for it, as on a real bus),
        so the host receives a truncated frame. Corruption flips a byte after the CRCs are
        computed, as line noise would.
        """
        servos = bus.listening()
        body_length = 1 + sum(length + 4 for _, _, length in requests)
        clean = bytearray(HEADER + bytes([BROADCAST_ID]) + body_length.to_bytes(2, "little") + bytes([STATUS]))
        sent = bytearray(clean)
        first_delay: float | None = None
        for servo_id, address, length in requests:
            servo = servos.get(servo_id)
            data = None if servo is None else servo.host_read(address, length)
            if servo is None or data is None or not self._answers(servo, FAST_SYNC_READ):
                break
            fate = bus.fate(servo_id)
            if fate is Fate.DROP:
                break
            piece = bytes([self._error_byte(servo, 0), servo_id]) + data
            clean += piece
            crc = crc16(clean).to_bytes(2, "little")
            clean += crc
            piece += crc
            if fate is Fate.CORRUPT:
                piece = corrupt(piece)
            sent += piece
            if first_delay is None:
                first_delay = bus.return_delay_s(servo)
        if first_delay is None:
            return []
        return [Reply(BROADCAST_ID, bytes(sent), first_delay)]

    handlers = {
        PING: _ping,
        READ: _read,
        WRITE: _write,
        REG_WRITE: _write,
        ACTION: _action,
        FACTORY_RESET: _factory_reset,
        REBOOT: _reboot,
        CLEAR: _clear,
        SYNC_READ: _sync_read,
        SYNC_WRITE: _sync_write,
        FAST_SYNC_READ: _fast_sync_read,
        BULK_READ: _bulk_read,
        BULK_WRITE: _bulk_write,
        FAST_BULK_READ: _fast_bulk_read,
    }
