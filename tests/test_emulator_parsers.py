"""Property tests of the stream parsers: packets survive garbage and any chunking of the stream."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from robot_idle.emulator import dynamixel1, dynamixel2
from robot_idle.emulator.packets import Instruction, StreamParser

packet = st.tuples(st.integers(0, 0xFE), st.integers(0, 0xFF), st.binary(max_size=40))
# Noise without 0xFF cannot fake a header, so every real packet must come through.
noise = st.binary(max_size=12).map(lambda b: bytes(x for x in b if x != 0xFF))


def run_stream(parser: StreamParser, stream: bytes, cuts: list[int]) -> list[tuple[int, int, bytes]]:
    found = []
    start = 0
    for cut in sorted(set(c % (len(stream) + 1) for c in cuts)) + [len(stream)]:
        found += parser.feed(stream[start:cut])
        start = cut
    for _ in range(len(stream)):  # the line goes quiet: flush any half packet
        if not parser.pending_bytes:
            break
        found += parser.expire()
    return [(p.servo_id, p.instruction, p.params) for p in found if isinstance(p, Instruction)]


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(noise, packet), max_size=8), noise, st.lists(st.integers(0, 10_000), max_size=6))
def test_protocol_2_packets_survive_noise_and_chunking(items, tail, cuts) -> None:
    stream = b"".join(junk + dynamixel2.build_frame(i, instr, params) for junk, (i, instr, params) in items) + tail
    expected = [(i, instr, params) for _, (i, instr, params) in items]
    assert run_stream(dynamixel2.Dynamixel2Parser(), stream, cuts) == expected


p1_packet = st.tuples(st.integers(0, 0xFE), st.integers(0, 0xFF), st.binary(max_size=40))


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(noise, p1_packet), max_size=8), noise, st.lists(st.integers(0, 10_000), max_size=6))
def test_protocol_1_packets_survive_noise_and_chunking(items, tail, cuts) -> None:
    # Protocol 1.0 / Feetech: an id byte of 0xFF would read as a header byte; ids stop at 0xFE.
    stream = b"".join(junk + dynamixel1.build_frame(i, instr, params) for junk, (i, instr, params) in items) + tail
    expected = [(i, instr, params) for _, (i, instr, params) in items]
    assert run_stream(dynamixel1.Protocol1Parser(), stream, cuts) == expected
