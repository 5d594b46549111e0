"""Faults a test (or a user rehearsing) can inject into a running bus emulator."""

from __future__ import annotations

import math
import random
import threading
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

from robot_idle.emulator.packets import Fate
from robot_idle.errors import BusError

if TYPE_CHECKING:
    from robot_idle.emulator.servo import EmulatedServo


class FaultInjector:
    """Per-servo faults; every method is safe to call while the bus thread runs.

    drop_status / corrupt_status act on that servo's next ``count`` status packets (its
    piece of a Fast Sync Read frame included), or on those after the next ``after`` (e.g.
    ``after=1`` spares a ping's answer and hits the read that follows it). A silenced servo neither hears nor answers,
    as if unplugged. Error bits are in the vendor's encoding (X: Hardware Error Status bits;
    Protocol 1.0 and Feetech: status error byte bits) and stay until set back to 0.
    ``set_rates`` adds random faults on top: each status packet (or piece of one) of any servo
    is dropped or corrupted with the given probabilities, from a seeded generator.
    ``script_status`` gives that servo's next status packets the listed fates in order, before any
    other pending fault (a reply corrupt, then lost: a sequence the counts above cannot order).
    ``delay_status`` holds that servo's next ``count`` status packets back by ``seconds`` on
    top of its return delay (a servo answering late: the replies after it wait too, as on a bus),
    or those after the next ``after`` (a reply late to one read and not to the one before it).
    """

    def __init__(
        self,
        lock: threading.RLock,
        servo: Callable[[int], EmulatedServo],
        all_servos: Callable[[], list[EmulatedServo]],
        vanish: Callable[[], None],
    ) -> None:
        self._lock = lock
        self._servo = servo
        self._all_servos = all_servos
        self._vanish = vanish
        self._drops: dict[int, int] = {}
        self._corruptions: dict[int, int] = {}
        self._spared: dict[int, int] = {}  # status packets sent as usual before pending faults apply
        self._scripts: dict[int, list[Fate]] = {}  # servo id -> the fates of its next status packets, in order
        self._silenced: set[int] = set()
        self._delays: dict[int, list[float]] = {}  # servo id -> extra delays of its next status packets
        self._drop_rate = 0.0
        self._corrupt_rate = 0.0
        self._random = random.Random(0)

    # --- status packets -------------------------------------------------------------------

    def drop_status(self, servo_id: int, count: int = 1, after: int = 0) -> None:
        with self._lock:
            self._servo(servo_id)
            self._drops[servo_id] = self._drops.get(servo_id, 0) + count
            self._spare(servo_id, after)

    def corrupt_status(self, servo_id: int, count: int = 1, after: int = 0) -> None:
        with self._lock:
            self._servo(servo_id)
            self._corruptions[servo_id] = self._corruptions.get(servo_id, 0) + count
            self._spare(servo_id, after)

    def script_status(self, servo_id: int, fates: Sequence[Fate]) -> None:
        with self._lock:
            self._servo(servo_id)
            self._scripts.setdefault(servo_id, []).extend(fates)

    def delay_status(self, servo_id: int, seconds: float, count: int = 1, after: int = 0) -> None:
        if not seconds >= 0.0:
            raise ValueError(f"a status delay must be 0 s or more, got {seconds}")
        if after < 0:
            raise ValueError(f"after must be 0 or more status packets, got {after}")
        with self._lock:
            self._servo(servo_id)
            self._delays.setdefault(servo_id, []).extend([0.0] * after + [float(seconds)] * count)

    def take_delay_s(self, servo_id: int) -> float:
        """The extra delay of this servo's status packet being sent now (0 when none is pending)."""
        with self._lock:
            pending = self._delays.get(servo_id)
            return pending.pop(0) if pending else 0.0

    def _spare(self, servo_id: int, after: int) -> None:
        if after < 0:
            raise ValueError(f"after must be 0 or more status packets, got {after}")
        self._spared[servo_id] = max(self._spared.get(servo_id, 0), after)

    def set_rates(self, drop: float, corrupt: float, seed: int = 0) -> None:
        """Drop a status packet with probability ``drop``, corrupt it with ``corrupt`` (line noise)."""
        if not (0.0 <= drop <= 1.0 and 0.0 <= corrupt <= 1.0 and drop + corrupt <= 1.0):
            raise ValueError(
                f"fault rates must be probabilities summing to at most 1, got drop {drop}, corrupt {corrupt}"
            )
        with self._lock:
            self._drop_rate, self._corrupt_rate = drop, corrupt
            self._random = random.Random(seed)

    def silence(self, servo_id: int) -> None:
        with self._lock:
            self._servo(servo_id)
            self._silenced.add(servo_id)

    def unsilence(self, servo_id: int) -> None:
        with self._lock:
            self._silenced.discard(servo_id)

    def is_silenced(self, servo_id: int) -> bool:
        with self._lock:
            return servo_id in self._silenced

    def next_fate(self, servo_id: int) -> Fate:
        """The bus asks once per status packet; a script first, then pending drops win over corruptions."""
        with self._lock:
            script = self._scripts.get(servo_id)
            if script:
                return script.pop(0)
            if self._spared.get(servo_id, 0) > 0:
                self._spared[servo_id] -= 1
                return Fate.SEND
            if self._drops.get(servo_id, 0) > 0:
                self._drops[servo_id] -= 1
                return Fate.DROP
            if self._corruptions.get(servo_id, 0) > 0:
                self._corruptions[servo_id] -= 1
                return Fate.CORRUPT
            if self._drop_rate or self._corrupt_rate:
                draw = self._random.random()
                if draw < self._drop_rate:
                    return Fate.DROP
                if draw < self._drop_rate + self._corrupt_rate:
                    return Fate.CORRUPT
            return Fate.SEND

    # --- servo conditions -----------------------------------------------------------------

    def set_error_bits(self, servo_id: int, bits: int) -> None:
        with self._lock:
            self._servo(servo_id).inject_error_bits(bits)

    def set_temperature(self, servo_id: int, temperature_c: float) -> None:
        with self._lock:
            self._servo(servo_id).set_temperature(temperature_c)

    def ramp_temperature(self, servo_id: int, rate_c_s: float, ceiling_c: float = math.inf) -> None:
        """Temperature rises at ``rate_c_s`` (until ``ceiling_c``): an overheating servo."""
        with self._lock:
            self._servo(servo_id).ramp_temperature(rate_c_s, ceiling_c)

    def set_voltage(self, voltage_v: float, servo_id: int | None = None) -> None:
        """Supply voltage seen by one servo, or by all of them (a sagging battery) when None."""
        with self._lock:
            servos = self._all_servos() if servo_id is None else [self._servo(servo_id)]
            for servo in servos:
                servo.set_voltage(voltage_v)

    def power_cycle(self, servo_id: int | None = None) -> None:
        """Power off and on: unsaved EEPROM writes (Feetech with Lock set) are lost."""
        with self._lock:
            servos = self._all_servos() if servo_id is None else [self._servo(servo_id)]
            for servo in servos:
                servo.reboot()

    # --- the port ---------------------------------------------------------------------------

    def vanish(self) -> None:
        """The adapter is unplugged: the pty closes, the host's next read/write fails."""
        self._vanish()

    def clear(self) -> None:
        """Forget pending drops, corruptions, scripts and silences (conditions stay as set)."""
        with self._lock:
            self._drops.clear()
            self._corruptions.clear()
            self._spared.clear()
            self._scripts.clear()
            self._silenced.clear()
            self._delays.clear()


def unknown_servo(servo_id: int, known: list[int], port: str) -> BusError:
    return BusError(f"emulator on {port}: no servo with id {servo_id}; ids on this bus: {known}")
