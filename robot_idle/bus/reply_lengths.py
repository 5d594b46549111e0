"""Each read a bus repeats through a run gets a reply length of its own.

A status packet does not say which request it answers (Dynamixel 1.0 and 2.0, Feetech: id,
length, error byte, data). A reply that comes after its read gave up on it (a servo or adapter
slow to answer, the emulator's process descheduled past the margin) lands in the stream of a
later read, and the link tells it from that read's own reply only by its id and its length
(``sdk_link``: a packet of another id or length is a stray, counted late). Two repeated reads
of one length take each other's late replies as their own: on a Feetech STS bus the tick's
position and velocity (56..59) and the monitoring pass's voltage .. status register (62..65)
were both 4 bytes, and a late position reply read as health put the velocity's high byte in
the status register's place: a head turning at 256-511 steps/s said ``input voltage error``
and stopped a 10-minute soak (benchmarks/bus_soak.py). The other way round, a late health
reply read as a position 3.5 turns away.

So the block a read asks for is widened, once per block and the same for the whole run, by the
next register of the control table (or the one before it, at the table's end) until its length
is one no other block has; the tick's own block is taken first and never widened (the most
frequent read). The reader gets back the bytes it asked for. The cost is the widening's bytes
per servo at the rate of the read (2 Hz for the monitoring pass: 20 bytes a pass on 20 servos).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from robot_idle.errors import BusError
from robot_idle.servos.catalogue import ServoModel


@dataclass(frozen=True)
class Block:
    """The bytes a read asks the servos for, holding the block its caller wants."""

    start: int
    length: int
    #: Where the caller's block begins in this one, and its length.
    wanted_offset: int
    wanted_length: int

    def wanted(self, data: bytes) -> bytes:
        """The caller's bytes of a reply to this block."""
        return bytes(data[self.wanted_offset : self.wanted_offset + self.wanted_length])


class ReplyLengths:
    """The blocks of one bus's repeated reads, each with its own reply length."""

    def __init__(self, models: Sequence[ServoModel], tick_block: tuple[int, int]) -> None:
        """``models``: the servos on the bus (every block must lie in each one's control table);
        ``tick_block``: (start, length) of the per-tick read, reserved as it is."""
        self._table_bytes = min(model.table_size_bytes for model in models)
        # Register boundaries every model on the bus has: a widened block ends on them.
        starts = set.intersection(*({r.address for r in m.registers.values()} for m in models))
        ends = set.intersection(*({r.end for r in m.registers.values()} for m in models))
        self._starts = sorted(starts)
        self._ends = sorted(e for e in ends if e <= self._table_bytes)
        self._blocks: dict[tuple[int, int], Block] = {}
        self._lengths: set[int] = set()
        self.block(*tick_block)

    def block(self, start: int, length: int) -> Block:
        """The block a read of ``length`` bytes at ``start`` asks for: itself, or widened until its reply
        length is its own (the same block each time it is asked)."""
        key = (start, length)
        known = self._blocks.get(key)
        if known is not None:
            return known
        first, end = start, start + length
        while end - first in self._lengths:
            later = next((e for e in self._ends if e > end), None)
            earlier = next((s for s in reversed(self._starts) if s < first), None)
            if later is not None:
                end = later
            elif earlier is not None:
                first = earlier
            else:
                raise BusError(
                    f"no block of the servos' control table around {start}..{start + length - 1} has a reply "
                    f"length of its own (taken: {sorted(self._lengths)})"
                )
        block = Block(first, end - first, start - first, length)
        self._blocks[key] = block
        self._lengths.add(block.length)
        return block
