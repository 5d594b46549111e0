"""One emulated servo: its control-table memory and the rules a real one applies to it.

The memory is initialised from the catalogue defaults and holds bytes exactly as they go
on the wire (big-endian words for Feetech SCS). Host writes go through ``host_write``,
which applies the servo's own rules: read-only registers, the EEPROM guard (torque off on
Dynamixel X; the Lock flag elsewhere), goal-position limits, the shutdown latch and the
bus watchdog. The present position either follows the goal at the model's no-load speed
(a rate-limited motion model) or is supplied from outside (``drive_externally``), which is
how the MuJoCo coupling makes the servo follow physics.

Not thread-safe on its own: the bus serialises every call under its lock. The hot paths
(``advance``, ``set_external_state``, reads) touch only the registers that change.
"""

from __future__ import annotations

import enum
import math
import time
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Literal

from robot_idle.servos.catalogue import Area, EepromGuard, Protocol, Register, ServoModel, Vendor


class WriteStatus(enum.Enum):
    """What a servo made of a host write; each protocol maps it to its error byte."""

    OK = "ok"
    READ_ONLY = "read_only"
    EEPROM_LOCKED = "eeprom_locked"  # EEPROM write refused (torque on, or Lock set)
    OUT_OF_TABLE = "out_of_table"  # address range beyond the control table
    DATA_LIMIT = "data_limit"  # goal outside the position limits, refused
    CLAMPED = "clamped"  # goal outside the position limits, clamped
    DATA_RANGE = "data_range"  # value not allowed (id, baud, watchdog-blocked goal)

    @property
    def accepted(self) -> bool:
        return self in (WriteStatus.OK, WriteStatus.CLAMPED)


# Fault bits with the same value in every vendor's encoding (X: Hardware Error Status;
# Protocol 1.0 and Feetech: the status packet's error byte / Feetech's Status register).
VOLTAGE_ERROR_BIT = 0x01
OVERHEAT_ERROR_BIT = 0x04
OVERLOAD_ERROR_BIT = 0x20

# Protocol 1.0 "Lock": once set, only this address range stays writable until power-off.
_P1_LOCKED_WRITABLE = range(24, 36)

_GOAL_REGISTERS = frozenset({"goal_position", "goal_velocity", "goal_pwm", "goal_current"})
_BUS_WATCHDOG_FIRED = 0xFF
_BUS_WATCHDOG_UNIT_S = 0.020


@dataclass(frozen=True)
class ServoSnapshot:
    """A servo's state in physical units, for tests and tools."""

    servo_id: int
    position_tick: float
    goal_tick: int
    torque_enabled: bool
    temperature_c: float
    voltage_v: float
    error_bits: int
    shut_down: bool
    watchdog_fired: bool


class EmulatedServo:
    """A servo of ``model`` answering to ``servo_id`` (written into its ID register)."""

    def __init__(
        self,
        model: ServoModel,
        servo_id: int,
        *,
        baud_bps: int | None = None,
        position_tick: float | None = None,
        temperature_c: float = 30.0,
        voltage_v: float | None = None,
    ) -> None:
        self.model = model
        self._order: Literal["big", "little"] = "big" if model.big_endian else "little"
        self._memory = bytearray(model.table_size_bytes)
        self._register_at: list[Register | None] = [None] * len(self._memory)
        for register in model.registers.values():
            for address in range(register.address, register.end):
                self._register_at[address] = register
            self._put(register, register.default)
        # Registers every catalogued model has (a model without one fails here, naming it) ...
        reg = model.register
        self._id, self._baud = reg("id"), reg("baud_rate")
        self._torque, self._goal = reg("torque_enable"), reg("goal_position")
        self._present_position, self._present_velocity = reg("present_position"), reg("present_velocity")
        self._moving = reg("moving")
        self._present_temperature, self._present_voltage = reg("present_temperature"), reg("present_input_voltage")
        self._temperature_limit = reg("temperature_limit")
        self._min_voltage, self._max_voltage = reg("min_voltage_limit"), reg("max_voltage_limit")
        self._min_position, self._max_position = reg("min_position_limit"), reg("max_position_limit")
        self._shutdown = reg("shutdown")
        # ... and those only some series have (None where absent).
        optional = model.registers.get
        self._realtime_tick, self._hardware_error = optional("realtime_tick"), optional("hardware_error_status")
        self._watchdog, self._lock = optional("bus_watchdog"), optional("lock")
        self._registered = optional("registered_instruction")
        self._speed_limits = [r for r in (optional("profile_velocity"), optional("moving_speed")) if r is not None]
        self._put(self._id, servo_id)
        if baud_bps is not None:
            self._put(self._baud, model.baud_register_value(baud_bps))
        self._persisted = bytes(self._memory)
        start = float(model.centre_tick if position_tick is None else position_tick)
        self._position_tick = start
        self._velocity_tick_s = 0.0
        self._velocity_unit_tick_s = model.velocity_unit_rad_s / model.rad_per_tick
        self._temperature_c = temperature_c
        self._temperature_rate_c_s = 0.0
        self._temperature_ceiling_c = math.inf
        self._voltage_v = model.nominal_voltage_v if voltage_v is None else voltage_v
        self._injected_error_bits = 0
        self._shut_down = False
        self._external = False
        self._external_clock = False  # the realtime tick follows set_external_state's time
        self._last_advance_s: float | None = None
        self._last_rx_s = time.monotonic()
        self._p1_locked = False
        self._pending: tuple[int, bytes] | None = None
        self._boot_s = time.monotonic()
        self._hold_position()
        self._refresh_conditions()
        self._refresh_motion()

    # --- identity -------------------------------------------------------------------------

    @property
    def servo_id(self) -> int:
        return self._get(self._id)

    @property
    def baud_bps(self) -> int | None:
        """Bits per second its baud-rate register selects (None: value not in the table)."""
        return self.model.baud_rates.get(self._get(self._baud))

    @property
    def protocol(self) -> Protocol:
        return self.model.protocol

    # --- register access in values ----------------------------------------------------------

    def value(self, register_name: str) -> int:
        """A register's current value, decoded (byte order and sign encoding applied)."""
        return self._get(self.model.register(register_name))

    def set_value(self, register_name: str, value: int) -> None:
        """Set a register from outside the protocol (tests, fault injection); no rules applied."""
        self._put(self.model.register(register_name), value)
        self._refresh_conditions()

    def _get(self, register: Register) -> int:
        return register.from_raw(int.from_bytes(self._memory[register.address : register.end], self._order))

    def _put(self, register: Register, value: int) -> None:
        raw = register.to_raw(int(value))
        self._memory[register.address : register.end] = raw.to_bytes(register.size_bytes, self._order)

    # --- host access ------------------------------------------------------------------------

    def host_read(self, address: int, length: int) -> bytes | None:
        """Bytes at ``address``; None when the range leaves the control table."""
        if length < 1 or address < 0 or address + length > len(self._memory):
            return None
        return bytes(self._memory[address : address + length])

    def host_write(self, address: int, data: bytes) -> WriteStatus:
        """Apply a host write with the servo's rules; a refused write changes nothing."""
        end = address + len(data)
        if not data or address < 0 or end > len(self._memory):
            return WriteStatus.OUT_OF_TABLE
        touched = {r.name: r for r in self._register_at[address:end] if r is not None}
        refusal = self._refusal(touched, address, end)
        if refusal is not None:
            return refusal
        before = bytes(self._memory)
        torque_before = self._get(self._torque)
        self._memory[address:end] = data
        status = self._apply_rules(touched, torque_before)
        if not status.accepted:
            self._memory[:] = before
            return status
        self._persist_eeprom(touched.values())
        self._refresh_conditions()
        return status

    def _refusal(self, touched: dict[str, Register], address: int, end: int) -> WriteStatus | None:
        if any(not r.writable for r in touched.values()):
            return WriteStatus.READ_ONLY
        if self._p1_locked and any(a not in _P1_LOCKED_WRITABLE for a in range(address, end)):
            return WriteStatus.EEPROM_LOCKED
        writes_eeprom = any(r.area is Area.EEPROM for r in touched.values())
        if writes_eeprom and self.model.eeprom_guard is EepromGuard.TORQUE_OFF and self._get(self._torque):
            return WriteStatus.EEPROM_LOCKED
        if self._watchdog_fired() and not _GOAL_REGISTERS.isdisjoint(touched):
            return WriteStatus.DATA_RANGE
        return None

    def _apply_rules(self, touched: dict[str, Register], torque_before: int) -> WriteStatus:
        if "id" in touched and not 0 <= self._get(self._id) <= 252:
            return WriteStatus.DATA_RANGE
        if "baud_rate" in touched and self._get(self._baud) not in self.model.baud_rates:
            return WriteStatus.DATA_RANGE
        status = self._limit_goal() if "goal_position" in touched else WriteStatus.OK
        if "torque_enable" in touched:
            wanted = self._get(self._torque)
            if wanted and self._shut_down:
                self._put(self._torque, 0)  # a shut-down servo stays limp
            elif wanted and not torque_before:
                self._hold_position()  # torque on holds where it is, no jump
        if "bus_watchdog" in touched:
            self._last_rx_s = time.monotonic()
        if (
            self._lock is not None
            and "lock" in touched
            and self.protocol is Protocol.DYNAMIXEL_1
            and self._get(self._lock)
        ):
            self._p1_locked = True
        return status

    def _limit_goal(self) -> WriteStatus:
        goal = self._get(self._goal)
        low, high = self.position_limits()
        if low <= goal <= high:
            return WriteStatus.OK
        if self.protocol is Protocol.DYNAMIXEL_2:
            return WriteStatus.DATA_LIMIT  # X series refuse it (Data Limit Error)
        self._put(self._goal, min(max(goal, low), high))
        return WriteStatus.CLAMPED

    def _persist_eeprom(self, touched: Iterable[Register]) -> None:
        # Feetech keeps EEPROM writes made while Lock = 1 only until power-off.
        if self.model.vendor is Vendor.FEETECH and self._lock is not None and self._get(self._lock):
            return
        persisted = bytearray(self._persisted)
        for register in touched:
            if register.area is Area.EEPROM:
                persisted[register.address : register.end] = self._memory[register.address : register.end]
        self._persisted = bytes(persisted)

    def position_limits(self) -> tuple[int, int]:
        """(min, max) goal ticks the limit registers allow."""
        low, high = self._get(self._min_position), self._get(self._max_position)
        return (low, high) if low <= high else (high, low)

    # --- instructions beyond read/write --------------------------------------------------------

    def register_write(self, address: int, data: bytes) -> WriteStatus:
        """REG WRITE: hold the write until ACTION."""
        if not data or address < 0 or address + len(data) > len(self._memory):
            return WriteStatus.OUT_OF_TABLE
        self._pending = (address, bytes(data))
        if self._registered is not None:
            self._put(self._registered, 1)
        return WriteStatus.OK

    def take_registered_write(self) -> tuple[int, bytes] | None:
        """ACTION: the held write (cleared), or None."""
        pending, self._pending = self._pending, None
        if self._registered is not None:
            self._put(self._registered, 0)
        return pending

    def reboot(self) -> None:
        """Power-on reset: EEPROM as persisted, RAM to defaults, latches cleared; the shaft stays."""
        self._memory[:] = self._persisted
        for register in self.model.registers.values():
            if register.area is Area.RAM:
                self._put(register, register.default)
        self._shut_down = False
        self._p1_locked = False
        self._pending = None
        self._boot_s = self._last_rx_s = time.monotonic()
        self._hold_position()
        self._refresh_conditions()
        self._refresh_motion()

    def factory_reset(self, keep_id: bool, keep_baud: bool) -> None:
        """Every register to its factory default (optionally keeping ID and baud rate)."""
        servo_id, baud = self._get(self._id), self._get(self._baud)
        for register in self.model.registers.values():
            self._put(register, register.default)
        if keep_id:
            self._put(self._id, servo_id)
        if keep_baud:
            self._put(self._baud, baud)
        self._persisted = bytes(self._memory)
        self.reboot()

    # --- physics and sensors ------------------------------------------------------------------

    def heard_from_host(self, now_s: float) -> None:
        """An instruction for this servo arrived (feeds the bus watchdog)."""
        self._last_rx_s = now_s

    def drive_externally(self, enabled: bool = True) -> None:
        """Present position comes from ``set_external_state`` instead of the motion model."""
        self._external = enabled
        if not enabled:
            self._external_clock = False

    def set_external_state(self, position_tick: float, velocity_tick_s: float, t_s: float | None = None) -> None:
        """Position and velocity from outside; with ``t_s`` (the outside physics' time, s) the realtime
        tick runs on that clock: a real servo's tick counts the time of the motion it reports, and a
        simulation that runs slower than the wall clock is that motion's time."""
        self._position_tick = position_tick
        self._velocity_tick_s = velocity_tick_s
        if t_s is not None and self._realtime_tick is not None:
            self._external_clock = True
            self._put(self._realtime_tick, round(t_s * 1000) % 32768)
        self._refresh_motion()

    def goal_tick(self) -> int:
        return self._get(self._goal)

    def torque_enabled(self) -> bool:
        return bool(self._get(self._torque))

    def set_temperature(self, temperature_c: float) -> None:
        self._temperature_c = temperature_c
        self._temperature_rate_c_s = 0.0
        self._refresh_conditions()

    def ramp_temperature(self, rate_c_s: float, ceiling_c: float = math.inf) -> None:
        """Temperature rises at ``rate_c_s`` until ``ceiling_c`` (an overheating servo)."""
        self._temperature_rate_c_s = rate_c_s
        self._temperature_ceiling_c = ceiling_c

    def set_voltage(self, voltage_v: float) -> None:
        self._voltage_v = voltage_v
        self._refresh_conditions()

    def inject_error_bits(self, bits: int) -> None:
        """Error bits in the vendor's own encoding, held until cleared with 0."""
        self._injected_error_bits = bits & 0xFF
        self._refresh_conditions()

    def advance(self, now_s: float) -> None:
        """Bring motion, temperature, watchdog and sensor registers up to ``now_s``."""
        last = self._last_advance_s
        self._last_advance_s = now_s
        dt = 0.0 if last is None else now_s - last
        if dt <= 0.0:
            return
        if self._temperature_rate_c_s:
            before = round(self._temperature_c)
            self._temperature_c = min(
                self._temperature_ceiling_c, self._temperature_c + self._temperature_rate_c_s * dt
            )
            if round(self._temperature_c) != before:
                self._refresh_conditions()
        if self._watchdog is not None:
            self._check_watchdog(now_s)
        if not self._external:
            self._move(dt)
        if self._realtime_tick is not None and not self._external_clock:
            self._put(self._realtime_tick, int((now_s - self._boot_s) * 1000) % 32768)

    def _move(self, dt: float) -> None:
        if not self._get(self._torque):
            if self._velocity_tick_s:
                self._velocity_tick_s = 0.0
                self._refresh_motion()
            return
        error = self._get(self._goal) - self._position_tick
        if not error and not self._velocity_tick_s:
            return
        max_step = self._speed_limit_rad_s() / self.model.rad_per_tick * dt
        step = max(-max_step, min(max_step, error))
        self._position_tick += step
        self._velocity_tick_s = step / dt
        self._refresh_motion()

    def _speed_limit_rad_s(self) -> float:
        limit = self.model.no_load_speed_rad_s
        for register in self._speed_limits:
            setting = self._get(register)
            if setting > 0:
                limit = min(limit, setting * self.model.velocity_unit_rad_s)
        return limit

    def _check_watchdog(self, now_s: float) -> None:
        if self._watchdog is None:
            return
        setting = self._get(self._watchdog)
        if setting in (0, _BUS_WATCHDOG_FIRED) or not self._get(self._torque):
            return
        if now_s - self._last_rx_s > setting * _BUS_WATCHDOG_UNIT_S:
            self._put(self._watchdog, _BUS_WATCHDOG_FIRED)  # reads back as -1 on X
            self._hold_position()  # stop where it is

    def _watchdog_fired(self) -> bool:
        return self._watchdog is not None and self._get(self._watchdog) == _BUS_WATCHDOG_FIRED

    def _hold_position(self) -> None:
        low, high = self.position_limits()
        self._put(self._goal, min(max(round(self._position_tick), low), high))

    def error_bits(self) -> int:
        """Present fault bits (voltage, overheat, injected), vendor encoding."""
        bits = self._injected_error_bits
        volts_x10 = round(self._voltage_v * 10)
        if not self._get(self._min_voltage) <= volts_x10 <= self._get(self._max_voltage):
            bits |= VOLTAGE_ERROR_BIT
        if round(self._temperature_c) > self._get(self._temperature_limit):  # the reading, whole degrees
            bits |= OVERHEAT_ERROR_BIT
        return bits

    def _refresh_conditions(self) -> None:
        """Fault bits, the shutdown latch, temperature and voltage registers."""
        bits = self.error_bits()
        tripped = bool(bits & self._get(self._shutdown))
        # X series latch a shutdown until reboot; 1.0 and Feetech release once the cause is gone.
        self._shut_down = (self._shut_down or tripped) if self.protocol is Protocol.DYNAMIXEL_2 else tripped
        if self._shut_down and self._get(self._torque):
            self._put(self._torque, 0)
        if self._hardware_error is not None:
            self._put(self._hardware_error, bits)
        self._put(self._present_temperature, round(self._temperature_c))
        self._put(self._present_voltage, round(self._voltage_v * 10))

    def _refresh_motion(self) -> None:
        """Present position, velocity and the moving flag."""
        self._put(self._present_position, round(self._position_tick))
        self._put(self._present_velocity, round(self._velocity_tick_s / self._velocity_unit_tick_s))
        self._put(self._moving, int(abs(self._velocity_tick_s) > 1e-6))

    @property
    def shut_down(self) -> bool:
        """A shutdown condition latched: torque stays off until reboot."""
        return self._shut_down

    def snapshot(self) -> ServoSnapshot:
        return ServoSnapshot(
            servo_id=self.servo_id,
            position_tick=self._position_tick,
            goal_tick=self.goal_tick(),
            torque_enabled=self.torque_enabled(),
            temperature_c=self._temperature_c,
            voltage_v=self._voltage_v,
            error_bits=self.error_bits(),
            shut_down=self._shut_down,
            watchdog_fired=self._watchdog_fired(),
        )
