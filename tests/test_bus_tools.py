"""The bring-up commands over a real pty: scan, setup, calibrate, torque-off."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import yaml
from bus_support import DYNAMIXEL_FILE, FEETECH_FILE, backend_on, emulator_for, load_for_tests, write_hardware

from robot_idle.bus.hardware_file import load_hardware
from robot_idle.cli import main
from robot_idle.emulator import BusEmulator, EmulatedServo
from robot_idle.emulator.packets import Fate
from robot_idle.servos.catalogue import servo_model


def test_scan_finds_each_servo_at_its_baud_and_protocol(capsys) -> None:
    servos = [
        EmulatedServo(servo_model("XM430-W350"), 3, baud_bps=57600),
        EmulatedServo(servo_model("XL330-M288"), 7, baud_bps=1_000_000),
    ]
    with BusEmulator(servos) as emulator:
        code = main(
            [
                "scan",
                "--port",
                emulator.port,
                "--vendor",
                "dynamixel",
                "--baud",
                "57600",
                "--baud",
                "1000000",
                "--max-id",
                "10",
            ]
        )
    out = capsys.readouterr().out
    assert code == 0
    assert "dynamixel 2.0 at 57600 bps: 1 servo\n  id   3  XM430-W350" in out
    assert "dynamixel 2.0 at 1000000 bps: 1 servo\n  id   7  XL330-M288" in out
    assert "firmware 48" in out and "2 servos found" in out


def test_scan_tells_feetech_families_and_dynamixel_1_apart(capsys) -> None:
    feetech = [
        EmulatedServo(servo_model("STS3215"), 4, baud_bps=500_000),
        EmulatedServo(servo_model("SCS0009"), 6, baud_bps=1_000_000),
    ]
    with BusEmulator(feetech) as emulator:
        assert (
            main(
                [
                    "scan",
                    "--port",
                    emulator.port,
                    "--vendor",
                    "feetech",
                    "--baud",
                    "500000",
                    "--baud",
                    "1000000",
                    "--max-id",
                    "8",
                ]
            )
            == 0
        )
    out = capsys.readouterr().out
    assert "feetech sts at 500000 bps: 1 servo\n  id   4  STS3215" in out
    assert "feetech scs at 1000000 bps: 1 servo\n  id   6  SCS0009" in out
    with BusEmulator([EmulatedServo(servo_model("AX-12A"), 2, baud_bps=1_000_000)]) as emulator:
        assert main(["scan", "--port", emulator.port, "--baud", "1000000", "--max-id", "4"]) == 0
    out = capsys.readouterr().out
    assert "dynamixel 1.0 at 1000000 bps: 1 servo\n  id   2  AX-12A" in out and "1 servo found" in out


def test_scan_with_nothing_on_the_bus_says_what_to_check(capsys) -> None:
    with BusEmulator([EmulatedServo(servo_model("STS3215"), 1, baud_bps=1_000_000)]) as emulator:
        assert main(["scan", "--port", emulator.port, "--vendor", "dynamixel", "--baud", "57600", "--max-id", "3"]) == 1
    assert "no servos answered" in capsys.readouterr().err


@pytest.mark.parametrize("model", ["XL330-M288", "AX-12A", "STS3215"])
def test_scan_names_an_id_two_servos_answer_on(model, capsys) -> None:
    # Two servos on id 7 answer one ping together: their replies collide and the SDK reads a corrupt packet.
    # That is something answering, not an absent id (a newcomer's scan listed only id 3).
    servos = [EmulatedServo(servo_model(model), i, baud_bps=1_000_000) for i in (3, 7, 7)]
    with BusEmulator(servos) as emulator:
        code = main(["scan", "--port", emulator.port, "--baud", "1000000", "--max-id", "8"])
    captured = capsys.readouterr()
    assert code == 1
    assert f"id   3  {model}" in captured.out and "1 servo found" in captured.out
    assert "servo 7: garbled reply to ping (two servos on one id, or a baud-rate mismatch?)" in captured.out
    assert "id   7" not in captured.out


@pytest.mark.parametrize("model", ["XL330-M288", "AX-12A", "STS3215"])
def test_scan_pings_again_after_one_corrupt_reply(model, capsys) -> None:
    # A single corrupt reply is line noise, not two servos: the id is pinged again and found.
    with BusEmulator([EmulatedServo(servo_model(model), 7, baud_bps=1_000_000)]) as emulator:
        emulator.faults.corrupt_status(7)
        vendor = "feetech" if model == "STS3215" else "dynamixel"  # a Feetech servo answers 1.0 pings too
        code = main(["scan", "--port", emulator.port, "--vendor", vendor, "--baud", "1000000", "--max-id", "8"])
        assert emulator.counters().corrupted_status == 1
    out = capsys.readouterr().out
    assert code == 0 and f"id   7  {model}" in out and "garbled" not in out


@pytest.mark.parametrize("base", [DYNAMIXEL_FILE, FEETECH_FILE], ids=lambda p: p.name)
def test_setup_shows_the_diff_asks_and_writes(tmp_path, base, default_robot, capsys, monkeypatch) -> None:
    path = write_hardware(tmp_path, base)
    hw = load_for_tests(base)
    with emulator_for(hw, base, default_robot) as emulator:
        # Without a terminal and without --yes the answer is no: nothing is written.
        monkeypatch.setattr("sys.stdin.isatty", lambda: False)
        assert main(["setup", "--hardware", str(path), "--port", emulator.port]) == 1
        out = capsys.readouterr().out
        assert "return_delay_time 250 -> 0" in out and "nothing written" in out
        assert emulator.servo(1).value("return_delay_time") == 250
        assert main(["setup", "--hardware", str(path), "--port", emulator.port, "--yes"]) == 0
        assert "written and read back: 60 value(s) on 20 servo(s)" in capsys.readouterr().out
        emulator.faults.power_cycle()  # EEPROM writes must survive it (Feetech: Lock handled)
        backend = backend_on(emulator, hw, base, default_robot)
        backend.open_port()
        try:
            for ch in backend.channels:
                servo = emulator.servo(ch.servo_id)
                low, high = ch.units.allowed_ticks()
                assert servo.value("return_delay_time") == 0
                assert (servo.value("min_position_limit"), servo.value("max_position_limit")) == (low, high)
        finally:
            backend.close()
        assert main(["setup", "--hardware", str(path), "--port", emulator.port, "--yes"]) == 0
        assert "nothing to write" in capsys.readouterr().out


def _shafts_at(emulator, ticks: dict[int, float]) -> None:
    for servo_id, tick in ticks.items():
        servo = emulator.servo(servo_id)
        servo.drive_externally()
        servo.set_external_state(tick, 0.0)


def test_calibrate_writes_offsets_keeps_comments_and_a_backup(tmp_path, default_robot, capsys) -> None:
    path = tmp_path / "robot.yaml"
    shutil.copy(DYNAMIXEL_FILE, path)
    original = path.read_text()
    hw = load_hardware(path)
    rng = np.random.default_rng(3)
    misalignment = {spec.id: int(rng.integers(-60, 60)) for spec in hw.joints.values()}
    # Knee mounted so its zero sits right at the encoder's seam (reads 4090): the offset wraps.
    knee = hw.joints["l_knee"]
    with emulator_for(hw, path, default_robot) as emulator:
        _shafts_at(emulator, {i: 2048 + d for i, d in misalignment.items()})
        _shafts_at(emulator, {knee.id: 4090})
        text = original.replace(
            "l_knee:           {id:  4, model: XM430-W350, direction: 1",
            "l_knee:           {id:  4, model: XM430-W350, direction: -1",
        )
        path.write_text(text)
        assert main(["calibrate", "--hardware", str(path), "--port", emulator.port, "--yes"]) == 0
        out = capsys.readouterr().out
        assert "offsets written" in out
        calibrated = load_hardware(path)
        step = servo_model("XM430-W350").rad_per_tick
        for joint, spec in calibrated.joints.items():
            expected = (4090 - 2048) * step if joint == "l_knee" else misalignment[spec.id] * step
            assert spec.offset_rad == pytest.approx(expected, abs=1e-4), joint
        # Comments and layout survive; only offsets changed.
        new_text = path.read_text()
        assert "# turn; offset_rad: servo angle at joint zero" in new_text
        assert len(new_text.splitlines()) == len(text.splitlines())
        backups = list(tmp_path.glob("robot.yaml.*.bak"))
        assert len(backups) == 1 and backups[0].read_text() == text
        # The calibrated robot reads the reference pose; bending the knee reads as bending it.
        backend = backend_on(emulator, calibrated, path, default_robot)
        backend.open_port()
        try:
            assert np.allclose(backend.read_positions(), 0.0, atol=1e-3)
            index = default_robot.joint_index("l_knee")
            _shafts_at(emulator, {knee.id: 4090 - 1.0 / step})  # direction -1: the knee bends +1 rad
            assert backend.read_positions()[index] == pytest.approx(1.0, abs=2e-3)
        finally:
            backend.close()


def test_calibrate_leaves_a_file_whose_offsets_it_measures_again_untouched(tmp_path, default_robot, capsys) -> None:
    # A newcomer calibrated twice in the same pose: the second run rewrote the file (its mtime, and the
    # shipped "offset_rad: 0.0" as "0.00000") and left a backup, for nothing.
    path = tmp_path / "robot.yaml"
    shutil.copy(DYNAMIXEL_FILE, path)
    hw = load_hardware(path)
    with emulator_for(hw, path, default_robot) as emulator:
        for attempt in ("shipped", "calibrated"):
            if attempt == "calibrated":
                _shafts_at(emulator, {hw.joints["l_knee"].id: 2048 + 40})
                assert main(["calibrate", "--hardware", str(path), "--port", emulator.port, "--yes"]) == 0
                assert "offsets written" in capsys.readouterr().out
                for backup in tmp_path.glob("*.bak"):
                    backup.unlink()
            before, mtime = path.read_bytes(), path.stat().st_mtime_ns
            assert main(["calibrate", "--hardware", str(path), "--port", emulator.port, "--yes"]) == 0
            out = capsys.readouterr().out
            assert path.read_bytes() == before and path.stat().st_mtime_ns == mtime, attempt
            assert not list(tmp_path.glob("*.bak")), attempt
            assert f"{path} unchanged" in out and "offsets written" not in out, attempt


def test_calibrate_refuses_a_joint_whose_range_crosses_the_seam(tmp_path, default_robot, capsys) -> None:
    path = tmp_path / "robot.yaml"
    shutil.copy(DYNAMIXEL_FILE, path)
    before = path.read_text()
    hw = load_hardware(path)
    with emulator_for(hw, path, default_robot) as emulator:
        _shafts_at(emulator, {hw.joints["r_ankle_roll"].id: 4090})  # +-0.5 rad around the seam
        assert main(["calibrate", "--hardware", str(path), "--port", emulator.port, "--yes"]) == 1
    out = capsys.readouterr().out
    assert "r_ankle_roll" in out and "PROBLEM" in out and "nothing written" in out
    assert path.read_text() == before and not list(tmp_path.glob("*.bak"))


def test_calibrated_file_is_valid_yaml_with_offsets_added_where_missing(tmp_path) -> None:
    from robot_idle.bus.tools.calibration import with_offsets

    text = (
        "robot: default\njoints:\n  a: {id: 1, model: XL430-W250}\n  b:\n    id: 2\n"
        "    model: XL430-W250   # block style\n  c: {id: 3, model: XL430-W250, offset_rad: 0.1}\n"
    )
    out = with_offsets(text, {"a": 0.25, "b": -0.5, "c": 1.0}, "t.yaml")
    data = yaml.safe_load(out)
    assert [data["joints"][j]["offset_rad"] for j in "abc"] == [0.25, -0.5, 1.0]
    assert "# block style" in out


@pytest.mark.parametrize("base", [DYNAMIXEL_FILE, FEETECH_FILE], ids=lambda p: p.name)
def test_torque_off_with_the_file_and_by_broadcast(tmp_path, base, default_robot, capsys) -> None:
    path = write_hardware(tmp_path, base)
    hw = load_for_tests(base)
    with emulator_for(hw, base, default_robot) as emulator:
        for command in (
            ["torque-off", "--hardware", str(path), "--port", emulator.port],
            ["torque-off", "--port", emulator.port, "--vendor", hw.bus.vendor],
        ):
            backend = backend_on(emulator, hw, base, default_robot)
            backend.connect()
            backend.torque_on()
            backend.link.close()
            assert all(s.torque_enabled() for s in emulator.servos)
            assert main(command) == 0
            backend = backend_on(emulator, hw, base, default_robot)
            backend.open_port()
            backend.read_positions()  # a round trip: the emulator has handled the broadcast
            backend.link.close()
            assert not any(s.torque_enabled() for s in emulator.servos)
    assert "20 of 20 servos confirmed" in capsys.readouterr().out


@pytest.mark.parametrize("model,factory_baud", [("XM430-W350", 57600), ("STS3215", 1_000_000)])
def test_setup_assign_gives_a_new_servo_its_id_and_baud(tmp_path, model, factory_baud, capsys) -> None:
    base = DYNAMIXEL_FILE if model.startswith("XM") else FEETECH_FILE
    path = write_hardware(tmp_path, base)
    hw = load_hardware(path)  # the file's bus runs at 1 Mbps; a factory XM430 at 57600
    joint = "r_knee"
    fresh = EmulatedServo(servo_model(model), 1, baud_bps=factory_baud)  # factory id 1
    with BusEmulator([fresh]) as emulator:
        assert main(["setup", "--hardware", str(path), "--port", emulator.port, "--assign", joint, "--yes"]) == 0
        emulator.faults.power_cycle()
        assert fresh.servo_id == hw.joints[joint].id
        assert fresh.baud_bps == hw.bus.baud_bps
    assert f"answers at id {hw.joints[joint].id}" in capsys.readouterr().out


def test_setup_assign_wants_the_servo_alone(tmp_path, capsys) -> None:
    path = write_hardware(tmp_path, FEETECH_FILE)
    servos = [
        EmulatedServo(servo_model("STS3215"), 1, baud_bps=1_000_000),
        EmulatedServo(servo_model("STS3215"), 1, baud_bps=500_000),
    ]
    with BusEmulator(servos) as emulator:
        assert main(["setup", "--hardware", str(path), "--port", emulator.port, "--assign", "l_knee", "--yes"]) == 1
    assert "more than one servo answered" in capsys.readouterr().err


def test_setup_assign_pings_again_after_one_corrupt_reply(tmp_path, capsys) -> None:
    # A single corrupt reply to the search's ping (line noise) stopped the search with the ping's GarbledPing.
    path = write_hardware(tmp_path, FEETECH_FILE)
    fresh = EmulatedServo(servo_model("STS3215"), 1, baud_bps=1_000_000)
    with BusEmulator([fresh]) as emulator:
        emulator.faults.corrupt_status(1)
        assert main(["setup", "--hardware", str(path), "--port", emulator.port, "--assign", "l_knee", "--yes"]) == 0
        assert emulator.counters().corrupted_status == 1
    assert fresh.servo_id == load_hardware(path).joints["l_knee"].id


def test_setup_assign_pings_again_after_a_lost_model_number_reply(tmp_path, capsys) -> None:
    # The ping answered, the model-number read after it lost (on a loaded host, later than the tool's short margin):
    # the search stopped with `servo 1: status packet missing` (a CI run).
    path = write_hardware(tmp_path, FEETECH_FILE)
    fresh = EmulatedServo(servo_model("STS3215"), 1, baud_bps=1_000_000)
    with BusEmulator([fresh]) as emulator:
        emulator.faults.drop_status(1, count=1, after=1)  # the ping's reply goes, the read's is lost
        assert main(["setup", "--hardware", str(path), "--port", emulator.port, "--assign", "l_knee", "--yes"]) == 0
        assert emulator.counters().dropped_status == 1
    assert fresh.servo_id == load_hardware(path).joints["l_knee"].id


def test_setup_assign_tries_a_write_again_after_a_lost_and_a_spoilt_reply(tmp_path, capsys) -> None:
    # A reply lost or spoilt on the way (line noise; on a loaded host, an answer later than the tool's short
    # margin) stopped the set-up at once: `status packet missing`. The servo is known there: its writes
    # (torque off, Lock) are tried again, as start-up's reads are.
    path = write_hardware(tmp_path, FEETECH_FILE)
    fresh = EmulatedServo(servo_model("STS3215"), 1, baud_bps=1_000_000)
    with BusEmulator([fresh]) as emulator:
        # the search's ping and model-number read answered; the torque-off write's reply lost, then corrupt
        emulator.faults.script_status(1, [Fate.SEND, Fate.SEND, Fate.DROP, Fate.CORRUPT])
        assert main(["setup", "--hardware", str(path), "--port", emulator.port, "--assign", "l_knee", "--yes"]) == 0
        counts = emulator.counters()
    assert (counts.dropped_status, counts.corrupted_status) == (1, 1)
    assert fresh.servo_id == load_hardware(path).joints["l_knee"].id
