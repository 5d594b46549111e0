"""dynamixel_sdk (Protocol 2.0) over a real pty against the emulated X-series servos."""

from __future__ import annotations

import os
import random
import time
from collections.abc import Iterator

import dynamixel_sdk as dxl
import pytest
from bus_support import open_sdk_port, patient_sdks, wait_until

from robot_idle.emulator import BusEmulator
from robot_idle.emulator.dynamixel2 import (
    Dynamixel2Parser,
    build_frame,
    crc16,
    stuff,
    unstuff,
)
from robot_idle.emulator.packets import ChecksumFailure, Instruction

BAUD = 1_000_000
MODELS = {1: "XL430-W250", 2: "XM430-W350", 3: "XL330-M288"}
GOAL, PRESENT, TORQUE, LED = 116, 132, 64, 65


@pytest.fixture(autouse=True)
def patient_sdk(monkeypatch: pytest.MonkeyPatch) -> None:
    patient_sdks(monkeypatch, dxl)


@pytest.fixture
def bus() -> Iterator[BusEmulator]:
    with BusEmulator.with_models(MODELS, baud_bps=BAUD) as emulator:
        yield emulator


@pytest.fixture
def port(bus: BusEmulator) -> Iterator[dxl.PortHandler]:
    handler = open_sdk_port(dxl, bus, BAUD)
    yield handler
    handler.closePort()


@pytest.fixture
def ph() -> dxl.Protocol2PacketHandler:
    return dxl.PacketHandler(2.0)


def test_crc_and_stuffing_match_the_sdk() -> None:
    handler = dxl.PacketHandler(2.0)
    rng = random.Random(7)
    for _ in range(200):
        data = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 60)))
        assert crc16(data) == handler.updateCRC(0, list(data), len(data))
    body = bytes([0x55, 0x00, 0xFF, 0xFF, 0xFD, 0x01, 0xFF, 0xFF, 0xFD])
    length = (len(body) + 2).to_bytes(2, "little")
    stuffed = stuff(length, body)
    assert stuffed == bytes([0x55, 0x00, 0xFF, 0xFF, 0xFD, 0xFD, 0x01, 0xFF, 0xFF, 0xFD, 0xFD])
    assert unstuff(length, stuffed) == body
    # The SDK's own stuffing of the same instruction packet gives the same frame.
    frame = build_frame(1, 0x03, bytes([0x74, 0x00, 0xFF, 0xFF, 0xFD, 0x00]))
    packet = [0] * 20
    packet[4], packet[5], packet[6], packet[7] = 1, 9, 0, 0x03
    packet[8:14] = [0x74, 0x00, 0xFF, 0xFF, 0xFD, 0x00]
    packet = handler.addStuffing(packet)
    total = packet[5] + 7
    packet[0:4] = [0xFF, 0xFF, 0xFD, 0x00]
    crc = handler.updateCRC(0, packet, total - 2)
    packet[total - 2], packet[total - 1] = crc & 0xFF, crc >> 8
    assert bytes(packet[:total]) == frame


def test_parser_resynchronises_on_garbage_and_split_packets() -> None:
    parser = Dynamixel2Parser()
    ping = build_frame(1, 0x01, b"")
    write = build_frame(2, 0x03, bytes([0x41, 0x00, 0xFF, 0xFF, 0xFD]))
    bad = bytearray(build_frame(3, 0x01, b""))
    bad[-1] ^= 0x5A
    stream = b"\x00\xff\x13\xff\xff" + ping + b"\xff\xff\xfd" + bytes(bad) + write
    found = []
    for byte in stream:  # one byte at a time, as a slow wire delivers them
        found += parser.feed(bytes([byte]))
    instructions = [p for p in found if isinstance(p, Instruction)]
    assert [(p.servo_id, p.instruction) for p in instructions] == [(1, 0x01), (2, 0x03)]
    assert instructions[1].params == bytes([0x41, 0x00, 0xFF, 0xFF, 0xFD])  # unstuffed
    assert [p.servo_id for p in found if isinstance(p, ChecksumFailure)] == [3]
    assert parser.checksum_failures == 1 and parser.garbage_bytes > 0


def test_ping_identifies_each_model_and_a_missing_id_times_out(port, ph) -> None:
    assert ph.ping(port, 1) == (1060, dxl.COMM_SUCCESS, 0)
    assert ph.ping(port, 2) == (1020, dxl.COMM_SUCCESS, 0)
    assert ph.ping(port, 3) == (1200, dxl.COMM_SUCCESS, 0)
    assert ph.ping(port, 9)[1] == dxl.COMM_RX_TIMEOUT
    found, result = ph.broadcastPing(port)
    assert result == dxl.COMM_SUCCESS
    assert {servo_id: model for servo_id, (model, _) in found.items()} == {1: 1060, 2: 1020, 3: 1200}


def test_read_and_write_one_two_and_four_bytes(bus, port, ph) -> None:
    assert ph.write1ByteTxRx(port, 1, LED, 1) == (dxl.COMM_SUCCESS, 0)
    assert ph.read1ByteTxRx(port, 1, LED) == (1, dxl.COMM_SUCCESS, 0)
    assert ph.read2ByteTxRx(port, 1, 84) == (640, dxl.COMM_SUCCESS, 0)  # Position P Gain
    assert ph.write2ByteTxRx(port, 1, 84, 900) == (dxl.COMM_SUCCESS, 0)
    assert ph.read2ByteTxRx(port, 1, 84)[0] == 900
    assert ph.read4ByteTxRx(port, 2, PRESENT) == (2048, dxl.COMM_SUCCESS, 0)
    assert ph.write4ByteTxRx(port, 2, GOAL, 1000) == (dxl.COMM_SUCCESS, 0)
    assert ph.read4ByteTxRx(port, 2, GOAL)[0] == 1000
    assert ph.read2ByteTxRx(port, 2, 144)[0] == 120  # 12.0 V
    assert ph.read1ByteTxRx(port, 2, 146)[0] == 30  # 30 C
    assert bus.logged_values(2, "goal_position")[-1][1] == 1000


def test_values_that_need_byte_stuffing_survive_the_round_trip(port, ph) -> None:
    # Homing offset 0x00FDFFFF goes on the wire as FF FF FD 00: the SDK stuffs, the servo unstuffs.
    value = 0x00FDFFFF
    assert ph.write4ByteTxRx(port, 1, 20, value) == (dxl.COMM_SUCCESS, 0)
    assert ph.read4ByteTxRx(port, 1, 20) == (value, dxl.COMM_SUCCESS, 0)


def test_servo_rules_eeprom_read_only_and_limits(bus, port, ph) -> None:
    assert ph.write1ByteTxRx(port, 1, TORQUE, 1) == (dxl.COMM_SUCCESS, 0)
    # EEPROM (return delay time) is locked while torque is on: Access Error (7).
    assert ph.write1ByteTxRx(port, 1, 9, 0) == (dxl.COMM_SUCCESS, 7)
    assert ph.write1ByteTxRx(port, 1, TORQUE, 0) == (dxl.COMM_SUCCESS, 0)
    assert ph.write1ByteTxRx(port, 1, 9, 0) == (dxl.COMM_SUCCESS, 0)
    assert ph.read1ByteTxRx(port, 1, 9)[0] == 0
    # Present position is read-only.
    assert ph.write4ByteTxRx(port, 1, PRESENT, 5)[1] == 7
    # Goal outside [min, max] position limit: Data Limit Error (6), goal unchanged.
    assert ph.write4ByteTxRx(port, 1, 52, 1000) == (dxl.COMM_SUCCESS, 0)  # Min Position Limit
    assert ph.write4ByteTxRx(port, 1, GOAL, 500) == (dxl.COMM_SUCCESS, 6)
    assert ph.read4ByteTxRx(port, 1, GOAL)[0] == 2048
    refused = [entry for entry in bus.write_log() if not entry.accepted]
    assert [(e.address, e.status) for e in refused] == [
        (9, "eeprom_locked"),
        (PRESENT, "read_only"),
        (GOAL, "data_limit"),
    ]
    # Reading past the control table: Access Error.
    assert ph.readTxRx(port, 1, 146, 4)[1:] == (dxl.COMM_SUCCESS, 7)


def test_present_position_follows_the_goal_with_torque_on(bus, port, ph) -> None:
    ph.write4ByteTxRx(port, 1, GOAL, 3000)
    time.sleep(0.05)
    assert ph.read4ByteTxRx(port, 1, PRESENT)[0] == 2048  # torque off: it does not move
    ph.write1ByteTxRx(port, 1, TORQUE, 1)
    assert ph.read4ByteTxRx(port, 1, GOAL)[0] == 2048  # torque on holds where it is
    ph.write4ByteTxRx(port, 1, GOAL, 3000)
    wait_until(lambda: ph.read4ByteTxRx(port, 1, PRESENT)[0] > 2048)
    wait_until(lambda: ph.read1ByteTxRx(port, 1, 122) == (0, dxl.COMM_SUCCESS, 0))  # Moving = 0
    assert ph.read4ByteTxRx(port, 1, PRESENT) == (3000, dxl.COMM_SUCCESS, 0)
    assert ph.read4ByteTxRx(port, 1, 128) == (0, dxl.COMM_SUCCESS, 0)


def test_sync_write_then_sync_read_and_fast_sync_read(bus, port, ph) -> None:
    writer = dxl.GroupSyncWrite(port, ph, GOAL, 4)
    goals = {1: 1111, 2: 2222, 3: 3333}
    for servo_id, goal in goals.items():
        assert writer.addParam(servo_id, list(goal.to_bytes(4, "little")))
    bus.reset_counters()
    assert writer.txPacket() == dxl.COMM_SUCCESS
    wait_until(lambda: all(bus.servo(i).goal_tick() == g for i, g in goals.items()))
    assert bus.counters().host_to_servo_bytes == 14 + 3 * (4 + 1)
    assert bus.counters().servo_to_host_bytes == 0

    reader = dxl.GroupSyncRead(port, ph, GOAL, 4)
    for servo_id in goals:
        reader.addParam(servo_id)
    bus.reset_counters()
    assert reader.txRxPacket() == dxl.COMM_SUCCESS
    assert {i: reader.getData(i, GOAL, 4) for i in goals} == goals
    counters = bus.counters()
    assert (counters.host_to_servo_bytes, counters.servo_to_host_bytes) == (14 + 3, 3 * (11 + 4))

    for servo_id in goals:
        bus.servo(servo_id).set_value("goal_position", 0)
    bus.reset_counters()
    assert reader.fastSyncRead() == dxl.COMM_SUCCESS
    assert {i: reader.getData(i, GOAL, 4) for i in goals} == {1: 0, 2: 0, 3: 0}
    counters = bus.counters()
    assert (counters.host_to_servo_bytes, counters.servo_to_host_bytes) == (14 + 3, 8 + 3 * (4 + 4))
    assert counters.status_frames == 1


def test_bulk_read_and_bulk_write(bus, port, ph) -> None:
    writer = dxl.GroupBulkWrite(port, ph)
    assert writer.addParam(1, LED, 1, [1])
    assert writer.addParam(2, GOAL, 4, list((777).to_bytes(4, "little")))
    assert writer.txPacket() == dxl.COMM_SUCCESS
    wait_until(lambda: bus.servo(2).goal_tick() == 777)
    assert bus.servo(1).value("led") == 1

    reader = dxl.GroupBulkRead(port, ph)
    assert reader.addParam(1, LED, 1)
    assert reader.addParam(2, GOAL, 4)
    assert reader.addParam(3, 144, 3)  # voltage and temperature together
    assert reader.txRxPacket() == dxl.COMM_SUCCESS
    assert reader.getData(1, LED, 1) == 1
    assert reader.getData(2, GOAL, 4) == 777
    assert reader.getData(3, 144, 2) == 50 and reader.getData(3, 146, 1) == 30
    assert reader.fastBulkRead() == dxl.COMM_SUCCESS
    assert reader.getData(2, GOAL, 4) == 777 and reader.getData(3, 146, 1) == 30


def test_reg_write_action_reboot_and_factory_reset(bus, port, ph) -> None:
    assert ph.regWriteTxRx(port, 1, LED, 1, [1]) == (dxl.COMM_SUCCESS, 0)
    assert ph.read1ByteTxRx(port, 1, 69)[0] == 1  # Registered Instruction
    assert bus.servo(1).value("led") == 0
    assert ph.action(port, dxl.BROADCAST_ID) == dxl.COMM_SUCCESS
    wait_until(lambda: bus.servo(1).value("led") == 1)

    ph.write1ByteTxRx(port, 1, 9, 0)  # EEPROM survives a reboot
    assert ph.reboot(port, 1) == (dxl.COMM_SUCCESS, 0)
    assert ph.read1ByteTxRx(port, 1, LED)[0] == 0
    assert ph.read1ByteTxRx(port, 1, 9)[0] == 0

    ph.write1ByteTxRx(port, 2, 7, 12)  # ID 2 -> 12
    assert ph.ping(port, 12)[0] == 1020 and ph.ping(port, 2)[1] == dxl.COMM_RX_TIMEOUT
    assert ph.factoryReset(port, 12, 0x02) == (dxl.COMM_SUCCESS, 0)  # all but ID and baud
    assert ph.ping(port, 12)[0] == 1020
    assert ph.factoryReset(port, 12, 0xFF) == (dxl.COMM_SUCCESS, 0)  # everything: ID back to 1
    assert bus.servo(1).model.name in ("XL430-W250", "XM430-W350")


def test_status_return_level_one_silences_write_replies(port, ph) -> None:
    # The level applies as soon as it is written: even that write gets no status back.
    assert ph.write1ByteTxRx(port, 3, 68, 1)[0] == dxl.COMM_RX_TIMEOUT
    assert ph.write1ByteTxRx(port, 3, LED, 1)[0] == dxl.COMM_RX_TIMEOUT
    assert ph.read1ByteTxRx(port, 3, LED) == (1, dxl.COMM_SUCCESS, 0)
    assert ph.ping(port, 3)[1] == dxl.COMM_SUCCESS


def test_servos_only_hear_a_host_at_their_baud_rate(bus, port, ph) -> None:
    assert port.setBaudRate(57600)
    assert ph.ping(port, 1)[1] == dxl.COMM_RX_TIMEOUT
    bus.servo(1).set_value("baud_rate", 1)  # 57600
    assert ph.ping(port, 1)[1] == dxl.COMM_SUCCESS
    assert port.setBaudRate(BAUD)
    assert ph.ping(port, 1)[1] == dxl.COMM_RX_TIMEOUT
    assert ph.ping(port, 2)[1] == dxl.COMM_SUCCESS


def test_bus_watchdog_stops_a_servo_when_the_host_goes_quiet(bus, port, ph) -> None:
    ph.write1ByteTxRx(port, 1, TORQUE, 1)
    assert ph.write1ByteTxRx(port, 1, 98, 2) == (dxl.COMM_SUCCESS, 0)  # 40 ms
    wait_until(lambda: bus.servo(1).value("bus_watchdog") == 0xFF)
    assert ph.read1ByteTxRx(port, 1, 98)[0] == 0xFF
    assert ph.write4ByteTxRx(port, 1, GOAL, 2500) == (dxl.COMM_SUCCESS, 4)  # Data Range Error
    assert ph.write1ByteTxRx(port, 1, 98, 0) == (dxl.COMM_SUCCESS, 0)
    assert ph.write4ByteTxRx(port, 1, GOAL, 2500) == (dxl.COMM_SUCCESS, 0)


def test_garbage_on_the_line_does_not_stop_the_servos(bus, port, ph) -> None:
    port.writePort(bytes([0xFF, 0xFF, 0xFD, 0x00, 0x01, 0xF0]))  # a header claiming 240 bytes...
    time.sleep(0.05)  # ...then silence: servos time it out
    port.writePort(bytes(random.Random(3).randrange(256) for _ in range(300)))
    time.sleep(0.05)
    assert ph.ping(port, 1)[1] == dxl.COMM_SUCCESS
    assert bus.counters().garbage_bytes > 0


def test_return_delay_time_can_be_honoured() -> None:
    with BusEmulator.with_models({1: "XL430-W250"}, baud_bps=BAUD, honour_return_delay=True) as bus:
        handler = dxl.PortHandler(bus.port)
        assert handler.openPort()
        try:
            ph = dxl.PacketHandler(2.0)
            assert bus.return_delay_s(bus.servo(1)) == pytest.approx(250 * 2e-6)
            assert ph.ping(handler, 1)[1] == dxl.COMM_SUCCESS
        finally:
            handler.closePort()


def test_port_path_is_a_real_terminal(bus) -> None:
    fd = os.open(bus.port, os.O_RDWR | os.O_NOCTTY)
    try:
        assert os.isatty(fd)
    finally:
        os.close(fd)
