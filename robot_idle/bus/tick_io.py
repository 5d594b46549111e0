"""The per-tick transactions: one group read of present positions (and velocities), one goal write.

The read is the fastest the servos answer (Fast Sync Read, Sync Read, or one read each). A
tick does not wait for a retry: a servo whose status packet is missing or corrupt keeps its
last position (and velocity) for that tick, counted against its joint, and is read again
with the others next tick; ``max_missed_status_in_a_row`` misses in a row stop the robot.
A Fast Sync Read frame that breaks off (a lost or corrupt piece) keeps the pieces before the
break, whose running CRCs check them, and only the servos after it are asked again, by Sync
Read, in the same tick. The start-up read (``read_all``) is the exception: it has no last
value to fall back on, so it retries (``bus.retries``) until every servo answered. Goals are
clamped to the joint limits in encoder ticks and sent in one Sync Write; what was really
sent is returned in radians.
"""

from __future__ import annotations

import enum
import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from robot_idle.bus.channels import BusRegisters, ServoChannel
from robot_idle.bus.hardware_file import BusConfig
from robot_idle.bus.link import Reply, SyncReadResult
from robot_idle.bus.reply_lengths import Block, ReplyLengths
from robot_idle.bus.stats import BusCounters
from robot_idle.bus.tick_codec import JointTicks, RegisterCodec
from robot_idle.bus.transactions import Transactions
from robot_idle.errors import BusError


class ReadMode(str, enum.Enum):
    """How present positions are read each tick."""

    FAST = "fast"  # Fast Sync Read: one request, one status frame for all servos
    SYNC = "sync"  # Sync Read: one request, one status packet per servo
    EACH = "each"  # one read per servo (protocols without Sync Read)

    def describe(self) -> str:
        return {
            ReadMode.FAST: "Fast Sync Read (one status frame per tick)",
            ReadMode.SYNC: "Sync Read (one status packet per servo)",
            ReadMode.EACH: "one read per servo (this protocol has no Sync Read)",
        }[self]


@dataclass(frozen=True)
class StateRead:
    """One tick's joint state and the error byte of every status packet that came."""

    q_rad: np.ndarray
    qd_rad_s: np.ndarray
    errors: Mapping[int, int]


class TickIO:
    """Reads the joints' state and writes their goals, once a tick, with retries and counters."""

    def __init__(
        self,
        channels: Sequence[ServoChannel],
        registers: BusRegisters,
        bus: BusConfig,
        max_missed_in_a_row: int,
        transactions: Transactions,
        counters: BusCounters,
    ) -> None:
        self.channels = tuple(channels)
        self.registers = registers
        self._fast_sync_read = bus.fast_sync_read
        self._retries = bus.retries
        self._max_missed = max_missed_in_a_row
        self._tx = transactions
        self._counters = counters
        self._ids = [ch.servo_id for ch in self.channels]
        self._by_id = {ch.servo_id: ch for ch in self.channels}
        # A tick's conversions, all servos at once (the registers are shared by every servo on the bus).
        big_endian = transactions.link.big_endian
        self._ticks = JointTicks(
            [ch.units for ch in self.channels], [ch.model.velocity_unit_rad_s for ch in self.channels]
        )
        self._position = RegisterCodec(registers.position, big_endian)
        self._velocity = None if registers.velocity is None else RegisterCodec(registers.velocity, big_endian)
        self._goal = RegisterCodec(registers.goal, big_endian)
        self._read_mode = ReadMode.SYNC if transactions.link.has_sync_read else ReadMode.EACH
        #: The blocks of every read the bus repeats (this one's first), each with its own reply length.
        self.reply_lengths = ReplyLengths(
            [ch.model for ch in self.channels], (registers.state_start, registers.state_length)
        )
        self._q = np.zeros(len(self.channels))
        self._qd = np.zeros(len(self.channels))
        self._t_last_read: float | None = None
        self._misses = dict.fromkeys(self._ids, 0)  # misses in a row, per servo id
        self._last_sent: np.ndarray | None = None
        self._last_payload: dict[int, bytes] | None = None  # the last goal write, as sent

    @property
    def read_mode(self) -> ReadMode:
        """How positions are read each tick: fast (one frame), sync (one reply each) or each (one read each)."""
        return self._read_mode

    @property
    def last_sent_rad(self) -> np.ndarray | None:
        """The joint targets of the last write (None before the first)."""
        return None if self._last_sent is None else self._last_sent.copy()

    def choose_read_mode(self) -> None:
        """The fastest read every servo answers, as the file allows (``bus.fast_sync_read``)."""
        link = self._tx.link
        mode = self._fast_sync_read
        if not link.has_sync_read:
            self._read_mode = ReadMode.EACH
            return
        self._read_mode = ReadMode.SYNC
        if mode == "off" or not link.has_fast_sync_read:
            return
        # Firmware without Fast Sync Read ignores the broadcast: probe twice before deciding.
        regs = self.registers
        for _ in range(2):
            result = link.fast_sync_read(regs.state_start, regs.state_length, self._ids)
            if not result.missing and not result.corrupt:
                self._read_mode = ReadMode.FAST
                return
        if mode == "on":
            raise BusError(
                f"{link.port_name}: fast_sync_read is on but the servos do not answer Fast Sync Read "
                "(firmware too old?); set it to auto or off"
            )

    # --- the read -----------------------------------------------------------------------
    def read_state(self, t: float) -> StateRead:
        """Every servo's position (and velocity) from one group read; a servo that did not
        answer keeps its last value this tick (counted; ``raise_if_silent`` says when that has
        gone on too long)."""
        regs = self.registers
        result = self._tx.guard(lambda: self._group_read(regs.state_start, regs.state_length, self._ids))
        return self._take(result.data, result.errors, result.corrupt, t)

    def read_all(self, t: float) -> StateRead:
        """Every servo's state, each one that did not answer asked again up to ``bus.retries``
        times (before the loop starts there is no last value to stand in); BusError naming the
        first servo that stayed silent."""
        link = self._tx.link
        regs = self.registers
        start, length = regs.state_start, regs.state_length
        result = self._tx.guard(lambda: self._group_read(start, length, self._ids))
        data, errors, corrupt = dict(result.data), dict(result.errors), list(result.corrupt)
        failed = [i for i in self._ids if i not in data]
        for _ in range(self._retries):
            if not failed:
                break
            self._counters.retries += 1
            retry = self._tx.guard(functools.partial(link.read_each, start, length, failed))
            data.update(retry.data)
            errors.update(retry.errors)
            corrupt += retry.corrupt
            failed = [i for i in failed if i not in retry.data]
        state = self._take(data, errors, tuple(corrupt), t)
        if failed:
            ch = self._by_id[failed[0]]
            raise BusError(
                f"{link.port_name}: {ch.label()} did not answer the read of its position "
                f"{1 + self._retries} time(s) (bus.retries {self._retries}); check its cable and power"
            )
        return state

    def _take(
        self, data: Mapping[int, bytes], errors: Mapping[int, int], corrupt: Sequence[int], t: float
    ) -> StateRead:
        regs = self.registers
        start, length = regs.state_start, regs.state_length
        for servo_id in corrupt:
            self._counters.count_corrupt(self._by_id[servo_id].joint)
        q_prev = self._q.copy()
        answered = [servo_id in data for servo_id in self._ids]
        for ch, came in zip(self.channels, answered):
            if came:
                self._misses[ch.servo_id] = 0
            else:
                self._misses[ch.servo_id] += 1
                self._counters.count_missing(ch.joint)
        if any(answered):
            # One row per servo; a servo that did not answer gets a row of zeros, decoded and not used.
            blank = bytes(length)
            rows = b"".join(data.get(servo_id, blank) for servo_id in self._ids)
            block = np.frombuffer(rows, dtype=np.uint8).reshape(len(self._ids), length)
            came_mask = np.array(answered)
            q = self._ticks.to_rad(self._position.decode(block, regs.position.address - start))
            self._q[came_mask] = q[came_mask]
            if self._velocity is not None and regs.velocity is not None:
                qd = self._ticks.velocity_to_rad_s(self._velocity.decode(block, regs.velocity.address - start))
                self._qd[came_mask] = qd[came_mask]
        if regs.velocity is None and self._t_last_read is not None and t > self._t_last_read:
            self._qd = (self._q - q_prev) / (t - self._t_last_read)
        self._t_last_read = t
        self._counters.reads += 1
        return StateRead(self._q.copy(), self._qd.copy(), dict(errors))

    def raise_if_silent(self) -> None:
        """BusError naming the first servo that missed ``max_missed_status_in_a_row`` replies in a row."""
        limit = self._max_missed
        for servo_id, count in self._misses.items():
            if count >= limit:
                ch = self._by_id[servo_id]
                raise BusError(
                    f"{self._tx.link.port_name}: {ch.label()} sent no valid status packet {count} times in a row "
                    f"(max_missed_status_in_a_row {limit}); check its cable and power"
                )

    def group_read(self, start: int, length: int) -> SyncReadResult:
        """That block of every servo in one group read, as the tick reads (Fast Sync Read and its
        fallback, Sync Read, or one read each); missing and corrupt replies named, not retried. The
        servos are asked for the block with its own reply length (``reply_lengths``)."""
        block = self.reply_lengths.block(start, length)
        return _wanted(block, self._tx.guard(lambda: self._group_read(block.start, block.length, self._ids)))

    def read_each(self, start: int, length: int, ids: Sequence[int]) -> SyncReadResult:
        """That block of some servos, one read each (a repeated read spread over the ticks), asked
        for with its own reply length."""
        link = self._tx.link
        block = self.reply_lengths.block(start, length)
        return _wanted(block, self._tx.guard(lambda: link.read_each(block.start, block.length, ids)))

    def read_one(self, servo_id: int, start: int, length: int) -> Reply:
        """That block of one servo with the file's retries (``Transactions.transact``), asked for
        with its own reply length."""
        link = self._tx.link
        block = self.reply_lengths.block(start, length)
        reply = self._tx.transact(lambda: link.read(servo_id, block.start, block.length))
        return Reply(block.wanted(reply.data), reply.error)

    def _group_read(self, start: int, length: int, ids: Sequence[int]) -> SyncReadResult:
        link = self._tx.link
        if self._read_mode is ReadMode.FAST:
            result = link.fast_sync_read(start, length, ids)
            if not result.missing and not result.corrupt:
                return result
            # The frame broke off: the pieces before the break are good (checked by their own
            # CRCs); Sync Read, which names who failed, asks the rest.
            self._counters.fast_read_fallbacks += 1
            rest = [i for i in ids if i not in result.data]
            tail = link.sync_read(start, length, rest)
            return SyncReadResult(
                {**result.data, **tail.data},
                {**result.errors, **tail.errors},
                tail.missing,
                result.corrupt + tail.corrupt,  # a piece that failed its CRC is its servo's corrupt reply
            )
        if self._read_mode is ReadMode.SYNC:
            return link.sync_read(start, length, ids)
        return link.read_each(start, length, ids)

    # --- the write ----------------------------------------------------------------------
    def write_goals(self, q_rad: np.ndarray) -> np.ndarray:
        """One Sync Write of goals clamped into the joint limits (in ticks); the angles really sent."""
        link = self._tx.link
        goal = self.registers.goal
        ticks = self._ticks.to_ticks(np.asarray(q_rad, dtype=float))
        sent = self._ticks.to_rad(ticks)
        size = goal.size_bytes
        encoded = self._goal.encode(ticks)
        payload = {servo_id: encoded[k * size : (k + 1) * size] for k, servo_id in enumerate(self._ids)}
        self._tx.guard(lambda: link.sync_write(goal.address, goal.size_bytes, payload))
        self._counters.writes += 1
        self._last_sent = sent.copy()
        self._last_payload = payload
        return sent

    def resend_goals(self) -> bool:
        """The last goal write again, byte for byte (the servos already hold these goals: nothing
        moves, but every servo hears from the host); False before the first write."""
        payload = self._last_payload
        if payload is None:
            return False
        link = self._tx.link
        goal = self.registers.goal
        self._tx.guard(lambda: link.sync_write(goal.address, goal.size_bytes, payload))
        return True


def _wanted(block: Block, result: SyncReadResult) -> SyncReadResult:
    """A group read of ``block`` cut back to the block its caller asked for."""
    if block.wanted_offset == 0 and block.wanted_length == block.length:
        return result
    data = {servo_id: block.wanted(reply) for servo_id, reply in result.data.items()}
    return SyncReadResult(data, result.errors, result.missing, result.corrupt)
