"""scservo_sdk over a real pty against emulated Feetech STS3215 (little-endian) and SCS0009 (big-endian)."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
import scservo_sdk as scs
from bus_support import open_sdk_port, patient_sdks, wait_until

from robot_idle.emulator import BusEmulator

BAUD = 1_000_000
TORQUE, GOAL, LOCK_STS, LOCK_SCS, PRESENT = 40, 42, 55, 48, 56


@pytest.fixture(autouse=True)
def patient_sdk(monkeypatch: pytest.MonkeyPatch) -> None:
    patient_sdks(monkeypatch, scs)


@pytest.fixture
def sts_bus() -> Iterator[BusEmulator]:
    with BusEmulator.with_models({1: "STS3215", 2: "STS3215", 3: "STS3215"}, baud_bps=BAUD) as bus:
        yield bus


@pytest.fixture
def scs_bus() -> Iterator[BusEmulator]:
    with BusEmulator.with_models({7: "SCS0009", 8: "SCS0009"}, baud_bps=BAUD) as bus:
        yield bus


@pytest.fixture
def sts(sts_bus: BusEmulator) -> Iterator[tuple[scs.PortHandler, object]]:
    handler = open_sdk_port(scs, sts_bus, BAUD)
    ph = scs.PacketHandler(0)  # the SDK keeps byte order module-wide: set per test
    yield handler, ph
    handler.closePort()


@pytest.fixture
def scs_port(scs_bus: BusEmulator) -> Iterator[tuple[scs.PortHandler, object]]:
    handler = open_sdk_port(scs, scs_bus, BAUD)
    ph = scs.PacketHandler(1)
    yield handler, ph
    handler.closePort()
    scs.PacketHandler(0)


def test_sts_ping_read_write_little_endian(sts_bus, sts) -> None:
    port, ph = sts
    assert ph.ping(port, 1) == (777, scs.COMM_SUCCESS, 0)
    assert ph.ping(port, 4)[1] == scs.COMM_RX_TIMEOUT
    assert ph.read2ByteTxRx(port, 1, PRESENT) == (2048, scs.COMM_SUCCESS, 0)
    assert ph.write2ByteTxRx(port, 1, GOAL, 0x0102) == (scs.COMM_SUCCESS, 0)
    assert sts_bus.servo(1).host_read(GOAL, 2) == bytes([0x02, 0x01])  # low byte first
    assert ph.read2ByteTxRx(port, 1, GOAL)[0] == 0x0102
    assert ph.read1ByteTxRx(port, 1, 62)[0] == 74  # 7.4 V


def test_scs_ping_read_write_big_endian(scs_bus, scs_port) -> None:
    port, ph = scs_port
    assert ph.ping(port, 7) == (1284, scs.COMM_SUCCESS, 0)
    assert scs_bus.servo(7).host_read(3, 2) == bytes([0x05, 0x04])  # 1284, high byte first
    assert ph.read2ByteTxRx(port, 7, PRESENT) == (512, scs.COMM_SUCCESS, 0)
    assert ph.write2ByteTxRx(port, 7, GOAL, 0x0102) == (scs.COMM_SUCCESS, 0)
    assert scs_bus.servo(7).host_read(GOAL, 2) == bytes([0x01, 0x02])
    assert scs_bus.servo(7).goal_tick() == 0x0102
    assert ph.read2ByteTxRx(port, 7, GOAL)[0] == 0x0102


def test_sts_sync_write_sync_read_and_motion(sts_bus, sts) -> None:
    port, ph = sts
    for servo_id in (1, 2, 3):
        assert ph.write1ByteTxRx(port, servo_id, TORQUE, 1) == (scs.COMM_SUCCESS, 0)
    writer = scs.GroupSyncWrite(port, ph, GOAL, 2)
    goals = {1: 1000, 2: 2100, 3: 3000}
    for servo_id, goal in goals.items():
        assert writer.addParam(servo_id, [scs.SCS_LOBYTE(goal), scs.SCS_HIBYTE(goal)])
    sts_bus.reset_counters()
    assert writer.txPacket() == scs.COMM_SUCCESS
    wait_until(lambda: all(sts_bus.servo(i).goal_tick() == g for i, g in goals.items()))
    assert sts_bus.counters().host_to_servo_bytes == 8 + 3 * (2 + 1)

    reader = scs.GroupSyncRead(port, ph, PRESENT, 2)
    for servo_id in goals:
        reader.addParam(servo_id)

    def arrived() -> bool:
        return reader.txRxPacket() == scs.COMM_SUCCESS and all(
            reader.getData(i, PRESENT, 2) == g for i, g in goals.items()
        )

    wait_until(arrived)
    sts_bus.reset_counters()
    assert reader.txRxPacket() == scs.COMM_SUCCESS
    counters = sts_bus.counters()
    assert (counters.host_to_servo_bytes, counters.servo_to_host_bytes) == (8 + 3, 3 * (6 + 2))


def test_scs_sync_read_big_endian(scs_bus, scs_port) -> None:
    port, ph = scs_port
    reader = scs.GroupSyncRead(port, ph, GOAL, 2)
    reader.addParam(7)
    reader.addParam(8)
    scs_bus.servo(8).set_value("goal_position", 700)
    assert reader.txRxPacket() == scs.COMM_SUCCESS
    assert reader.getData(7, GOAL, 2) == 512 and reader.getData(8, GOAL, 2) == 700


def test_sts_lock_decides_whether_eeprom_writes_survive_power_off(sts_bus, sts) -> None:
    port, ph = sts
    assert ph.read1ByteTxRx(port, 1, LOCK_STS)[0] == 1
    assert ph.write1ByteTxRx(port, 1, 7, 0) == (scs.COMM_SUCCESS, 0)  # return delay 0...
    assert ph.read1ByteTxRx(port, 1, 7)[0] == 0  # ...in effect now
    sts_bus.faults.power_cycle(1)
    assert ph.read1ByteTxRx(port, 1, 7)[0] == 250  # ...lost at power-off
    assert ph.write1ByteTxRx(port, 1, LOCK_STS, 0) == (scs.COMM_SUCCESS, 0)
    assert ph.write1ByteTxRx(port, 1, 7, 0) == (scs.COMM_SUCCESS, 0)
    sts_bus.faults.power_cycle(1)
    assert ph.read1ByteTxRx(port, 1, 7)[0] == 0


def test_goal_is_clamped_to_the_angle_limits(sts_bus, sts) -> None:
    port, ph = sts
    ph.write2ByteTxRx(port, 2, 11, 3000)  # Max Position Limit
    assert ph.write2ByteTxRx(port, 2, GOAL, 4000) == (scs.COMM_SUCCESS, 0)
    assert ph.read2ByteTxRx(port, 2, GOAL)[0] == 3000


def test_status_level_zero_answers_only_ping_and_read(sts_bus, sts) -> None:
    port, ph = sts
    ph.write1ByteTxRx(port, 3, 8, 0)
    assert ph.write1ByteTxRx(port, 3, TORQUE, 1)[0] == scs.COMM_RX_TIMEOUT
    assert ph.read1ByteTxRx(port, 3, TORQUE) == (1, scs.COMM_SUCCESS, 0)
    assert ph.ping(port, 3)[1] == scs.COMM_SUCCESS


def test_error_bits_and_faults(sts_bus, sts) -> None:
    port, ph = sts
    sts_bus.faults.set_voltage(3.5, servo_id=1)  # min 4.0 V
    value, result, error = ph.read1ByteTxRx(port, 1, 62)
    assert (value, result) == (35, scs.COMM_SUCCESS) and error & scs.ERRBIT_VOLTAGE
    assert ph.read1ByteTxRx(port, 1, 65)[0] & scs.ERRBIT_VOLTAGE  # Status register
    sts_bus.faults.corrupt_status(2)
    assert ph.read2ByteTxRx(port, 2, PRESENT)[1] == scs.COMM_RX_CORRUPT
    sts_bus.faults.drop_status(2)
    assert ph.read2ByteTxRx(port, 2, PRESENT)[1] == scs.COMM_RX_TIMEOUT
    assert ph.read2ByteTxRx(port, 2, PRESENT) == (2048, scs.COMM_SUCCESS, 0)
    sts_bus.faults.silence(3)
    reader = scs.GroupSyncRead(port, ph, PRESENT, 2)
    for servo_id in (1, 2, 3):
        reader.addParam(servo_id)
    assert reader.txRxPacket() == scs.COMM_RX_TIMEOUT
