"""The servo catalogue: addresses as the vendors' control tables give them, lookups, encodings."""

from __future__ import annotations

import math

import pytest

from robot_idle.errors import ConfigError
from robot_idle.servos.catalogue import (
    Access,
    Area,
    Encoding,
    Protocol,
    Register,
    UnknownServoModel,
    Vendor,
    catalogue,
    load_catalogue,
    servo_model,
    servo_model_by_number,
)

ALL_MODELS = ("XL330-M288", "XL430-W250", "XM430-W350", "XM540-W270", "AX-12A", "MX-28", "STS3215", "SCS0009")

# Registers the stack uses, on every model.
COMMON_REGISTERS = (
    "model_number",
    "firmware_version",
    "id",
    "baud_rate",
    "return_delay_time",
    "status_return_level",
    "min_position_limit",
    "max_position_limit",
    "temperature_limit",
    "min_voltage_limit",
    "max_voltage_limit",
    "torque_enable",
    "goal_position",
    "present_position",
    "present_velocity",
    "present_input_voltage",
    "present_temperature",
    "moving",
    "shutdown",
)


def test_every_model_loads_with_the_registers_the_stack_uses() -> None:
    assert catalogue().names == ALL_MODELS
    for name in ALL_MODELS:
        model = servo_model(name)
        for register in COMMON_REGISTERS:
            assert model.has(register), f"{name} lacks {register}"


@pytest.mark.parametrize("name", ["XL330-M288", "XL430-W250", "XM430-W350", "XM540-W270"])
def test_x_series_addresses(name: str) -> None:
    model = servo_model(name)
    expected = {
        "model_number": (0, 2),
        "firmware_version": (6, 1),
        "id": (7, 1),
        "baud_rate": (8, 1),
        "return_delay_time": (9, 1),
        "operating_mode": (11, 1),
        "temperature_limit": (31, 1),
        "max_voltage_limit": (32, 2),
        "min_voltage_limit": (34, 2),
        "max_position_limit": (48, 4),
        "min_position_limit": (52, 4),
        "torque_enable": (64, 1),
        "led": (65, 1),
        "status_return_level": (68, 1),
        "hardware_error_status": (70, 1),
        "bus_watchdog": (98, 1),
        "goal_position": (116, 4),
        "moving": (122, 1),
        "present_velocity": (128, 4),
        "present_position": (132, 4),
        "present_input_voltage": (144, 2),
        "present_temperature": (146, 1),
    }
    for register, (address, size) in expected.items():
        assert (model.register(register).address, model.register(register).size_bytes) == (address, size), register
    assert model.register("torque_enable").area is Area.RAM
    assert model.register("return_delay_time").area is Area.EEPROM
    assert model.register("present_position").access is Access.READ
    assert model.protocol is Protocol.DYNAMIXEL_2
    # 126 is Present Load on the XL430, Present Current on the XM430 and XL330.
    assert model.has("present_load") == (name == "XL430-W250")
    assert model.has("present_current") == (name != "XL430-W250")


def test_protocol_1_addresses() -> None:
    for name in ("AX-12A", "MX-28"):
        model = servo_model(name)
        expected = {
            "id": 3,
            "baud_rate": 4,
            "return_delay_time": 5,
            "min_position_limit": 6,
            "max_position_limit": 8,
            "temperature_limit": 11,
            "status_return_level": 16,
            "torque_enable": 24,
            "goal_position": 30,
            "present_position": 36,
            "present_load": 40,
            "present_input_voltage": 42,
            "present_temperature": 43,
            "moving": 46,
        }
        for register, address in expected.items():
            assert model.register(register).address == address, (name, register)
        assert model.protocol is Protocol.DYNAMIXEL_1
    assert servo_model("AX-12A").resolution_ticks == 1024 and servo_model("AX-12A").span_deg == 300.0


def test_feetech_addresses_and_byte_order() -> None:
    sts, scs = servo_model("STS3215"), servo_model("SCS0009")
    for model in (sts, scs):
        expected = {
            "model_number": 3,
            "id": 5,
            "baud_rate": 6,
            "return_delay_time": 7,
            "status_return_level": 8,
            "min_position_limit": 9,
            "max_position_limit": 11,
            "torque_enable": 40,
            "goal_position": 42,
            "present_position": 56,
            "present_input_voltage": 62,
            "present_temperature": 63,
            "moving": 66,
        }
        for register, address in expected.items():
            assert model.register(register).address == address, (model.name, register)
    assert sts.register("lock").address == 55 and scs.register("lock").address == 48
    assert not sts.big_endian and scs.big_endian
    assert sts.model_number == 777 and scs.model_number == 1284


def test_lookup_errors_name_the_valid_choices() -> None:
    with pytest.raises(UnknownServoModel, match="XL430-W250"):
        servo_model("XL999")
    assert servo_model("xl430-w250").name == "XL430-W250"
    assert servo_model_by_number("dynamixel", 1020).name == "XM430-W350"
    assert servo_model_by_number(Vendor.FEETECH, 1284).name == "SCS0009"
    with pytest.raises(UnknownServoModel, match="STS3215=777"):
        servo_model_by_number("feetech", 1060)
    with pytest.raises(UnknownServoModel, match="present_position"):
        servo_model("AX-12A").register("bus_watchdog")


@pytest.mark.parametrize("name", ALL_MODELS)
def test_angle_tick_round_trip(name: str) -> None:
    model = servo_model(name)
    assert model.rad_per_tick == pytest.approx(math.radians(model.span_deg) / model.resolution_ticks)
    for tick in (0, 1, model.centre_tick, model.max_tick):
        assert model.rad_to_ticks(model.ticks_to_rad(tick)) == tick
    assert model.rad_to_ticks(100.0) == model.max_tick and model.rad_to_ticks(-100.0) == 0


def test_baud_register_values() -> None:
    assert servo_model("XL430-W250").baud_register_value(1_000_000) == 3
    assert servo_model("AX-12A").baud_register_value(57_600) == 34  # 2 Mbps / 35 = 57142
    assert servo_model("STS3215").baud_register_value(115_200) == 4
    with pytest.raises(UnknownServoModel, match="1000000"):
        servo_model("STS3215").baud_register_value(2_000_000)


def test_register_encodings_round_trip() -> None:
    twos = Register("r", 0, 4, Area.RAM, Access.READ_WRITE, 0, Encoding.TWOS)
    sign10 = Register("r", 0, 2, Area.RAM, Access.READ, 0, Encoding.SIGN_BIT10)
    sign15 = Register("r", 0, 2, Area.RAM, Access.READ, 0, Encoding.SIGN_BIT15)
    for value in (-70000, -1, 0, 1, 123456):
        assert twos.from_raw(twos.to_raw(value)) == value
    assert twos.to_raw(-1) == 0xFFFFFFFF
    assert sign10.to_raw(-5) == 1024 + 5 and sign10.from_raw(1024 + 5) == -5
    assert sign15.to_raw(-300) == 0x8000 + 300 and sign15.from_raw(300) == 300


def test_catalogue_file_is_validated() -> None:
    with pytest.raises(ConfigError, match="colour"):
        load_catalogue("tables: {}\nbaud_tables: {}\nmodels: {}\ncolour: red\n", "t.yaml")
    overlapping = """
tables:
  t:
    model_number: [0, 2, eeprom, r, 0, unsigned]
    id: [1, 1, eeprom, rw, 1, unsigned]
baud_tables: {b: {0: 1000000}}
models:
  M:
    vendor: feetech
    protocol: sts
    model_number: 1
    table: t
    baud_table: b
    resolution_ticks: 4096
    span_deg: 360.0
    centre_tick: 2048
    stall_torque_nm: 1.0
    no_load_speed_rad_s: 1.0
    nominal_voltage_v: 7.4
    velocity_unit_rad_s: 0.001
    eeprom_guard: lock_flag
    extra_registers: {}
    defaults: {}
"""
    with pytest.raises(ConfigError, match="overlap"):
        load_catalogue(overlapping, "t.yaml")
