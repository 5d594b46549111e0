"""What every protocol codec shares: parsed instructions, replies, and the bus it acts on."""

from __future__ import annotations

import abc
import enum
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol

from robot_idle.emulator.servo import EmulatedServo, WriteStatus

BROADCAST_ID = 0xFE


@dataclass(frozen=True)
class Instruction:
    """One instruction packet as the servos understood it (payload unstuffed, checksum good)."""

    servo_id: int
    instruction: int
    params: bytes


@dataclass(frozen=True)
class ChecksumFailure:
    """A frame whose checksum/CRC did not match; some servos answer it with an error."""

    servo_id: int
    instruction: int


@dataclass(frozen=True)
class Reply:
    """Bytes one servo puts on the wire, after ``delay_s`` (its return delay time)."""

    servo_id: int
    frame: bytes
    delay_s: float = 0.0


class Fate(enum.Enum):
    """What the fault injector decided for one status packet."""

    SEND = "send"
    DROP = "drop"
    CORRUPT = "corrupt"


class BusContext(Protocol):
    """The bus as a codec sees it while answering one instruction."""

    def listening(self) -> Mapping[int, EmulatedServo]:
        """Servos that hear this packet (not silenced, baud matching), by their ID register."""

    def write(self, servo: EmulatedServo, address: int, data: bytes) -> WriteStatus:
        """Apply and log a host write."""

    def fate(self, servo_id: int) -> Fate:
        """Consume the fault injector's decision for this servo's next status packet."""

    def return_delay_s(self, servo: EmulatedServo) -> float:
        """How long this servo waits before answering (0 unless the bus honours it)."""


class StreamParser(abc.ABC):
    """Turns the host's byte stream into instruction packets, resynchronising on garbage."""

    def __init__(self) -> None:
        self._buffer = bytearray()
        self.garbage_bytes = 0
        self.checksum_failures = 0

    @property
    def pending_bytes(self) -> int:
        return len(self._buffer)

    def feed(self, data: bytes) -> list[Instruction | ChecksumFailure]:
        """Append bytes; return every complete packet now in the buffer."""
        self._buffer.extend(data)
        return self._drain()

    def expire(self) -> list[Instruction | ChecksumFailure]:
        """The line went quiet mid-packet: drop one byte and resynchronise (packet timeout)."""
        if self._buffer:
            del self._buffer[0]
            self.garbage_bytes += 1
        return self._drain()

    def _drain(self) -> list[Instruction | ChecksumFailure]:
        packets: list[Instruction | ChecksumFailure] = []
        while True:
            found = self._next_packet()
            if found is None:
                return packets
            packets.append(found)

    def _discard(self, count: int) -> None:
        del self._buffer[:count]
        self.garbage_bytes += count

    @abc.abstractmethod
    def _next_packet(self) -> Instruction | ChecksumFailure | None:
        """Consume and return the next packet in the buffer, or None if none is complete."""


class Codec(abc.ABC):
    """A wire protocol: its parser, and how its servos answer each instruction."""

    @abc.abstractmethod
    def parser(self) -> StreamParser:
        """A fresh stream parser."""

    @abc.abstractmethod
    def respond(self, packet: Instruction | ChecksumFailure, bus: BusContext) -> list[Reply]:
        """Carry out one packet on the bus; the status packets to send, in wire order."""


def corrupt(frame: bytes) -> bytes:
    """The frame with its last byte (checksum/CRC) inverted: the host must reject it."""
    return frame[:-1] + bytes([frame[-1] ^ 0xFF])


def send_status(bus: BusContext, servo: EmulatedServo, frame: bytes) -> list[Reply]:
    """A servo's status packet as the fault injector lets it go: sent, dropped or corrupted."""
    fate = bus.fate(servo.servo_id)
    if fate is Fate.DROP:
        return []
    if fate is Fate.CORRUPT:
        frame = corrupt(frame)
    return [Reply(servo.servo_id, frame, bus.return_delay_s(servo))]


def targets(packet: Instruction, bus: BusContext) -> list[EmulatedServo]:
    """The servos an instruction addresses: every listening one (by id) on broadcast, else its one."""
    servos = bus.listening()
    if packet.servo_id == BROADCAST_ID:
        return [servos[i] for i in sorted(servos)]
    servo = servos.get(packet.servo_id)
    return [] if servo is None else [servo]


def sync_write(bus: BusContext, address: int, length: int, block: bytes) -> list[Reply]:
    """Apply a Sync Write's ``id, data[length]`` pieces; a malformed block is ignored, nobody answers."""
    if length < 1 or len(block) % (length + 1):
        return []
    servos = bus.listening()
    for offset in range(0, len(block), length + 1):
        servo = servos.get(block[offset])
        if servo is not None:
            bus.write(servo, address, block[offset + 1 : offset + 1 + length])
    return []
