"""The bus side of ``robot-idle identify``: when a sample was taken, and the servos' output held low.

Timing. A position read stamped by the host after it returns is late by the reply's trip
(USB latency timers: up to 16 ms, varying), and an emulated servo coupled to a simulation
that runs behind the wall clock reports motion of an earlier moment than the host's clock
says. Where the servo model has a realtime tick (Dynamixel X: a millisecond counter), the
excited servo is read as one block from its tick to its present position after each goal
write: the position and the time it belongs to come from the same reply, on the servo's own
clock, and the goal written just before it reached the servo by then. Other models fall back
to host stamps.

Torque. The robot hangs and its servos should not be able to hurt it or the stand: during the
excitation every servo's output limit (``monitor.DERATE_REGISTERS``: goal PWM on Dynamixel X,
torque limit on Protocol 1.0 and Feetech) is lowered to what the MuJoCo model says the
excitation needs, with a margin, and put back afterwards whatever happens.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass

import numpy as np

from robot_idle.bus.channels import ServoChannel, span
from robot_idle.bus.link import StatusError
from robot_idle.bus.monitor import DERATE_REGISTERS
from robot_idle.bus.servo_bus import ServoBusBackend
from robot_idle.errors import ConfigError
from robot_idle.runtime.backend import Backend
from robot_idle.runtime.clock import Clock
from robot_idle.servos.catalogue import Register

REALTIME_TICK = "realtime_tick"
REALTIME_TICK_WRAP_MS = 32768  # Dynamixel X: 0..32767 ms


class Sampler:
    """One tick's sample of the excited joint: (time s, every joint's angle in rad)."""

    def sample(self, hold_rad: np.ndarray) -> tuple[float, np.ndarray]:
        raise NotImplementedError


class HostClockSampler(Sampler):
    """All joints read as the loop reads them, stamped by the host's clock when the read returns."""

    def __init__(self, backend: Backend, clock: Clock) -> None:
        self._backend, self._clock = backend, clock

    def sample(self, hold_rad: np.ndarray) -> tuple[float, np.ndarray]:
        q = self._backend.read().q_rad
        return self._clock.now(), np.asarray(q, dtype=float).copy()


class ServoTickSampler(Sampler):
    """The excited servo's realtime tick and present position in one reply (the others: their hold).

    A reply missing (after the file's retries) is a NaN sample, the fit leaves it out; more than the
    file's ``safety.max_missed_status_in_a_row`` in a row stop the excitation, as they stop the loop.
    """

    def __init__(self, backend: ServoBusBackend, channel: ServoChannel, tick: Register) -> None:
        self._backend, self._channel, self._tick = backend, channel, tick
        self._position = channel.model.register("present_position")
        self._start, self._length = span([tick, self._position])
        self._last_ms: int | None = None
        self._elapsed_ms = 0
        self._missed = 0
        self._max_missed = backend.hardware.safety.max_missed_status_in_a_row

    def sample(self, hold_rad: np.ndarray) -> tuple[float, np.ndarray]:
        link, ch = self._backend.link, self._channel
        try:
            reply = self._backend.transactions.transact(lambda: link.read(ch.servo_id, self._start, self._length))
        except StatusError:
            self._missed += 1
            if self._missed > self._max_missed:
                raise
            return math.nan, np.full(len(hold_rad), math.nan)
        self._missed = 0
        ms = link.decode(self._tick, reply.data, self._start)
        ticks = link.decode(self._position, reply.data, self._start)
        if self._last_ms is not None:
            self._elapsed_ms += (ms - self._last_ms) % REALTIME_TICK_WRAP_MS
        self._last_ms = ms
        q = hold_rad.copy()
        q[ch.index] = ch.units.ticks_to_rad(ticks)
        return self._elapsed_ms / 1000.0, q


def sampler_for(backend: Backend, joint: int, clock: Clock) -> Sampler:
    """The servo's own clock where the bus and its model offer one, else the host's."""
    if isinstance(backend, ServoBusBackend):
        channel = backend.channels[joint]
        tick = channel.model.registers.get(REALTIME_TICK)
        if tick is not None:
            return ServoTickSampler(backend, channel, tick)
    return HostClockSampler(backend, clock)


def watchdog_lapses(backend: Backend) -> int:
    """How often the bus was quiet past the servos' watchdog, which stopped them (0 off a servo bus)."""
    return backend.stats().watchdog_lapses if isinstance(backend, ServoBusBackend) else 0


def output_limit_registers(channel: ServoChannel) -> tuple[Register, Register] | None:
    """(output limit, the register it may not exceed) of a servo model, None if it has none."""
    for name, ceiling in DERATE_REGISTERS:
        if channel.model.has(name) and channel.model.has(ceiling):
            return channel.model.register(name), channel.model.register(ceiling)
    return None


@dataclass(frozen=True)
class OutputLimit:
    joint: str
    register: str
    value: int
    ceiling: int
    original: int


@contextlib.contextmanager
def lowered_output_limits(
    backend: Backend, fractions: Mapping[str, float], say: Callable[[str], None] = print
) -> Iterator[list[OutputLimit]]:
    """Each joint's servo output limit at ``fractions[joint]`` of its ceiling inside the block, restored after.

    A backend that is not a servo bus (a simulation) has no registers: nothing is written.
    """
    if not isinstance(backend, ServoBusBackend):
        yield []
        return
    written: list[tuple[ServoChannel, Register, int]] = []
    limits: list[OutputLimit] = []
    missing: list[str] = []
    try:
        for ch in backend.channels:
            fraction = fractions.get(ch.joint)
            if fraction is None:
                continue
            if not 0.0 < fraction <= 1.0:
                raise ConfigError("identify", f"torque limit of {ch.joint}", f"{fraction} is not in (0, 1]")
            registers = output_limit_registers(ch)
            if registers is None:
                missing.append(ch.label())
                continue
            register, ceiling_register = registers
            original = backend.read_value(ch.servo_id, register)
            ceiling = backend.read_value(ch.servo_id, ceiling_register)
            value = max(1, int(round(fraction * ceiling)))
            backend.write_value(ch.servo_id, register, value)
            written.append((ch, register, original))
            limits.append(OutputLimit(ch.joint, register.name, value, ceiling, original))
        if missing:
            say(f"no output-limit register on {', '.join(missing)}: they are excited at full torque")
        yield limits
    finally:
        for ch, register, original in reversed(written):
            backend.write_value(ch.servo_id, register, original)
        if written:
            say(f"output limits restored on {len(written)} servos")
