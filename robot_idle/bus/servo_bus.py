"""The servo-bus backend shared by every vendor.

Two layers:
- ``ServoLink``: what a vendor SDK offers, in bytes and ids (ping, read, write, sync write,
  sync read, fast sync read, broadcast). ``dynamixel.py`` and ``feetech.py`` implement it.
- ``ServoBusBackend``: everything else, written once: radians <-> ticks per joint, clamps that
  return what was really sent, one sync write of goal positions and one sync read of present
  positions per tick, low-rate monitoring of temperature, voltage and error status spread
  over ticks, bounded retries with counters, a safe stop after too many missing status
  packets in a row, ``torque_disabled()``, ping-all at start, the bus watchdog where the model
  has one. The loop sees only ``read() -> Measured`` and ``write(q) -> sent``.
"""

from __future__ import annotations

import abc
import contextlib
import enum
import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from robot_idle.bus.guarded_port import PortLost
from robot_idle.bus.hardware_file import HardwareConfig, joint_units
from robot_idle.bus.health import HealthReading, ServoHealth, Verdict
from robot_idle.errors import BusError, ConfigError, ServoFault
from robot_idle.imu.sources import ImuSource, NoImu
from robot_idle.runtime.backend import Backend
from robot_idle.runtime.clock import Clock, MonotonicClock
from robot_idle.runtime.measured import Measured
from robot_idle.servos.catalogue import Register, ServoModel, UnknownServoModel, Vendor, catalogue
from robot_idle.servos.units import JointUnits

# Present-voltage registers count 0.1 V on every supported model; temperatures are in C.
VOLTAGE_STEP_V = 0.1
# A watchdog step on the Dynamixel X series.
WATCHDOG_STEP_MS = 20
# At most this many servos are monitored in one tick, so a late loop does not stall.
MAX_MONITORED_PER_TICK = 2
# The error-status register joins the monitoring read if it costs at most this many extra bytes.
MONITOR_GAP_BYTES = 4
# Registers that limit a servo's output, in order of preference, for derating.
# (output limit, the register it may not exceed): Dynamixel X, AX/MX, Feetech STS.
DERATE_REGISTERS = (("goal_pwm", "pwm_limit"), ("torque_limit", "max_torque"), ("torque_limit", "max_torque_limit"))
# The watchdog is re-armed when the host was quiet for this fraction of it (it may have fired).
WATCHDOG_REARM_FRACTION = 0.7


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


class StatusFailure(enum.Enum):
    MISSING = "missing"  # no reply in time
    CORRUPT = "corrupt"  # bad CRC/checksum or truncated


class StatusError(BusError):
    """One servo's status packet did not arrive (missing) or failed its check (corrupt)."""

    def __init__(self, port: str, servo_id: int, kind: StatusFailure, what: str) -> None:
        self.servo_id = servo_id
        self.kind = kind
        super().__init__(f"{port}: servo {servo_id}: status packet {kind.value} ({what})")


@dataclass(frozen=True)
class Reply:
    """A status packet's payload and error byte."""

    data: bytes
    error: int


@dataclass(frozen=True)
class SyncReadResult:
    """What a group read returned: payload and error byte per id that answered."""

    data: Mapping[int, bytes]
    errors: Mapping[int, int]
    missing: tuple[int, ...]
    corrupt: tuple[int, ...]


@dataclass(frozen=True)
class ErrorByte:
    """A status packet's error byte, decoded by the vendor.

    alert: the servo flags a hardware error to be read from its error-status register.
    faults: hardware faults named by the byte itself (Protocol 1.0, Feetech).
    refused: why the instruction was refused, if it was (range, checksum, access...).
    """

    alert: bool
    faults: tuple[str, ...]
    refused: str | None


class ServoLink(abc.ABC):
    """A vendor SDK's transactions on one port, in ids and raw bytes."""

    vendor: Vendor
    #: The link can read a register block from many servos with one request.
    has_sync_read: bool = True
    #: The link can ask for all replies in one status frame (Dynamixel 2.0 Fast Sync Read).
    has_fast_sync_read: bool = False

    def __init__(self, port: str, baud_bps: int, status_timeout_ms: float, big_endian: bool = False) -> None:
        self.port_name = port
        self.baud_bps = baud_bps
        self.status_timeout_ms = status_timeout_ms
        self.big_endian = big_endian

    @abc.abstractmethod
    def open(self) -> None:
        """Open the port at the baud rate; BusError naming the port on failure."""

    @abc.abstractmethod
    def close(self) -> None: ...

    @abc.abstractmethod
    def ping(self, servo_id: int) -> int | None:
        """The model number of ``servo_id``, or None if it does not answer."""

    def broadcast_ping(self) -> dict[int, int] | None:
        """id -> model number of every servo in one broadcast, or None if the protocol has none."""
        return None

    @abc.abstractmethod
    def read(self, servo_id: int, address: int, length: int) -> Reply: ...

    @abc.abstractmethod
    def write(self, servo_id: int, address: int, data: bytes) -> Reply: ...

    @abc.abstractmethod
    def write_no_reply(self, servo_id: int, address: int, data: bytes) -> None:
        """Write without waiting for a status packet (for the id and baud registers, whose
        answer comes from the new id or at the new rate)."""

    @abc.abstractmethod
    def broadcast_write(self, address: int, data: bytes) -> None:
        """Write to every servo at once; nobody answers."""

    @abc.abstractmethod
    def sync_write(self, address: int, length: int, payload: Mapping[int, bytes]) -> None: ...

    def sync_read(self, address: int, length: int, ids: Sequence[int]) -> SyncReadResult:
        """One request, one reply per id (the default: one read per servo)."""
        return self.read_each(address, length, ids)

    def fast_sync_read(self, address: int, length: int, ids: Sequence[int]) -> SyncReadResult:
        raise BusError(f"{self.port_name}: this protocol has no fast sync read")

    def read_each(self, address: int, length: int, ids: Sequence[int]) -> SyncReadResult:
        """The fallback for protocols without sync read, and the retry of a failed one."""
        data: dict[int, bytes] = {}
        errors: dict[int, int] = {}
        missing: list[int] = []
        corrupt: list[int] = []
        for servo_id in ids:
            try:
                reply = self.read(servo_id, address, length)
            except StatusError as exc:
                (missing if exc.kind is StatusFailure.MISSING else corrupt).append(servo_id)
                continue
            data[servo_id] = reply.data
            errors[servo_id] = reply.error
        return SyncReadResult(data, errors, tuple(missing), tuple(corrupt))

    @abc.abstractmethod
    def set_status_timeout_ms(self, timeout_ms: float) -> None:
        """Wait this long for a status packet beyond its wire time (e.g. for a slow adapter)."""

    @abc.abstractmethod
    def decode_error_byte(self, error: int) -> ErrorByte: ...

    @abc.abstractmethod
    def hardware_error_names(self, value: int) -> tuple[str, ...]:
        """Names of the bits set in the model's hardware-error-status register."""

    @property
    @abc.abstractmethod
    def tx_bytes(self) -> int: ...

    @property
    @abc.abstractmethod
    def rx_bytes(self) -> int: ...

    @abc.abstractmethod
    def release(self) -> None:
        """Free the port after a transaction was interrupted (Ctrl-C midway)."""

    # --- values <-> bytes in the link's byte order ------------------------------------------
    def encode(self, register: Register, value: int) -> bytes:
        return register.to_raw(int(value)).to_bytes(register.size_bytes, "big" if self.big_endian else "little")

    def decode(self, register: Register, data: bytes, start_address: int | None = None) -> int:
        offset = 0 if start_address is None else register.address - start_address
        chunk = bytes(data[offset : offset + register.size_bytes])
        if len(chunk) != register.size_bytes:
            raise BusError(f"{self.port_name}: short reply for {register.name}")
        return register.from_raw(int.from_bytes(chunk, "big" if self.big_endian else "little"))


@dataclass(frozen=True)
class ServoChannel:
    """One joint's servo on the bus."""

    index: int
    joint: str
    servo_id: int
    model: ServoModel
    units: JointUnits

    def label(self) -> str:
        return f"servo {self.servo_id} ({self.joint}, {self.model.name})"


@dataclass(frozen=True)
class BusStats:
    """Counters for the run report."""

    reads: int
    writes: int
    read_mode: str
    retries: int
    missing_status: Mapping[str, int]
    corrupt_status: Mapping[str, int]
    fast_read_fallbacks: int
    monitor_samples: int
    derated: tuple[str, ...]
    warnings: tuple[str, ...]
    tx_bytes: int
    rx_bytes: int
    last_health: Mapping[str, Mapping[str, float]]
    watchdog_rearms: int


@dataclass(frozen=True)
class StartupCheck:
    """What ping-all found."""

    found: Mapping[int, str]
    firmware: Mapping[int, int]


def build_channels(
    hardware: HardwareConfig,
    hardware_file: str,
    joint_names: Sequence[str],
    lower_rad: np.ndarray,
    upper_rad: np.ndarray,
) -> tuple[ServoChannel, ...]:
    """One channel per joint in the loop's joint order; the joint range must fit the encoder."""
    units = joint_units(hardware, hardware_file, joint_names, lower_rad, upper_rad)
    return tuple(
        ServoChannel(index, joint, hardware.joints[joint].id, hardware.servo_model(joint), units[joint])
        for index, joint in enumerate(joint_names)
    )


def _shared_register(channels: Sequence[ServoChannel], name: str, hardware_file: str) -> Register:
    """The register every servo on the bus has at the same address and size."""
    first = channels[0].model.register(name)
    for ch in channels[1:]:
        other = ch.model.register(name)
        if (other.address, other.size_bytes) != (first.address, first.size_bytes):
            raise ConfigError(
                hardware_file,
                f"joints.{ch.joint}.model",
                f"{ch.model.name} keeps {name} at {other.address} ({other.size_bytes} bytes) but "
                f"{channels[0].model.name} at {first.address} ({first.size_bytes} bytes); one bus needs one control-table layout",
            )
    return first


def _span(registers: Sequence[Register]) -> tuple[int, int]:
    start = min(r.address for r in registers)
    return start, max(r.end for r in registers) - start


class ServoBusBackend(Backend):
    """A robot on one serial servo bus, seen by the loop in radians."""

    def __init__(
        self,
        hardware: HardwareConfig,
        hardware_file: str,
        joint_names: Sequence[str],
        lower_rad: np.ndarray,
        upper_rad: np.ndarray,
        *,
        port: str | None = None,
        imu: ImuSource | None = None,
        clock: Clock | None = None,
        say: Callable[[str], None] = print,
    ) -> None:
        self.hardware = hardware
        self.hardware_file = hardware_file
        self.port = port or hardware.bus.port
        self._joint_names = tuple(joint_names)
        self._clock = clock or MonotonicClock()
        self._imu = imu or NoImu()
        self._say = say
        self.channels = build_channels(hardware, hardware_file, joint_names, lower_rad, upper_rad)
        self._ids = [ch.servo_id for ch in self.channels]
        self._by_id = {ch.servo_id: ch for ch in self.channels}
        self.link = self.make_link()

        self._goal = _shared_register(self.channels, "goal_position", hardware_file)
        self._position = _shared_register(self.channels, "present_position", hardware_file)
        self._torque = _shared_register(self.channels, "torque_enable", hardware_file)
        state = [self._position]
        if hardware.bus.read_velocity:
            self._velocity: Register | None = _shared_register(self.channels, "present_velocity", hardware_file)
            state.append(self._velocity)
        else:
            self._velocity = None
        self._state_start, self._state_length = _span(state)
        self._monitor_registers = self._choose_monitor_registers(hardware_file)
        self._health = {ch.servo_id: ServoHealth(ch.servo_id, ch.joint, hardware.safety) for ch in self.channels}

        self._read_mode = ReadMode.SYNC if self.link.has_sync_read else ReadMode.EACH
        self._q = np.zeros(len(self.channels))
        self._qd = np.zeros(len(self.channels))
        self._t_last_read: float | None = None
        self._misses = {ch.servo_id: 0 for ch in self.channels}
        self._missing_total = {ch.joint: 0 for ch in self.channels}
        self._corrupt_total = {ch.joint: 0 for ch in self.channels}
        self._reads = 0
        self._writes = 0
        self._retries = 0
        self._fast_fallbacks = 0
        self._monitor_samples = 0
        self._monitor_next = 0
        self._monitor_due_s: float | None = None
        self._warnings: dict[str, int] = {}  # message -> how many times it happened
        self._last_io_s: float | None = None
        self._watchdog_rearms = 0
        self._derated: list[str] = []
        self._torque_on = False
        self._watchdog_armed = False
        self._last_sent: np.ndarray | None = None
        self._connected = False
        self._port_lost = False

    def _choose_monitor_registers(self, hardware_file: str) -> list[Register]:
        """Voltage and temperature, plus the error-status register when it sits right beside them.

        Every status packet already carries the error byte (its alert bit on Dynamixel 2.0, the
        fault bits themselves elsewhere) and is checked each tick; a separate read of a distant
        error-status register at the low rate would only double the monitoring traffic.
        """
        registers = [
            _shared_register(self.channels, name, hardware_file)
            for name in ("present_input_voltage", "present_temperature")
            if all(ch.model.has(name) for ch in self.channels)
        ]
        if registers and all(ch.model.has("hardware_error_status") for ch in self.channels):
            error_status = _shared_register(self.channels, "hardware_error_status", hardware_file)
            _start, length = _span(registers)
            if _span([*registers, error_status])[1] <= length + MONITOR_GAP_BYTES:
                registers.append(error_status)
        return registers

    @abc.abstractmethod
    def make_link(self) -> ServoLink:
        """The vendor's link for this file's bus (port, baud, protocol, byte order)."""

    # --- Backend interface ----------------------------------------------------------------
    @property
    def joint_names(self) -> tuple[str, ...]:
        return self._joint_names

    @property
    def clock(self) -> Clock:
        return self._clock

    @property
    def imu_source(self) -> ImuSource:
        return self._imu

    @property
    def port_lost(self) -> bool:
        """True once the serial port vanished: nothing more can be sent."""
        return self._port_lost

    def read(self) -> Measured:
        t = self._clock.now()
        self._keep_watchdog(t)
        q, qd = self._read_state(t)
        self._monitor_step(t)
        imu = self._imu.latest(t)
        return Measured(t_s=t, q_rad=q, qd_rad_s=qd, imu=imu)

    def write(self, q_target_rad: np.ndarray) -> np.ndarray:
        q = np.asarray(q_target_rad, dtype=float)
        if q.shape != (len(self.channels),) or not np.all(np.isfinite(q)):
            raise BusError(f"{self.port}: write() needs {len(self.channels)} finite joint targets, got {q.shape}")
        self._keep_watchdog(self._clock.now())
        sent = np.empty_like(q)
        payload: dict[int, bytes] = {}
        for ch in self.channels:
            ticks = ch.units.rad_to_ticks(float(q[ch.index]))
            payload[ch.servo_id] = self.link.encode(self._goal, ticks)
            sent[ch.index] = ch.units.ticks_to_rad(ticks)
        self._guard(lambda: self.link.sync_write(self._goal.address, self._goal.size_bytes, payload))
        self._writes += 1
        self._last_sent = sent.copy()
        return sent

    @property
    def last_sent_rad(self) -> np.ndarray | None:
        """The joint targets of the last write (None before the first)."""
        return None if self._last_sent is None else self._last_sent.copy()

    def close(self) -> None:
        """Torque off if the file says so, disarm the watchdog, release port and IMU."""
        try:
            if self._connected and not self._port_lost:
                self.link.release()
                if self.hardware.shutdown.torque_off:
                    self.torque_off()
                elif self._watchdog_armed:
                    self.disarm_watchdog()  # torque stays on: let a later run write goals again
        except BusError as exc:
            self._warn(str(exc))
        finally:
            self._connected = False
            self.link.close()
            self._imu.close()

    # --- start-up -------------------------------------------------------------------------
    def open_port(self) -> None:
        """Open the serial port only (no ping): enough for a broadcast such as torque off."""
        self._guard(self.link.open)
        self._connected = True

    def connect(self) -> StartupCheck:
        """Open the port and the IMU, ping every servo, pick the fastest read that works."""
        self.open_port()
        self._imu.open()
        check = self._guard(self.ping_all)
        self._guard(self._choose_read_mode)
        return check

    def ping_all(self) -> StartupCheck:
        """Every configured servo must answer with the configured model; one line names the rest."""
        found: dict[int, str] = {}
        firmware: dict[int, int] = {}
        missing: list[str] = []
        wrong: list[str] = []
        for ch in self.channels:
            number = self.link.ping(ch.servo_id)
            if number is None:
                number = self.link.ping(ch.servo_id)  # one retry: a glitch is not a missing servo
            if number is None:
                missing.append(f"id {ch.servo_id} ({ch.joint})")
                continue
            if number != ch.model.model_number:
                try:
                    actual = catalogue().by_number(ch.model.vendor, number).name
                except UnknownServoModel:
                    actual = f"model number {number}"
                wrong.append(f"id {ch.servo_id} ({ch.joint}) is {actual}, the file says {ch.model.name}")
                continue
            found[ch.servo_id] = ch.model.name
            if ch.model.has("firmware_version"):
                firmware[ch.servo_id] = self.read_value(ch.servo_id, ch.model.register("firmware_version"))
        if missing or wrong:
            parts = []
            if missing:
                parts.append(f"{len(missing)} servo(s) not answering: {', '.join(missing)}")
            if wrong:
                parts.append(f"wrong model: {'; '.join(wrong)}")
            raise BusError(
                f"{self.port} at {self.link.baud_bps} bps: {'; '.join(parts)}. Check power and cables, "
                f"or run `robot-idle scan --port {self.port}` to see what is on the bus"
            )
        return StartupCheck(found=found, firmware=firmware)

    def _choose_read_mode(self) -> None:
        mode = self.hardware.bus.fast_sync_read
        if not self.link.has_sync_read:
            self._read_mode = ReadMode.EACH
            return
        self._read_mode = ReadMode.SYNC
        if mode == "off" or not self.link.has_fast_sync_read:
            return
        # Firmware without Fast Sync Read ignores the broadcast: probe twice before deciding.
        for _ in range(2):
            result = self.link.fast_sync_read(self._state_start, self._state_length, self._ids)
            if not result.missing and not result.corrupt:
                self._read_mode = ReadMode.FAST
                return
        if mode == "on":
            raise BusError(
                f"{self.port}: fast_sync_read is on but the servos do not answer Fast Sync Read "
                "(firmware too old?); set it to auto or off"
            )

    @property
    def read_mode(self) -> ReadMode:
        """How positions are read each tick: fast (one frame), sync (one reply each) or each (one read each)."""
        return self._read_mode

    def read_positions(self) -> np.ndarray:
        """Present joint positions, all servos answering (used before the loop starts)."""
        q, _ = self._read_state(self._clock.now())
        return q

    def torque_on(self) -> None:
        """Torque on for every servo at once, then verified servo by servo."""
        self._set_torque(True)
        for ch in self.channels:
            if self.read_value(ch.servo_id, self._torque) != 1:
                raise ServoFault(f"{self.port}: {ch.label()} did not enable torque; check its error status with scan")
        self._torque_on = True

    def torque_off(self) -> None:
        """Torque off for every servo: one broadcast (reaches them all even if one is silent),
        then each servo is asked, and told again one by one if it did not listen."""
        self._set_torque(False)
        self._torque_on = False
        self._watchdog_armed = False
        for ch in self.channels:
            try:
                if self.read_value(ch.servo_id, self._torque) != 0:
                    self.write_value(ch.servo_id, self._torque, 0)
            except StatusError as exc:
                self._warn(f"{self.port}: could not confirm torque off on {ch.label()}: {exc}")

    def _set_torque(self, on: bool) -> None:
        data = self.link.encode(self._torque, 1 if on else 0)
        self._guard(lambda: self.link.broadcast_write(self._torque.address, data))

    @contextlib.contextmanager
    def torque_disabled(self) -> Iterator[None]:
        """Torque off inside the block (EEPROM writes need it), restored afterwards."""
        was_on = self._torque_on
        self.torque_off()
        try:
            yield
        finally:
            if was_on:
                self.torque_on()

    @property
    def has_watchdog(self) -> bool:
        return all(ch.model.has("bus_watchdog") for ch in self.channels)

    def arm_watchdog(self) -> bool:
        """Arm the servos' bus watchdog (if they have one and the file asks): a dead host stops them."""
        ms = self.hardware.bus.watchdog_ms
        if ms == 0 or not self.has_watchdog:
            return False
        reg = self.channels[0].model.register("bus_watchdog")
        steps = max(1, min(127, math.ceil(ms / WATCHDOG_STEP_MS)))
        # Writing 0 first clears a watchdog error left by an earlier run.
        for value in (0, steps):
            data = self.link.encode(reg, value)
            self._guard(
                lambda data=data: self.link.sync_write(reg.address, reg.size_bytes, {i: data for i in self._ids})
            )
        self._watchdog_armed = True
        return True

    def _keep_watchdog(self, now_s: float) -> None:
        """After a long quiet spell (a slow first tick, a stalled host) the watchdog may have
        fired, and the servos then refuse new goals without a word: arm it again first."""
        last, self._last_io_s = self._last_io_s, now_s
        if not self._watchdog_armed or last is None:
            return
        quiet_ms = 1000.0 * (now_s - last)
        if quiet_ms > WATCHDOG_REARM_FRACTION * self.hardware.bus.watchdog_ms:
            self.arm_watchdog()
            self._watchdog_rearms += 1
            self._warn(
                f"{self.port}: the host went quiet for longer than {WATCHDOG_REARM_FRACTION:.0%} of the "
                f"{self.hardware.bus.watchdog_ms} ms bus watchdog (a slow tick?); re-armed it, the servos may have paused"
            )

    def disarm_watchdog(self) -> None:
        if not self.has_watchdog:
            return
        reg = self.channels[0].model.register("bus_watchdog")
        data = self.link.encode(reg, 0)
        self._guard(lambda: self.link.sync_write(reg.address, reg.size_bytes, {i: data for i in self._ids}))
        self._watchdog_armed = False

    # --- per tick -------------------------------------------------------------------------
    def _read_state(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        start, length = self._state_start, self._state_length
        result = self._guard(lambda: self._group_read(start, length, self._ids))
        failed = [i for i in self._ids if i not in result.data]
        attempts = 0
        merged_data = dict(result.data)
        merged_errors = dict(result.errors)
        while failed and attempts < self.hardware.bus.retries:
            attempts += 1
            self._retries += 1
            retry = self._guard(lambda failed=failed: self.link.read_each(start, length, failed))
            merged_data.update(retry.data)
            merged_errors.update(retry.errors)
            failed = [i for i in failed if i not in retry.data]
            for servo_id in retry.corrupt:
                self._corrupt_total[self._by_id[servo_id].joint] += 1
        for servo_id in result.corrupt:
            self._corrupt_total[self._by_id[servo_id].joint] += 1

        q_prev = self._q.copy()
        for ch in self.channels:
            data = merged_data.get(ch.servo_id)
            if data is None:
                self._misses[ch.servo_id] += 1
                self._missing_total[ch.joint] += 1
                continue
            self._misses[ch.servo_id] = 0
            ticks = self.link.decode(self._position, data, start)
            self._q[ch.index] = ch.units.ticks_to_rad(ticks)
            if self._velocity is not None:
                raw = self.link.decode(self._velocity, data, start)
                self._qd[ch.index] = ch.units.velocity_to_rad_s(raw * ch.model.velocity_unit_rad_s)
        if self._velocity is None and self._t_last_read is not None and t > self._t_last_read:
            self._qd = (self._q - q_prev) / (t - self._t_last_read)
        self._t_last_read = t
        self._reads += 1
        self._check_error_bytes(merged_errors)
        limit = self.hardware.safety.max_missed_status_in_a_row
        for servo_id, count in self._misses.items():
            if count >= limit:
                ch = self._by_id[servo_id]
                raise BusError(
                    f"{self.port}: {ch.label()} sent no valid status packet {count} times in a row "
                    f"(max_missed_status_in_a_row {limit}); check its cable and power"
                )
        return self._q.copy(), self._qd.copy()

    def _group_read(self, start: int, length: int, ids: Sequence[int]) -> SyncReadResult:
        if self._read_mode is ReadMode.FAST:
            result = self.link.fast_sync_read(start, length, ids)
            if not result.missing and not result.corrupt:
                return result
            # One frame for all: a fault anywhere spoils it. Sync Read names who failed.
            self._fast_fallbacks += 1
            return self.link.sync_read(start, length, ids)
        if self._read_mode is ReadMode.SYNC:
            return self.link.sync_read(start, length, ids)
        return self.link.read_each(start, length, ids)

    def _check_error_bytes(self, errors: Mapping[int, int]) -> None:
        for servo_id, error in errors.items():
            if not error:
                continue
            decoded = self.link.decode_error_byte(error)
            ch = self._by_id[servo_id]
            faults = decoded.faults
            if decoded.alert:
                faults = faults + self._read_hardware_errors(ch)
            if faults:
                self._judge(ch, HealthReading(math.nan, math.nan, tuple(dict.fromkeys(faults))))
            if decoded.refused:
                self._warn(f"{self.port}: {ch.label()} refused an instruction: {decoded.refused}")

    def _read_hardware_errors(self, ch: ServoChannel) -> tuple[str, ...]:
        if not ch.model.has("hardware_error_status"):
            return ("hardware alert",)
        value = self.read_value(ch.servo_id, ch.model.register("hardware_error_status"))
        return self.link.hardware_error_names(value) or ("hardware alert",)

    def _monitor_step(self, t: float) -> None:
        if not self._monitor_registers:
            return
        period = 1.0 / (self.hardware.monitoring.rate_hz * len(self.channels))
        if self._monitor_due_s is None or t - self._monitor_due_s > 1.0:
            self._monitor_due_s = t  # first tick, or the loop stalled: do not try to catch up
        polled = 0
        while t >= self._monitor_due_s and polled < MAX_MONITORED_PER_TICK:
            ch = self.channels[self._monitor_next]
            self._monitor_next = (self._monitor_next + 1) % len(self.channels)
            self._monitor_due_s += period
            polled += 1
            self.sample_health(ch)

    def sample_health(self, ch: ServoChannel) -> HealthReading | None:
        """Read one servo's temperature, voltage and error status and act on them."""
        start, length = _span(self._monitor_registers)
        try:
            reply = self._transact(lambda: self.link.read(ch.servo_id, start, length))
        except StatusError:
            return None  # the per-tick position read counts misses; monitoring just skips a beat
        values = {reg.name: self.link.decode(reg, reply.data, start) for reg in self._monitor_registers}
        faults = self.link.hardware_error_names(values.get("hardware_error_status", 0))
        reading = HealthReading(
            temperature_c=float(values.get("present_temperature", math.nan)),
            voltage_v=values.get("present_input_voltage", math.nan) * VOLTAGE_STEP_V,
            hardware_faults=faults,
        )
        self._monitor_samples += 1
        self._judge(ch, reading)
        return reading

    def _judge(self, ch: ServoChannel, reading: HealthReading) -> None:
        health = self._health[ch.servo_id]
        if math.isnan(reading.temperature_c):
            # An error byte between monitoring samples: only its faults are news.
            if reading.hardware_faults and self.hardware.safety.stop_on_error_bits:
                raise ServoFault(
                    f"{self.port}: {ch.label()} reports a hardware error: {', '.join(reading.hardware_faults)}"
                )
            if reading.hardware_faults:
                self._warn(
                    f"{self.port}: {ch.label()} reports: {', '.join(reading.hardware_faults)} (stop_on_error_bits is off)"
                )
            return
        decision = health.judge(reading)
        if decision.verdict is Verdict.STOP:
            raise ServoFault(f"{self.port}: {decision.reason}")
        if decision.verdict is Verdict.DERATE:
            self._derate(ch, decision.reason)
        elif reading.hardware_faults:
            self._warn(
                f"{self.port}: {ch.label()} reports: {', '.join(reading.hardware_faults)} (stop_on_error_bits is off)"
            )

    def _derate(self, ch: ServoChannel, reason: str) -> None:
        for name, ceiling_name in DERATE_REGISTERS:
            if ch.model.has(name) and ch.model.has(ceiling_name):
                reg = ch.model.register(name)
                ceiling = self.read_value(ch.servo_id, ch.model.register(ceiling_name))
                value = int(round(ceiling * self.hardware.safety.derate_torque_fraction))
                self.write_value(ch.servo_id, reg, value)
                self._derated.append(ch.joint)
                self._warn(f"{self.port}: {reason} ({name} = {value} of {ceiling})")
                return
        self._derated.append(ch.joint)
        self._warn(f"{self.port}: {reason}; but {ch.model.name} has no output-limit register, so only the stop remains")

    # --- reporting --------------------------------------------------------------------------
    def _warn(self, message: str) -> None:
        """Say a message the first time; count it every time (a fault can repeat each tick)."""
        seen = self._warnings.get(message, 0)
        self._warnings[message] = seen + 1
        if not seen:
            self._say(message)

    def stats(self) -> BusStats:
        health = {}
        for ch in self.channels:
            last = self._health[ch.servo_id].last
            if last is not None and not math.isnan(last.temperature_c):
                health[ch.joint] = {"temperature_c": last.temperature_c, "voltage_v": last.voltage_v}
        return BusStats(
            reads=self._reads,
            writes=self._writes,
            read_mode=self._read_mode.value,
            retries=self._retries,
            missing_status={k: v for k, v in self._missing_total.items() if v},
            corrupt_status={k: v for k, v in self._corrupt_total.items() if v},
            fast_read_fallbacks=self._fast_fallbacks,
            monitor_samples=self._monitor_samples,
            derated=tuple(self._derated),
            warnings=tuple(m if n == 1 else f"{m} ({n} times)" for m, n in self._warnings.items()),
            watchdog_rearms=self._watchdog_rearms,
            tx_bytes=self.link.tx_bytes,
            rx_bytes=self.link.rx_bytes,
            last_health=health,
        )

    def read_value(self, servo_id: int, register: Register) -> int:
        """One register of one servo (retried like any read), decoded."""
        reply = self._transact(lambda: self.link.read(servo_id, register.address, register.size_bytes))
        return self.link.decode(register, reply.data)

    def write_value(self, servo_id: int, register: Register, value: int) -> None:
        """Write one register and wait for the servo's answer; a refusal is a BusError naming it."""
        data = self.link.encode(register, value)
        reply = self._transact(lambda: self.link.write(servo_id, register.address, data))
        refused = self.link.decode_error_byte(reply.error).refused
        if refused:
            ch = self._by_id.get(servo_id)
            who = ch.label() if ch is not None else f"servo {servo_id}"
            raise BusError(f"{self.port}: {who} refused {register.name} = {value}: {refused}")

    def _transact(self, action: Callable[[], object]):
        """A unicast transaction with the file's bounded retries for a missing or corrupt reply."""
        attempt = 0
        while True:
            try:
                return self._guard(action)
            except StatusError:
                if attempt >= self.hardware.bus.retries:
                    raise
                attempt += 1
                self._retries += 1

    def _guard(self, action: Callable[[], object]):
        """Run a bus action; a vanished port is remembered so shutdown does not talk to it."""
        try:
            return action()
        except PortLost:
            self._port_lost = True
            raise
