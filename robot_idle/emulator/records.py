"""What the bus emulator records: every register write the host made, and wire-byte counts."""

from __future__ import annotations

from dataclasses import dataclass

from robot_idle.servos.catalogue import ServoModel


@dataclass(frozen=True)
class RegisterWrite:
    """One host write as a servo received it (before the servo's own rules were applied).

    t_s: time.monotonic() at reception. accepted: False when the servo refused it
    (read-only, EEPROM locked, data limit...). status: the servo's verdict, as text.
    """

    t_s: float
    servo_id: int
    address: int
    data: bytes
    accepted: bool
    status: str

    def covers(self, address: int, size_bytes: int) -> bool:
        return self.address <= address and address + size_bytes <= self.address + len(self.data)

    def register_value(self, model: ServoModel, register_name: str) -> int | None:
        """The value this write put in ``register_name`` (decoded), or None if it did not cover it."""
        register = model.register(register_name)
        if not self.covers(register.address, register.size_bytes):
            return None
        start = register.address - self.address
        chunk = self.data[start : start + register.size_bytes]
        raw = int.from_bytes(chunk, "big" if model.big_endian else "little")
        return register.from_raw(raw)


@dataclass(frozen=True)
class WireCounters:
    """Bytes and packets on the emulated wire since the last reset."""

    host_to_servo_bytes: int = 0
    servo_to_host_bytes: int = 0
    instruction_packets: int = 0
    status_frames: int = 0
    checksum_failures: int = 0
    garbage_bytes: int = 0
    dropped_status: int = 0
    corrupted_status: int = 0
    #: Status frames the host got wrong or not at all: each faulted status packet, but one per
    #: Fast Sync Read frame however many of its pieces were (the host sees one frame fail).
    faulted_frames: int = 0
