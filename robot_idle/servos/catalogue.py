"""The servo catalogue: models, encoders and control tables loaded from models.yaml.

Everything the stack knows about a servo model is data in ``models.yaml``; this module
validates it (pydantic, unknown keys rejected) and hands out frozen dataclasses.
Register names are canonical across vendors ("goal_position", "present_temperature"...),
so code asks for a register by meaning and the model supplies address, size and encoding.
"""

from __future__ import annotations

import enum
import math
import types
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import yaml
from pydantic import BaseModel, ConfigDict, ValidationError, field_validator

from robot_idle.errors import ConfigError, RobotIdleError

_CATALOGUE_FILE = "models.yaml"


class UnknownServoModel(RobotIdleError):
    """A servo model name or (vendor, model number) is not in the catalogue."""


class Vendor(str, enum.Enum):
    DYNAMIXEL = "dynamixel"
    FEETECH = "feetech"


class Protocol(str, enum.Enum):
    """Wire protocol family; Feetech's STS and SCS differ only in byte order."""

    DYNAMIXEL_2 = "2.0"
    DYNAMIXEL_1 = "1.0"
    FEETECH_STS = "sts"
    FEETECH_SCS = "scs"

    @property
    def big_endian(self) -> bool:
        return self is Protocol.FEETECH_SCS


class Area(str, enum.Enum):
    EEPROM = "eeprom"
    RAM = "ram"


class Access(str, enum.Enum):
    READ = "r"
    READ_WRITE = "rw"


class Encoding(str, enum.Enum):
    """How a signed value sits in a register."""

    UNSIGNED = "unsigned"
    TWOS = "twos"
    SIGN_BIT10 = "sign_bit10"
    SIGN_BIT11 = "sign_bit11"
    SIGN_BIT15 = "sign_bit15"

    @property
    def sign_bit(self) -> int | None:
        return _SIGN_BITS.get(self)


_SIGN_BITS = {Encoding.SIGN_BIT10: 10, Encoding.SIGN_BIT11: 11, Encoding.SIGN_BIT15: 15}


class EepromGuard(str, enum.Enum):
    """What protects a model's EEPROM area.

    torque_off: EEPROM writes are refused while torque is on (Dynamixel X series).
    lock_flag: a Lock register; Dynamixel 1.0 refuses EEPROM writes while it is 1, Feetech
    applies them but keeps them only until power-off while it is 1.
    """

    TORQUE_OFF = "torque_off"
    LOCK_FLAG = "lock_flag"


@dataclass(frozen=True)
class Register:
    """One control-table entry."""

    name: str
    address: int
    size_bytes: int
    area: Area
    access: Access
    default: int
    encoding: Encoding

    @property
    def end(self) -> int:
        """First address after this register."""
        return self.address + self.size_bytes

    @property
    def writable(self) -> bool:
        return self.access is Access.READ_WRITE

    def to_raw(self, value: int) -> int:
        """Signed value -> the unsigned integer stored in the register."""
        bits = 8 * self.size_bytes
        sign_bit = self.encoding.sign_bit
        if self.encoding is Encoding.TWOS:
            return value & ((1 << bits) - 1)
        if sign_bit is not None:
            magnitude = min(abs(value), (1 << sign_bit) - 1)
            return magnitude | (1 << sign_bit) if value < 0 else magnitude
        return max(0, min(value, (1 << bits) - 1))

    def from_raw(self, raw: int) -> int:
        """Unsigned integer stored in the register -> signed value."""
        bits = 8 * self.size_bytes
        sign_bit = self.encoding.sign_bit
        if self.encoding is Encoding.TWOS:
            return raw - (1 << bits) if raw & (1 << (bits - 1)) else raw
        if sign_bit is not None:
            magnitude = raw & ((1 << sign_bit) - 1)
            return -magnitude if raw & (1 << sign_bit) else magnitude
        return raw


@dataclass(frozen=True)
class ServoModel:
    """A servo model: identity, encoder, actuator figures and control table."""

    name: str
    vendor: Vendor
    protocol: Protocol
    model_number: int
    resolution_ticks: int
    span_deg: float
    centre_tick: int
    stall_torque_nm: float
    no_load_speed_rad_s: float
    nominal_voltage_v: float
    velocity_unit_rad_s: float
    eeprom_guard: EepromGuard
    registers: Mapping[str, Register]
    baud_rates: Mapping[int, int]
    # N m/rad holding a position at the factory P gain (a simulated position actuator's kp);
    # None where no identification is known.
    position_stiffness_nm_per_rad: float | None = None

    @property
    def rad_per_tick(self) -> float:
        """Encoder step, radians (span / resolution; AX-12A: 300 deg over 1024 steps)."""
        return math.radians(self.span_deg) / self.resolution_ticks

    @property
    def min_tick(self) -> int:
        return 0

    @property
    def max_tick(self) -> int:
        return self.resolution_ticks - 1

    @property
    def big_endian(self) -> bool:
        return self.protocol.big_endian

    @property
    def table_size_bytes(self) -> int:
        """Bytes of control table (one past the last register)."""
        return max(register.end for register in self.registers.values())

    def has(self, register_name: str) -> bool:
        return register_name in self.registers

    def register(self, register_name: str) -> Register:
        """The named register; the error lists what this model has."""
        try:
            return self.registers[register_name]
        except KeyError:
            known = ", ".join(sorted(self.registers))
            raise UnknownServoModel(
                f"servo model {self.name} has no register {register_name!r}; it has: {known}"
            ) from None

    def ticks_to_rad(self, tick: float) -> float:
        """Encoder ticks -> servo angle in radians, zero at the centre tick."""
        return (tick - self.centre_tick) * self.rad_per_tick

    def rad_to_ticks(self, angle_rad: float) -> int:
        """Servo angle (zero at the centre tick) -> nearest tick, clamped to the encoder range."""
        tick = round(angle_rad / self.rad_per_tick) + self.centre_tick
        return max(self.min_tick, min(self.max_tick, tick))

    def baud_register_value(self, baud_bps: int) -> int:
        """Register value selecting ``baud_bps`` (within 3 %, what a UART tolerates)."""
        for value, bps in self.baud_rates.items():
            if abs(bps - baud_bps) <= 0.03 * baud_bps:
                return value
        allowed = ", ".join(str(bps) for bps in sorted(set(self.baud_rates.values())))
        raise UnknownServoModel(f"servo model {self.name} cannot run at {baud_bps} baud; it can: {allowed}")


# --- YAML schema ---------------------------------------------------------------------------

_RegisterRow = tuple[int, int, Area, Access, int, Encoding]


class _ModelEntry(BaseModel):
    model_config = ConfigDict(extra="forbid")

    vendor: Vendor
    protocol: Protocol
    model_number: int
    table: str
    baud_table: str
    resolution_ticks: int
    span_deg: float
    centre_tick: int
    stall_torque_nm: float
    no_load_speed_rad_s: float
    nominal_voltage_v: float
    velocity_unit_rad_s: float
    eeprom_guard: EepromGuard
    position_stiffness_nm_per_rad: float | None = None
    extra_registers: dict[str, _RegisterRow]
    defaults: dict[str, int]

    @field_validator("resolution_ticks", "centre_tick", "model_number")
    @classmethod
    def _non_negative(cls, value: int) -> int:
        if value < 0:
            raise ValueError("must be >= 0")
        return value

    @field_validator("stall_torque_nm", "no_load_speed_rad_s", "position_stiffness_nm_per_rad")
    @classmethod
    def _positive(cls, value: float | None) -> float | None:
        # Speed caps and force checks divide by and scale with these: zero or negative is a typo.
        if value is not None and not (math.isfinite(value) and value > 0):
            raise ValueError("must be a finite number > 0")
        return value


class _CatalogueFile(BaseModel):
    model_config = ConfigDict(extra="forbid")

    tables: dict[str, dict[str, _RegisterRow]]
    baud_tables: dict[str, dict[int, int]]
    models: dict[str, _ModelEntry]


def _build_model(name: str, entry: _ModelEntry, parsed: _CatalogueFile, source: str) -> ServoModel:
    key = f"models.{name}"
    if entry.table not in parsed.tables:
        raise ConfigError(source, f"{key}.table", f"unknown table {entry.table!r}; tables: {', '.join(parsed.tables)}")
    if entry.baud_table not in parsed.baud_tables:
        raise ConfigError(source, f"{key}.baud_table", f"unknown baud table {entry.baud_table!r}")
    rows = {**parsed.tables[entry.table], **entry.extra_registers}
    registers: dict[str, Register] = {}
    for reg_name, (address, size, area, access, default, encoding) in rows.items():
        if size not in (1, 2, 4):
            raise ConfigError(source, f"{key}.{reg_name}", f"size {size} bytes; allowed 1, 2 or 4")
        registers[reg_name] = Register(reg_name, address, size, area, access, default, encoding)
    for reg_name, value in entry.defaults.items():
        if reg_name not in registers:
            raise ConfigError(source, f"{key}.defaults.{reg_name}", "no such register in this model's table")
        registers[reg_name] = _with_default(registers[reg_name], value)
    registers["model_number"] = _with_default(registers["model_number"], entry.model_number)
    _check_no_overlap(name, registers, source)
    return ServoModel(
        name=name,
        vendor=entry.vendor,
        protocol=entry.protocol,
        model_number=entry.model_number,
        resolution_ticks=entry.resolution_ticks,
        span_deg=entry.span_deg,
        centre_tick=entry.centre_tick,
        stall_torque_nm=entry.stall_torque_nm,
        no_load_speed_rad_s=entry.no_load_speed_rad_s,
        nominal_voltage_v=entry.nominal_voltage_v,
        velocity_unit_rad_s=entry.velocity_unit_rad_s,
        eeprom_guard=entry.eeprom_guard,
        position_stiffness_nm_per_rad=entry.position_stiffness_nm_per_rad,
        registers=types.MappingProxyType(dict(sorted(registers.items(), key=lambda item: item[1].address))),
        baud_rates=types.MappingProxyType(dict(parsed.baud_tables[entry.baud_table])),
    )


def _with_default(register: Register, value: int) -> Register:
    return Register(
        register.name, register.address, register.size_bytes, register.area, register.access, value, register.encoding
    )


def _check_no_overlap(model: str, registers: Mapping[str, Register], source: str) -> None:
    ordered = sorted(registers.values(), key=lambda r: r.address)
    for before, after in zip(ordered, ordered[1:]):
        if after.address < before.end:
            raise ConfigError(source, f"models.{model}", f"registers {before.name} and {after.name} overlap")


@dataclass(frozen=True)
class Catalogue:
    """All servo models, by name and by (vendor, model number)."""

    models: Mapping[str, ServoModel]

    def __post_init__(self) -> None:
        object.__setattr__(self, "models", types.MappingProxyType(dict(self.models)))

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.models)

    def model(self, name: str) -> ServoModel:
        """Look a model up by name (case-insensitive); the error lists the valid names."""
        for known_name, model in self.models.items():
            if known_name.lower() == name.strip().lower():
                return model
        raise UnknownServoModel(f"unknown servo model {name!r}; known models: {', '.join(self.names)}")

    def by_number(self, vendor: Vendor | str, model_number: int) -> ServoModel:
        """The model a ping / model-number register identifies, for that vendor."""
        vendor = Vendor(vendor)
        for model in self.models.values():
            if model.vendor is vendor and model.model_number == model_number:
                return model
        known = ", ".join(f"{m.name}={m.model_number}" for m in self.models.values() if m.vendor is vendor)
        raise UnknownServoModel(f"no {vendor.value} servo model has model number {model_number}; known: {known}")


def load_catalogue(text: str, source: str) -> Catalogue:
    """Parse catalogue YAML text (``source`` names it in errors)."""
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise ConfigError(source, "", f"not valid YAML: {error}") from error
    try:
        parsed = _CatalogueFile.model_validate(raw)
    except ValidationError as error:
        first = error.errors()[0]
        where = ".".join(str(part) for part in first["loc"])
        raise ConfigError(source, where, first["msg"]) from error
    models = {name: _build_model(name, entry, parsed, source) for name, entry in parsed.models.items()}
    return Catalogue(models)


@lru_cache(maxsize=1)
def catalogue() -> Catalogue:
    """The shipped catalogue (robot_idle/servos/models.yaml), loaded once."""
    path = resources.files("robot_idle.servos").joinpath(_CATALOGUE_FILE)
    return load_catalogue(path.read_text(encoding="utf-8"), str(path))


def servo_model(name: str) -> ServoModel:
    """Shortcut: ``catalogue().model(name)``."""
    return catalogue().model(name)


def servo_model_by_number(vendor: Vendor | str, model_number: int) -> ServoModel:
    """Shortcut: ``catalogue().by_number(vendor, model_number)``."""
    return catalogue().by_number(vendor, model_number)


__all__ = [
    "Access",
    "Area",
    "Catalogue",
    "EepromGuard",
    "Encoding",
    "Protocol",
    "Register",
    "ServoModel",
    "UnknownServoModel",
    "Vendor",
    "catalogue",
    "load_catalogue",
    "servo_model",
    "servo_model_by_number",
]
