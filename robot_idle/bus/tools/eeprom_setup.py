"""What the stack needs in each servo's EEPROM, compared with what is there, and written on request.

Return delay time (the factory 500 us per servo costs 10 ms a tick on a 20-servo bus), the
status return level (answers to every instruction, which the start-up checks rely on),
position mode, and the angle limits of the joint mapped through the file's direction and
offset (rounded inwards, the same ticks the backend clamps to). Writing follows each model's
EEPROM guard: Dynamixel X accepts EEPROM writes with torque off only; Feetech keeps them
past a power cycle only with its Lock register cleared, and it is set again afterwards.
"""

from __future__ import annotations

from dataclasses import dataclass

from robot_idle.bus.channels import ServoChannel
from robot_idle.bus.servo_bus import ServoBusBackend
from robot_idle.errors import BusError
from robot_idle.servos.catalogue import Area, EepromGuard, Protocol, Register, Vendor

# Status return level meaning "answer every instruction", per protocol.
ANSWER_EVERY_INSTRUCTION = {
    Protocol.DYNAMIXEL_2: 2,
    Protocol.DYNAMIXEL_1: 2,
    Protocol.FEETECH_STS: 1,
    Protocol.FEETECH_SCS: 1,
}
# Operating-mode value of position control, where the model has the register.
POSITION_MODE = {Protocol.DYNAMIXEL_2: 3, Protocol.FEETECH_STS: 0}
# Return delay time counts 2 us steps on every supported model.
RETURN_DELAY_STEP_US = 2


@dataclass(frozen=True)
class SettingChange:
    channel: ServoChannel
    register: Register
    current: int
    wanted: int
    why: str

    def describe(self) -> str:
        ch = self.channel
        return f"{ch.joint:18s} id {ch.servo_id:3d}  {self.register.name:20s} {self.current:>6d} -> {self.wanted:<6d} ({self.why})"


def wanted_settings(backend: ServoBusBackend, ch: ServoChannel) -> list[tuple[Register, int, str]]:
    """(register, value, why) for one servo, EEPROM registers only."""
    model = ch.model
    hw = backend.hardware
    out: list[tuple[Register, int, str]] = []

    def want(name: str, value: int, why: str) -> None:
        if model.has(name) and model.register(name).area is Area.EEPROM:
            out.append((model.register(name), value, why))

    want(
        "return_delay_time", hw.bus.return_delay_us // RETURN_DELAY_STEP_US, f"return delay {hw.bus.return_delay_us} us"
    )
    want("status_return_level", ANSWER_EVERY_INSTRUCTION[model.protocol], "answer every instruction")
    if model.protocol in POSITION_MODE:
        want("operating_mode", POSITION_MODE[model.protocol], "position control")
    low, high = ch.units.allowed_ticks()
    joint_range = "the joint's limits through its direction and offset_rad"
    want("min_position_limit", low, joint_range)
    want("max_position_limit", high, joint_range)
    return out


def plan_setup(backend: ServoBusBackend) -> list[SettingChange]:
    """Read every servo's settings; the ones that differ from what the stack needs."""
    changes = []
    for ch in backend.channels:
        for register, value, why in wanted_settings(backend, ch):
            current = backend.read_value(ch.servo_id, register)
            if current != value:
                changes.append(SettingChange(ch, register, current, value, why))
    return changes


def apply_setup(backend: ServoBusBackend, changes: list[SettingChange]) -> None:
    """Write the changes (torque off meanwhile), then read each back."""
    by_servo: dict[int, list[SettingChange]] = {}
    for change in changes:
        by_servo.setdefault(change.channel.servo_id, []).append(change)
    with backend.torque_disabled():
        for servo_id, servo_changes in by_servo.items():
            ch = servo_changes[0].channel
            model = ch.model
            lock = model.register("lock") if model.eeprom_guard is EepromGuard.LOCK_FLAG and model.has("lock") else None
            if lock is not None and model.vendor is Vendor.DYNAMIXEL and backend.read_value(servo_id, lock) == 1:
                raise BusError(
                    f"{backend.port}: {ch.label()} has its EEPROM locked (Lock = 1) until power-off; "
                    "power-cycle the servos and run setup again"
                )
            if lock is not None and model.vendor is Vendor.FEETECH:
                backend.write_value(servo_id, lock, 0)  # unlocked: EEPROM writes survive a power cycle
            for change in servo_changes:
                backend.write_value(servo_id, change.register, change.wanted)
            if lock is not None and model.vendor is Vendor.FEETECH:
                backend.write_value(servo_id, lock, 1)
        for change in changes:
            got = backend.read_value(change.channel.servo_id, change.register)
            if got != change.wanted:
                raise BusError(
                    f"{backend.port}: {change.channel.label()} kept {change.register.name} = {got} "
                    f"after writing {change.wanted}"
                )
