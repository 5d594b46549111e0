"""The Protocol 2.0 packet handler's cheaper CRC and stuffing (bus/dynamixel_packets.py) return
what dynamixel_sdk's own methods return, on random packets and on packets full of the
``FF FF FD`` pattern that stuffing is about."""

from __future__ import annotations

import random

from dynamixel_sdk.protocol2_packet_handler import Protocol2PacketHandler

from robot_idle.bus.dynamixel_packets import Protocol2Packets


def _packet(rng: random.Random, patterned: bool) -> list[int]:
    length = rng.randrange(3, 300)
    body = [rng.randrange(256) for _ in range(length)]
    if patterned:
        for _ in range(rng.randrange(1, 4)):
            at = rng.randrange(0, max(1, length - 4))
            body[at : at + 4] = [0xFF, 0xFF, 0xFD, rng.choice([0xFD, rng.randrange(256)])]
        body = body[:length]
    return [0xFF, 0xFF, 0xFD, 0x00, rng.randrange(253), length & 0xFF, length >> 8, *body]


def test_crc_matches_the_sdk() -> None:
    rng = random.Random(1)
    sdk, ours = Protocol2PacketHandler(), Protocol2Packets()
    for _ in range(400):
        data = [rng.randrange(256) for _ in range(rng.randrange(0, 600))]
        size = rng.randrange(0, len(data) + 1)
        start = rng.randrange(0x10000)
        assert ours.updateCRC(start, data, size) == sdk.updateCRC(start, data, size)


def test_stuffing_matches_the_sdk() -> None:
    rng = random.Random(2)
    sdk, ours = Protocol2PacketHandler(), Protocol2Packets()
    for case in range(600):
        packet = _packet(rng, patterned=case % 2 == 1)
        for method in ("addStuffing", "removeStuffing"):
            theirs, mine = list(packet), list(packet)
            assert getattr(ours, method)(mine) == getattr(sdk, method)(theirs)
            assert mine == theirs  # the SDK's txPacket relies on the change in place
