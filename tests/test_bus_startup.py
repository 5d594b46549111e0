"""Start-up on an emulated bus: the ping of every servo survives a lost reply, and says what it found."""

from __future__ import annotations

import pytest
from bus_support import (
    DYNAMIXEL_FILE,
    FEETECH_FILE,
    backend_on,
    connected_backend,
    emulator_for,
    load_for_tests,
    with_changes,
    write_hardware,
)

from robot_idle.emulator.packets import Fate
from robot_idle.errors import BusError


def test_feetech_startup_ping_retries_a_lost_model_number_reply(default_robot) -> None:
    """A Feetech ping is a ping then a model-number read: losing the read's reply is retried like any read."""
    hw = load_for_tests(FEETECH_FILE)
    knee = hw.joints["l_knee"].id
    with emulator_for(hw, FEETECH_FILE, default_robot) as emulator:
        emulator.faults.drop_status(knee, 1, after=1)  # the ping is answered, the model-number read is not
        with connected_backend(emulator, hw, FEETECH_FILE, default_robot) as backend:
            stats = backend.stats()
        assert emulator.counters().dropped_status == 1
    assert stats.retries == 1


def test_a_lost_startup_reply_past_the_retries_is_named_as_the_startup_ping(default_robot) -> None:
    hw = with_changes(FEETECH_FILE, bus={"retries": 0})
    knee = hw.joints["l_knee"].id
    with emulator_for(hw, FEETECH_FILE, default_robot) as emulator:
        emulator.faults.drop_status(knee, 1, after=1)
        backend = backend_on(emulator, hw, FEETECH_FILE, default_robot)
        with pytest.raises(BusError) as info:
            backend.connect()
        backend.close()
    message = str(info.value)
    assert "start-up ping" in message and f"servo {knee} (l_knee" in message and "missing" in message
    assert message.startswith(emulator.port) and "\n" not in message


@pytest.mark.parametrize("path", [DYNAMIXEL_FILE, FEETECH_FILE], ids=lambda p: p.name)
def test_servos_answering_at_another_baud_rate_are_named_with_it(path, default_robot) -> None:
    """Servos at 1 Mbps, the file at 57600: not 'not answering' alone, but the rate they do answer at."""
    at_1m = load_for_tests(path)
    at_57600 = with_changes(path, bus={"baud_bps": 57600})
    with emulator_for(at_1m, path, default_robot) as emulator:
        backend = backend_on(emulator, at_57600, path, default_robot)
        with pytest.raises(BusError) as info:
            backend.connect()
        backend.close()
    message = str(info.value)
    assert f"{len(at_1m.joints)} servo(s) not answering" in message
    assert "answers at 1000000 bps" in message and "bus.baud_bps" in message and str(path) in message
    assert "\n" not in message


def test_a_missing_servo_gets_no_baud_rate_hint(default_robot) -> None:
    hw = load_for_tests(DYNAMIXEL_FILE)
    knee = hw.joints["l_knee"].id
    with emulator_for(hw, DYNAMIXEL_FILE, default_robot, skip_ids=[knee]) as emulator:
        backend = backend_on(emulator, hw, DYNAMIXEL_FILE, default_robot)
        with pytest.raises(BusError) as info:
            backend.connect()
        # After the probe the port is back at the file's rate: the others still answer.
        assert backend.link.baud_bps == hw.bus.baud_bps
        assert backend.link.ping(hw.joints["r_knee"].id) is not None
        backend.close()
    message = str(info.value)
    assert f"1 servo(s) not answering: id {knee} (l_knee)" in message and "answers at" not in message


def test_a_servo_whose_ping_and_retry_are_both_lost_is_looked_at_again_after_a_pause(default_robot) -> None:
    # A host stall through a ping and its immediate retry named healthy servos as not answering (a loaded host).
    hw = load_for_tests(DYNAMIXEL_FILE)
    knee = hw.joints["l_knee"].id
    with emulator_for(hw, DYNAMIXEL_FILE, default_robot) as emulator:
        emulator.faults.drop_status(knee, 2)
        with connected_backend(emulator, hw, DYNAMIXEL_FILE, default_robot) as backend:
            assert backend.link.ping(knee) is not None
        assert emulator.counters().dropped_status == 2


@pytest.mark.parametrize("path", [DYNAMIXEL_FILE, FEETECH_FILE], ids=lambda p: p.name)
def test_two_servos_on_one_id_are_named_as_a_garbled_ping_not_a_missing_servo(path, default_robot) -> None:
    hw = load_for_tests(path)
    knee = hw.joints["l_knee"].id
    with emulator_for(hw, path, default_robot, twice_ids=[knee]) as emulator:
        backend = backend_on(emulator, hw, path, default_robot)
        with pytest.raises(BusError) as info:
            backend.connect()
        backend.close()
    message = str(info.value)
    assert f"servo {knee} (l_knee" in message and "not answering" not in message
    assert "garbled reply to ping (two servos on one id, or a baud-rate mismatch?)" in message
    assert message.startswith(emulator.port) and "\n" not in message


def test_one_corrupt_startup_ping_reply_is_pinged_again(default_robot) -> None:
    hw = with_changes(DYNAMIXEL_FILE, bus={"retries": 0})
    knee = hw.joints["l_knee"].id
    with emulator_for(hw, DYNAMIXEL_FILE, default_robot) as emulator:
        emulator.faults.corrupt_status(knee)
        with connected_backend(emulator, hw, DYNAMIXEL_FILE, default_robot) as backend:
            assert backend.link.ping(knee) is not None
        assert emulator.counters().corrupted_status == 1


def test_a_garbled_startup_ping_then_silence_is_named_garbled_not_missing(default_robot) -> None:
    # Broken bytes are something on the id; the retry timing out did not make it a missing servo.
    hw = with_changes(DYNAMIXEL_FILE, bus={"retries": 0})
    knee = hw.joints["l_knee"].id
    with emulator_for(hw, DYNAMIXEL_FILE, default_robot) as emulator:
        emulator.faults.script_status(knee, [Fate.CORRUPT] + [Fate.DROP] * 3)  # the second look's pings too
        backend = backend_on(emulator, hw, DYNAMIXEL_FILE, default_robot)
        with pytest.raises(BusError) as info:
            backend.connect()
        backend.close()
    message = str(info.value)
    assert f"servo {knee} (l_knee" in message and "not answering" not in message
    assert "garbled reply to ping" in message and "1 of 2 tries, no reply to the rest" in message
    assert message.startswith(emulator.port) and "\n" not in message


def _protocol_1_file(tmp_path):
    """The default robot's Dynamixel file on MX-28 servos, Protocol 1.0 (no bus watchdog there)."""
    import yaml

    joints = yaml.safe_load(DYNAMIXEL_FILE.read_text())["joints"]
    swapped = sorted({j["model"] for j in joints.values()})
    return write_hardware(
        tmp_path,
        DYNAMIXEL_FILE,
        bus={"protocol": 1.0, "watchdog_ms": 0},
        joints={name: {**j, "model": "MX-28"} for name, j in joints.items()},
        servo_substitutions={model: "MX-28" for model in swapped},
    )


def test_a_protocol_1_ping_retried_after_a_late_model_number_reply_reads_the_number(tmp_path, default_robot) -> None:
    """Protocol 1.0's ping reads the model number after the ping. When that read's reply comes late, the
    retried ping is answered by it and the retry's own ping reply comes during the next read: that read
    must pass over it (another length) and not take it for its answer (the SDK's readTxRx did, and
    indexed past the ping reply's end: IndexError)."""
    path = _protocol_1_file(tmp_path)
    hw = load_for_tests(path)
    knee = hw.joints["l_knee"].id
    margin_s = hw.bus.status_timeout_ms / 1000.0
    with emulator_for(hw, path, default_robot) as emulator:
        emulator.faults.delay_status(knee, 1.5 * margin_s, after=1)  # the first model-number read's reply
        emulator.faults.delay_status(knee, 0.3 * margin_s)  # then the retried ping's
        with connected_backend(emulator, hw, path, default_robot) as backend:
            stats = backend.stats()
            passed_over = backend.link.late_rx_bytes
            assert backend.link.ping(knee) == backend.channels[0].model.model_number  # MX-28's, read afresh
    assert stats.retries == 1
    assert passed_over == 6  # the retried ping's own reply (FF FF id 2 error checksum), passed over by the read
