"""The servos' error bits mean what the vendors document, checked bit by bit through the links' decoders.

The expected tables are written here from the vendors' documentation, not from the code under test:

- Dynamixel X, Hardware Error Status (address 70): ROBOTIS e-Manual, e.g.
  https://emanual.robotis.com/docs/en/dxl/x/xm430-w210/#hardware-error-status70 and
  .../xl430-w250/#hardware-error-status70 (bits 1, 6, 7 "Unused, Always '0'"); the same five bits
  in ROBOTIS' dynamixel_hardware_interface ``HardwareErrorStatusTable`` (docs.ros.org), whose bit 1
  (Motor Hall Sensor Error) belongs to other series, not X.
- Dynamixel Protocol 2.0 status packet, Error field: e-Manual
  https://emanual.robotis.com/docs/en/dxl/protocol2/#error (bit 7 Alert; bits 0-6 an error number
  0x01-0x07).
- Dynamixel Protocol 1.0 status packet, error byte: e-Manual
  https://emanual.robotis.com/docs/en/dxl/protocol1/#status-packetreturn-packet, and the AX/MX/RX
  manuals' "Alarm LED / Shutdown" tables (bit 7 unused).
- Feetech STS/SCS status byte and Status register (65): Feetech's SDK, FTServo_Python
  ``scservo_sdk/protocol_packet_handler.py`` (ERRBIT_VOLTAGE 1, ERRBIT_ANGLE 2 "Angle sensor error",
  ERRBIT_OVERHEAT 4, ERRBIT_OVERELE 8 (overcurrent), ERRBIT_OVERLOAD 32). Bit 4 is not an error
  there; Feetech's memory-table translations disagree on it (an angle-limit flag, or the torque
  state), so it is deliberately not reported as a fault.

The installed vendor SDKs' own constants are compared too, as a second source.
"""

from __future__ import annotations

import importlib

import pytest

from robot_idle.bus.dynamixel import DynamixelLink
from robot_idle.bus.feetech import FeetechLink
from robot_idle.emulator.servo import OVERHEAT_ERROR_BIT, OVERLOAD_ERROR_BIT, VOLTAGE_ERROR_BIT

# bit -> the documented name (the vendors' wording).
X_HARDWARE_ERROR_STATUS = {
    0: "Input Voltage Error",
    2: "Overheating Error",
    3: "Motor Encoder Error",
    4: "Electrical Shock Error",
    5: "Overload Error",
}
P2_ALERT_BIT = 7
P2_ERROR_NUMBERS = {
    0x01: "Result Fail",
    0x02: "Instruction Error",
    0x03: "CRC Error",
    0x04: "Data Range Error",
    0x05: "Data Length Error",
    0x06: "Data Limit Error",
    0x07: "Access Error",
}
P1_ERROR_BYTE = {
    0: "Input Voltage Error",
    1: "Angle Limit Error",
    2: "Overheating Error",
    3: "Range Error",
    4: "Checksum Error",
    5: "Overload Error",
    6: "Instruction Error",
}
P1_FAULTS = {0, 2, 5}  # the servo is in trouble; the other bits say the instruction was refused
FEETECH_STATUS = {
    0: "Input voltage error",
    1: "Angle sensor error",
    2: "Overheat error",
    3: "Overcurrent error",
    5: "Overload error",
}


def _same_meaning(project: str, documented: str) -> bool:
    """Names compared without case, the word 'error' and the -ing of 'overheating'."""

    def norm(name: str) -> str:
        words = name.lower().replace("error", "").split()
        return " ".join(w.removesuffix("ing") if w.startswith("overheat") else w for w in words)

    return norm(project) == norm(documented)


def _link(protocol: float) -> DynamixelLink:
    return DynamixelLink("/dev/robot-idle-no-port", 1_000_000, 6.0, protocol)  # decoding needs no open port


def test_the_name_comparison_can_fail() -> None:
    assert _same_meaning("overheating", "Overheating Error") and _same_meaning("CRC error", "CRC Error")
    assert not _same_meaning("overload", "Overheating Error") and not _same_meaning("angle limit error", "Range Error")


@pytest.mark.parametrize("bit", range(8))
def test_x_series_hardware_error_status_bits(bit: int) -> None:
    names = _link(2.0).hardware_error_names(1 << bit)
    if bit in X_HARDWARE_ERROR_STATUS:
        assert len(names) == 1 and _same_meaning(names[0], X_HARDWARE_ERROR_STATUS[bit]), names
    else:
        assert names == (), f"bit {bit} is unused on X series"


def test_protocol_2_status_error_field() -> None:
    link = _link(2.0)
    for number, documented in P2_ERROR_NUMBERS.items():
        for alert in (False, True):
            decoded = link.decode_error_byte(number | (alert << P2_ALERT_BIT))
            assert decoded.refused is not None and _same_meaning(decoded.refused, documented), (number, decoded)
            assert decoded.alert is alert and decoded.faults == ()
    alert_only = link.decode_error_byte(1 << P2_ALERT_BIT)
    assert alert_only.alert and alert_only.refused is None


@pytest.mark.parametrize("bit", range(8))
def test_protocol_1_error_byte_bits(bit: int) -> None:
    link = _link(1.0)
    decoded = link.decode_error_byte(1 << bit)
    named = decoded.faults + ((decoded.refused,) if decoded.refused else ())
    if bit not in P1_ERROR_BYTE:
        assert named == (), f"bit {bit} is unused in Protocol 1.0"
        return
    assert len(named) == 1 and _same_meaning(named[0], P1_ERROR_BYTE[bit]), named
    assert bool(decoded.faults) is (bit in P1_FAULTS)
    # Protocol 1.0 servos have no Hardware Error Status; only the fault bits name a hardware problem.
    assert bool(link.hardware_error_names(1 << bit)) is (bit in P1_FAULTS)


@pytest.mark.parametrize("bit", range(8))
def test_feetech_status_bits(bit: int) -> None:
    link = FeetechLink("/dev/robot-idle-no-port", 1_000_000, 6.0, big_endian=False)
    for names in (link.hardware_error_names(1 << bit), link.decode_error_byte(1 << bit).faults):
        if bit in FEETECH_STATUS:
            assert len(names) == 1 and _same_meaning(names[0], FEETECH_STATUS[bit]), names
        else:
            assert names == (), f"bit {bit} is not a documented Feetech fault"


def test_the_vendor_sdks_agree_with_the_documented_tables() -> None:
    # The modules themselves (the packages re-export classes of the same names).
    p1 = importlib.import_module("dynamixel_sdk.protocol1_packet_handler")
    p2 = importlib.import_module("dynamixel_sdk.protocol2_packet_handler")
    scs = importlib.import_module("scservo_sdk.protocol_packet_handler")

    assert {p1.ERRBIT_VOLTAGE, p1.ERRBIT_ANGLE, p1.ERRBIT_OVERHEAT, p1.ERRBIT_RANGE} == {1 << b for b in (0, 1, 2, 3)}
    assert (p1.ERRBIT_CHECKSUM, p1.ERRBIT_OVERLOAD, p1.ERRBIT_INSTRUCTION) == (1 << 4, 1 << 5, 1 << 6)
    assert p2.ERRBIT_ALERT == 1 << P2_ALERT_BIT
    numbers = (p2.ERRNUM_RESULT_FAIL, p2.ERRNUM_INSTRUCTION, p2.ERRNUM_CRC, p2.ERRNUM_DATA_RANGE)
    assert numbers + (p2.ERRNUM_DATA_LENGTH, p2.ERRNUM_DATA_LIMIT, p2.ERRNUM_ACCESS) == tuple(P2_ERROR_NUMBERS)
    feetech = (scs.ERRBIT_VOLTAGE, scs.ERRBIT_ANGLE, scs.ERRBIT_OVERHEAT, scs.ERRBIT_OVERELE, scs.ERRBIT_OVERLOAD)
    assert feetech == tuple(1 << b for b in FEETECH_STATUS)


def test_the_emulators_fault_bits_mean_the_same_for_every_vendor() -> None:
    # The emulator raises these bits for every series; each vendor's table must give them one meaning.
    for bit_value, meaning in (
        (VOLTAGE_ERROR_BIT, "Input Voltage"),
        (OVERHEAT_ERROR_BIT, "Overheat"),
        (OVERLOAD_ERROR_BIT, "Overload"),
    ):
        bit = bit_value.bit_length() - 1
        for table in (X_HARDWARE_ERROR_STATUS, P1_ERROR_BYTE, FEETECH_STATUS):
            assert _same_meaning(table[bit], meaning), (bit, table[bit])
