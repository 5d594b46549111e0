"""dynamixel_sdk's Protocol 2.0 packet handler with its per-byte Python loops made cheaper.

Every packet the SDK sends or takes goes through two loops in Python: the CRC-16 (a table
rebuilt at each call, then one table step per byte) and the byte stuffing (a 1024-entry list
allocated and every byte copied, on every packet sent; the same on every status packet taken,
Fast Sync Read frames aside). With the tick's 400-odd bytes that was the larger part of what the
Dynamixel path spends over the Feetech one (whose checksum is a plain sum). Here:

- the CRC takes two bytes a step from a 65536-entry table (the SDK's polynomial, built once on
  first use, 128 KB); the result is the SDK's, bit for bit;
- stuffing is looked for with one ``bytes.find`` first: a packet with no ``FF FF FD`` to stuff
  (or ``FF FF FD FD`` to unstuff) is what the SDK's loop returns unchanged, and any other packet
  goes through the SDK's own loop.

tests/test_bus_dynamixel_packets.py checks all three against the SDK's methods.
"""

from __future__ import annotations

import functools
import struct
from array import array
from collections.abc import Sequence

from dynamixel_sdk.protocol2_packet_handler import Protocol2PacketHandler

# Packet fields (dynamixel_sdk.protocol2_packet_handler): the length field, then the instruction.
_LENGTH_L, _LENGTH_H = 5, 6
# CRC-16 with the polynomial 0x8005, no reflection (the Protocol 2.0 CRC), one entry per byte value.
_POLYNOMIAL = 0x8005


@functools.cache
def _byte_table() -> tuple[int, ...]:
    table = []
    for byte in range(256):
        crc = byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ _POLYNOMIAL) if crc & 0x8000 else (crc << 1)
        table.append(crc & 0xFFFF)
    return tuple(table)


@functools.cache
def _word_table() -> array:
    """The CRC after two bytes: entry ``crc ^ (b0 << 8 | b1)`` (the CRC is linear in its 16-bit state)."""
    table = _byte_table()
    words = array("H", bytes(2 * 65536))
    for state in range(65536):
        crc = ((state << 8) ^ table[state >> 8]) & 0xFFFF
        words[state] = ((crc << 8) ^ table[crc >> 8]) & 0xFFFF
    return words


def crc16(crc: int, data: Sequence[int], size: int) -> int:
    """The Protocol 2.0 CRC of ``data[:size]`` continued from ``crc`` (as the SDK's ``updateCRC``)."""
    block = bytes(data[:size])
    even = size & ~1
    words = _word_table()
    for word in struct.unpack(f">{even // 2}H", block[:even]):
        crc = words[crc ^ word]
    if size & 1:
        crc = ((crc << 8) ^ _byte_table()[((crc >> 8) ^ block[even]) & 0xFF]) & 0xFFFF
    return crc


class Protocol2Packets(Protocol2PacketHandler):
    """The SDK's Protocol 2.0 handler; the same packets, fewer Python steps per byte."""

    def updateCRC(self, crc_accum: int, data_blk_ptr: Sequence[int], data_blk_size: int) -> int:
        return crc16(crc_accum, data_blk_ptr, data_blk_size)

    def addStuffing(self, packet: list[int]) -> list[int]:
        length = packet[_LENGTH_L] | (packet[_LENGTH_H] << 8)
        # The SDK's loop stuffs an FD that follows FF FF anywhere from the length field to the CRC.
        if bytes(packet[_LENGTH_L : length + 5]).find(b"\xff\xff\xfd") < 0:
            return packet
        stuffed: list[int] = super().addStuffing(packet)
        return stuffed

    def removeStuffing(self, packet: list[int]) -> list[int]:
        length = packet[_LENGTH_L] | (packet[_LENGTH_H] << 8)
        if bytes(packet[_LENGTH_L : length + 6]).find(b"\xff\xff\xfd\xfd") < 0:
            return packet
        unstuffed: list[int] = super().removeStuffing(packet)
        return unstuffed
