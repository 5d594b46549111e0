"""dynamixel_sdk (Protocol 1.0) over a real pty against emulated AX-12A and MX-28 servos."""

from __future__ import annotations

from collections.abc import Iterator

import dynamixel_sdk as dxl
import pytest
from bus_support import open_sdk_port, patient_sdks, wait_until

from robot_idle.emulator import BusEmulator
from robot_idle.emulator.dynamixel1 import Protocol1Parser, build_frame

BAUD = 1_000_000
TORQUE, LED, GOAL, PRESENT = 24, 25, 30, 36


@pytest.fixture(autouse=True)
def patient_sdk(monkeypatch: pytest.MonkeyPatch) -> None:
    patient_sdks(monkeypatch, dxl)


@pytest.fixture
def bus() -> Iterator[BusEmulator]:
    with BusEmulator.with_models({1: "AX-12A", 2: "AX-12A", 5: "MX-28"}, baud_bps=BAUD) as emulator:
        yield emulator


@pytest.fixture
def port(bus: BusEmulator) -> Iterator[dxl.PortHandler]:
    handler = open_sdk_port(dxl, bus, BAUD)
    yield handler
    handler.closePort()


@pytest.fixture
def ph() -> dxl.Protocol1PacketHandler:
    return dxl.PacketHandler(1.0)


def test_frames_match_the_sdk_checksum() -> None:
    # AX-12A e-Manual example: ping ID 1 is FF FF 01 02 01 FB.
    assert build_frame(1, 0x01) == bytes([0xFF, 0xFF, 0x01, 0x02, 0x01, 0xFB])
    parser = Protocol1Parser()
    packets = parser.feed(b"\xff\x00" + build_frame(1, 0x01) + b"\xff\xff\xff" + build_frame(2, 0x02, b"\x24\x02"))
    assert [(p.servo_id, p.instruction, p.params) for p in packets] == [(1, 1, b""), (2, 2, b"\x24\x02")]


def test_ping_reads_the_model_number(port, ph) -> None:
    assert ph.ping(port, 1) == (12, dxl.COMM_SUCCESS, 0)
    assert ph.ping(port, 5) == (29, dxl.COMM_SUCCESS, 0)
    assert ph.ping(port, 3)[1] == dxl.COMM_RX_TIMEOUT


def test_read_write_and_motion(bus, port, ph) -> None:
    assert ph.read2ByteTxRx(port, 1, PRESENT) == (512, dxl.COMM_SUCCESS, 0)
    assert ph.write1ByteTxRx(port, 1, LED, 1) == (dxl.COMM_SUCCESS, 0)
    assert ph.read1ByteTxRx(port, 1, LED) == (1, dxl.COMM_SUCCESS, 0)
    assert ph.read1ByteTxRx(port, 1, 42)[0] == 120  # 12.0 V
    assert ph.write1ByteTxRx(port, 1, TORQUE, 1) == (dxl.COMM_SUCCESS, 0)
    assert ph.write2ByteTxRx(port, 1, GOAL, 600) == (dxl.COMM_SUCCESS, 0)
    wait_until(lambda: ph.read2ByteTxRx(port, 1, PRESENT)[0] == 600 and ph.read1ByteTxRx(port, 1, 46)[0] == 0)
    # AX-12A EEPROM is writable with torque on (no torque-off rule in Protocol 1.0).
    assert ph.write1ByteTxRx(port, 1, 5, 0) == (dxl.COMM_SUCCESS, 0)
    assert ph.read1ByteTxRx(port, 1, 5)[0] == 0


def test_goal_beyond_the_angle_limits_is_clamped_with_the_angle_error_bit(bus, port, ph) -> None:
    assert ph.write2ByteTxRx(port, 1, 8, 800) == (dxl.COMM_SUCCESS, 0)  # CCW Angle Limit
    assert ph.write2ByteTxRx(port, 1, GOAL, 1000) == (dxl.COMM_SUCCESS, dxl.ERRBIT_ANGLE)
    assert ph.read2ByteTxRx(port, 1, GOAL)[0] == 800
    assert bus.logged_values(1, "goal_position")[-1][1] == 1000  # what the host sent


def test_sync_write_and_bulk_read(bus, port, ph) -> None:
    writer = dxl.GroupSyncWrite(port, ph, GOAL, 2)
    writer.addParam(1, [0x90, 0x01])
    writer.addParam(2, [0x20, 0x03])
    bus.reset_counters()
    assert writer.txPacket() == dxl.COMM_SUCCESS
    wait_until(lambda: bus.servo(2).goal_tick() == 800)
    assert bus.servo(1).goal_tick() == 400
    assert bus.counters().host_to_servo_bytes == 8 + 2 * (2 + 1)
    # MX bulk read: 0x00 then (length, id, address) per servo. The SDK's GroupBulkRead passes
    # an argument Protocol1PacketHandler.bulkReadTx does not take, so build it with bulkReadTx.
    params = [2, 1, GOAL, 2, 5, PRESENT]
    assert ph.bulkReadTx(port, params, len(params)) == dxl.COMM_SUCCESS
    data1, result1, _ = ph.readRx(port, 1, 2)
    data5, result5, _ = ph.readRx(port, 5, 2)
    assert (result1, result5) == (dxl.COMM_SUCCESS, dxl.COMM_SUCCESS)
    assert data1 == [0x90, 0x01] and data5 == [0x00, 0x08]  # 400, and 2048


def test_reg_write_action_and_factory_reset(bus, port, ph) -> None:
    assert ph.regWriteTxRx(port, 2, LED, 1, [1]) == (dxl.COMM_SUCCESS, 0)
    assert ph.read1ByteTxRx(port, 2, 44)[0] == 1  # Registered
    assert ph.action(port, dxl.BROADCAST_ID) == dxl.COMM_SUCCESS
    wait_until(lambda: bus.servo(2).value("led") == 1)
    ph.write1ByteTxRx(port, 2, 3, 9)  # ID 2 -> 9
    assert ph.ping(port, 9)[0] == 12
    assert ph.factoryReset(port, 9) == (dxl.COMM_SUCCESS, 0)  # 1.0 resets the ID too
    assert ph.ping(port, 9)[1] == dxl.COMM_RX_TIMEOUT


def test_lock_freezes_everything_but_the_motion_registers(bus, port, ph) -> None:
    assert ph.write1ByteTxRx(port, 1, 47, 1) == (dxl.COMM_SUCCESS, 0)
    ph.write1ByteTxRx(port, 1, 5, 7)
    assert ph.read1ByteTxRx(port, 1, 5)[0] == 250  # refused
    assert ph.write2ByteTxRx(port, 1, GOAL, 300) == (dxl.COMM_SUCCESS, 0)
    bus.faults.power_cycle(1)
    assert ph.write1ByteTxRx(port, 1, 5, 7) == (dxl.COMM_SUCCESS, 0)
    assert ph.read1ByteTxRx(port, 1, 5)[0] == 7


def test_fault_bits_ride_on_every_status_packet(bus, port, ph) -> None:
    bus.faults.set_temperature(1, 75.0)  # limit 70 C
    value, result, error = ph.read1ByteTxRx(port, 1, 43)
    assert (value, result) == (75, dxl.COMM_SUCCESS)
    assert error & dxl.ERRBIT_OVERHEAT
    assert "Overheat" in ph.getRxPacketError(error)
    # Overheating is in the default Shutdown mask: torque cannot be switched on meanwhile.
    ph.write1ByteTxRx(port, 1, TORQUE, 1)
    assert ph.read1ByteTxRx(port, 1, TORQUE)[0] == 0
    bus.faults.set_temperature(1, 40.0)
    assert ph.write1ByteTxRx(port, 1, TORQUE, 1) == (dxl.COMM_SUCCESS, 0)
    assert ph.read1ByteTxRx(port, 1, TORQUE)[0] == 1
    bus.faults.set_voltage(5.5, servo_id=2)  # Min Voltage Limit is 6.0 V
    assert ph.ping(port, 2)[2] & dxl.ERRBIT_VOLTAGE


def test_corrupted_status_is_rejected_by_the_sdk(bus, port, ph) -> None:
    bus.faults.corrupt_status(1)
    assert ph.read2ByteTxRx(port, 1, PRESENT)[1] == dxl.COMM_RX_CORRUPT
    assert ph.read2ByteTxRx(port, 1, PRESENT) == (512, dxl.COMM_SUCCESS, 0)


def test_a_bad_checksum_from_the_host_is_answered_with_the_checksum_bit(bus, port, ph) -> None:
    frame = bytearray(build_frame(1, 0x02, bytes([PRESENT, 2])))
    frame[-1] ^= 0x01
    port.clearPort()
    port.writePort(bytes(frame))
    port.setPacketTimeout(6)
    status, result = ph.rxPacket(port)
    assert result == dxl.COMM_SUCCESS and status[4] & dxl.ERRBIT_CHECKSUM
    assert bus.counters().checksum_failures == 1
