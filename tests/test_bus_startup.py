"""Start-up on an emulated bus: the ping of every servo survives a lost reply, and says what it found."""

from __future__ import annotations

import pytest
from bus_support import FEETECH_FILE, backend_on, connected_backend, emulator_for, load_for_tests, with_changes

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
