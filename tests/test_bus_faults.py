"""Each fault the emulator can inject gives the reaction the hardware file specifies."""

from __future__ import annotations

import time

import numpy as np
import pytest
from bus_support import (
    DYNAMIXEL_FILE,
    FEETECH_FILE,
    TEST_STATUS_TIMEOUT_MS,
    backend_on,
    emulator_for,
    load_for_tests,
    with_changes,
)

from robot_idle.bus.guarded_port import PortLost
from robot_idle.bus.link import StatusError
from robot_idle.errors import BusError, ServoFault

FILES = [DYNAMIXEL_FILE, FEETECH_FILE]
# Enough ticks for every servo to be monitored several times at the rate used below.
# The monitor samples on the clock (``monitoring.rate_hz`` full passes a second), not per tick: the health
# tests tick for this many full passes of it, more than the trip's samples in a row. A tick count would make
# them depend on how fast the host runs a tick.
MONITOR_PASSES = 6


class Rig:
    """An emulated bus and a connected backend for one hardware file."""

    def __init__(self, path, robot, hardware=None, **emulator_options) -> None:
        self.path = path
        self.robot = robot
        self.hw = hardware or load_for_tests(path)
        self.messages: list[str] = []
        self.emulator = emulator_for(self.hw, path, robot, q_rad=robot.stance_rad, **emulator_options)

    def __enter__(self) -> Rig:
        self.emulator.start()
        self.backend = backend_on(self.emulator, self.hw, self.path, self.robot, messages=self.messages)
        self.backend.connect()
        return self

    def __exit__(self, *exc) -> None:
        self.backend.close()
        self.emulator.stop()

    def channel(self, joint: str):
        return self.backend.channels[self.robot.joint_index(joint)]

    def ticks(self, n: int) -> None:
        for _ in range(n):
            self.backend.read()
            self.backend.write(self.robot.stance_rad)

    def monitor_passes(self, passes: int) -> None:
        """Tick until the health monitor has had time for ``passes`` full passes over the servos."""
        end = time.monotonic() + passes / self.hw.monitoring.rate_hz
        while time.monotonic() < end:
            self.ticks(1)


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_dropped_status_is_skipped_for_the_tick_and_counted(path, default_robot) -> None:
    hw = with_changes(path, bus={"fast_sync_read": "off"})
    with Rig(path, default_robot, hardware=hw) as rig:
        knee = rig.channel("l_knee")
        rig.ticks(1)
        moved = default_robot.stance_rad[knee.index] + 0.1
        servo = rig.emulator.servo(knee.servo_id)
        servo.drive_externally(True)  # the knee moves, but this tick's read of it is lost
        servo.set_external_state(float(knee.units.rad_to_ticks_exact(moved)), 0.0)
        rig.emulator.faults.drop_status(knee.servo_id, 1)
        skipped = rig.backend.read()
        stats = rig.backend.stats()
        fresh = rig.backend.read()
    # No retry in the tick: the last position stands in, the miss counted against the joint.
    assert skipped.q_rad[knee.index] == pytest.approx(default_robot.stance_rad[knee.index], abs=0.002)
    assert (stats.missing_status, stats.retries) == ({"l_knee": 1}, 0)
    assert fresh.q_rad[knee.index] == pytest.approx(moved, abs=0.002)  # read again next tick


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_corrupt_status_is_skipped_for_the_tick_and_counted(path, default_robot) -> None:
    with Rig(path, default_robot, hardware=with_changes(path, bus={"fast_sync_read": "off"})) as rig:
        knee = rig.channel("r_knee")
        rig.ticks(1)
        rig.emulator.faults.corrupt_status(knee.servo_id, 1)
        measured = rig.backend.read()
        stats = rig.backend.stats()
    assert measured.q_rad[knee.index] == pytest.approx(default_robot.stance_rad[knee.index], abs=0.002)
    assert stats.corrupt_status == {"r_knee": 1}
    assert (stats.missing_status, stats.retries) == ({"r_knee": 1}, 0)


@pytest.mark.parametrize("fault", ["drop", "corrupt"])
def test_a_broken_fast_sync_read_frame_keeps_the_pieces_before_the_break(fault, default_robot) -> None:
    """The pieces before a lost or corrupt one check by their own running CRCs and are kept;
    only the servos from the break on are asked again (one Sync Read), in the same tick."""
    with Rig(DYNAMIXEL_FILE, default_robot) as rig:
        assert rig.backend.read_mode.value == "fast"
        knee = rig.channel("l_knee")
        ids = [ch.servo_id for ch in rig.backend.channels]
        rig.ticks(1)
        rig.backend.monitor.pause()  # no health reads: every status frame counted below is the tick's
        rig.emulator.reset_counters()
        getattr(rig.emulator.faults, f"{fault}_status")(knee.servo_id, 1)
        measured = rig.backend.read()
        frames = rig.emulator.counters().status_frames
        stats = rig.backend.stats()
    assert np.allclose(measured.q_rad, default_robot.stance_rad, atol=0.002)
    assert (stats.missing_status, stats.retries, stats.fast_read_fallbacks) == ({}, 0, 1)
    assert stats.corrupt_status == ({"l_knee": 1} if fault == "corrupt" else {})
    # One Fast Sync Read frame, then one status packet per servo from the knee on.
    assert frames == 1 + len(ids) - ids.index(knee.servo_id)


def test_a_reply_later_than_the_margin_is_missing_not_waited_for(default_robot) -> None:
    """The margin is a silence: a reply that comes later than that after the one before it is
    missing (its bytes counted late), even though the SDK's packet timeout, the wire time of
    all 20 replies at 9600 bps (about 400 ms) plus the margin, has not run out."""
    hw = with_changes(DYNAMIXEL_FILE, bus={"baud_bps": 9600, "fast_sync_read": "off", "status_timeout_ms": 50.0})
    with Rig(DYNAMIXEL_FILE, default_robot, hardware=hw) as rig:
        last = rig.backend.channels[-1]
        rig.ticks(1)
        rig.emulator.faults.delay_status(last.servo_id, 0.25)  # 200 ms past the margin, ~190 ms short of the timeout
        rig.backend.read()
        missing = dict(rig.backend.stats().missing_status)
        time.sleep(0.4)  # the late reply is in by now; the next transaction finds it
        rig.backend.read()
        stats = rig.backend.stats()
    assert missing == {last.joint: 1}
    assert stats.late_rx_bytes > 0 and stats.missing_status == {last.joint: 1}


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_a_late_reply_is_not_taken_for_the_next_reads_answer(path, default_robot) -> None:
    """A reply that comes after its read gave up on it is another request's: the next read of
    that servo (a 1-byte temperature) must skip it and take its own answer, not the first byte
    of a late position reply."""
    hw = with_changes(path, bus={"fast_sync_read": "off"})
    with Rig(path, default_robot, hardware=hw) as rig:
        last = rig.backend.channels[-1]  # the last to answer: the others are not held up behind it
        temperature = last.model.register("present_temperature")
        rig.ticks(1)
        rig.backend.monitor.pause()
        servo = rig.emulator.servo(last.servo_id)
        late = servo.host_read(rig.backend.registers.state_start, rig.backend.registers.state_length)
        assert late is not None
        celsius = 41 if late[0] != 41 else 42  # unlike the late reply's first byte
        rig.emulator.faults.set_temperature(last.servo_id, celsius)
        # Longer than the whole read may wait (wire time + margin), shorter than the next read's margin.
        rig.emulator.faults.delay_status(last.servo_id, 1.5 * hw.bus.status_timeout_ms / 1000.0)
        rig.backend.read()
        assert rig.backend.stats().missing_status == {last.joint: 1}
        assert rig.backend.read_value(last.servo_id, temperature) == celsius


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_a_late_reply_that_lands_in_the_next_sync_read_is_not_taken_for_its_answer(path, default_robot) -> None:
    """A reply that came after its Sync Read gave up, landing in the next one's stream, has the servo's
    id and the length of its answer. It comes ahead of all of that read's replies, out of their turn
    (the servos answer in the request's order): it is counted late, and the servo's own answer taken.
    It used to be taken, and then each read took the one before's answer of that servo, a tick old."""
    hw = with_changes(path, bus={"fast_sync_read": "off"})
    with Rig(path, default_robot, hardware=hw) as rig:
        last = rig.backend.channels[-1]  # the last to answer: the others are not held up behind it
        rig.ticks(1)
        rig.backend.monitor.pause()
        # Longer than the read waits in silence, so it gives up; the reply then comes while the next
        # read waits for its first reply (or before its request, on a slow host: caught at the clear).
        rig.emulator.faults.delay_status(last.servo_id, 1.5 * hw.bus.status_timeout_ms / 1000.0)
        gave_up = rig.backend.read()
        assert rig.backend.stats().missing_status == {last.joint: 1}
        late_before = rig.backend.stats().late_rx_bytes
        moved = default_robot.stance_rad[last.index] + 0.1  # what the late reply does not say
        servo = rig.emulator.servo(last.servo_id)
        servo.drive_externally(True)
        servo.set_external_state(float(last.units.rad_to_ticks_exact(moved)), 0.0)
        readings = [rig.backend.read() for _ in range(3)]
        stats = rig.backend.stats()
    assert gave_up.q_rad[last.index] == pytest.approx(default_robot.stance_rad[last.index], abs=0.002)
    for measured in readings:
        assert measured.q_rad[last.index] == pytest.approx(moved, abs=0.002)
    assert stats.missing_status == {last.joint: 1}
    assert stats.late_rx_bytes > late_before


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_a_reply_that_lands_in_the_next_transaction_is_counted_late_to_the_byte(path, default_robot) -> None:
    """A failure at the host that no fault caused is a reply that came after its read gave up. Its
    bytes are counted late wherever they land: here past the clear before the next read, in that
    read's own stream, where its parser skips them (they used to go uncounted there, and benchmarks/
    bus_soak.py saw host failures that neither an injected fault nor a late byte explained)."""
    hw = with_changes(path, bus={"fast_sync_read": "off"})
    with Rig(path, default_robot, hardware=hw) as rig:
        last = rig.backend.channels[-1]  # the last to answer: the others are not held up behind it
        temperature = last.model.register("present_temperature")
        rig.ticks(1)
        rig.backend.monitor.pause()
        before = rig.backend.stats()
        rig.emulator.reset_counters()
        # Longer than the whole read may wait (wire time + margin), shorter than the next read's margin.
        rig.emulator.faults.delay_status(last.servo_id, 1.5 * hw.bus.status_timeout_ms / 1000.0)
        rig.backend.read()
        rig.backend.read_value(last.servo_id, temperature)
        after = rig.backend.stats()
        wire = rig.emulator.counters()
    layout = rig.backend.link.status_layout
    # The whole status packet: header and length field, then what the length counts.
    reply_bytes = (
        layout.length_index + layout.length_size_bytes + rig.backend.registers.state_length + layout.length_overhead
    )
    assert wire.faulted_frames == 0
    assert sum(after.failed_status.values()) - sum(before.failed_status.values()) == 1
    assert after.late_rx_bytes - before.late_rx_bytes == reply_bytes


# Every read() of these rigs makes its monitoring pass right after the tick's read, as a run's does
# twice a second: the monitor is due again this long after a pass.
EVERY_TICK_HZ = 100.0


def monitor_every_tick(path):
    return with_changes(path, bus={"fast_sync_read": "off"}, monitoring={"rate_hz": EVERY_TICK_HZ})


def read_with_monitoring(rig: Rig):
    time.sleep(2.0 / EVERY_TICK_HZ)  # the monitoring pass is due: it follows the tick's read in this read()
    return rig.backend.read()


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_a_late_position_reply_is_not_taken_for_the_monitoring_pass(path, default_robot) -> None:
    """A status packet does not say which read it answers. A servo's tick reply that comes after the
    tick's read gave up lands in the monitoring read that follows it; the Feetech monitoring block
    (voltage .. status register) and the tick's (position, velocity) were both 4 bytes, so the late
    position reply passed for the servo's health: its velocity's high byte read as the status register,
    a head turning at 256-511 steps/s as ``input voltage error``, and the run stopped (the 10-minute
    bus soak, 137 s in). Every read a bus repeats has its own reply length, so the late reply is a
    stray there (counted late) and the servo's own health reply is taken."""
    hw = monitor_every_tick(path)
    with Rig(path, default_robot, hardware=hw) as rig:
        last = rig.backend.channels[-1]  # the last to answer: the others are not held up behind it
        model = last.model
        servo = rig.emulator.servo(last.servo_id)
        servo.drive_externally(True)
        # A velocity whose raw value has bit 8 set: its high byte, read as a status register, is bit 0.
        raw_velocity = 300
        servo.set_external_state(
            float(last.units.rad_to_ticks_exact(default_robot.stance_rad[last.index])),
            raw_velocity * model.velocity_unit_rad_s / model.rad_per_tick,
        )
        celsius = 41
        rig.emulator.faults.set_temperature(last.servo_id, celsius)
        read_with_monitoring(rig)
        before = rig.backend.stats()
        # Longer than the tick's read may wait (wire time + margin), shorter than the next read's margin.
        rig.emulator.faults.delay_status(last.servo_id, 1.5 * hw.bus.status_timeout_ms / 1000.0)
        read_with_monitoring(rig)
        after = rig.backend.stats()
    assert after.missing_status == {last.joint: 1}  # the tick's read gave up on it
    assert after.last_health[last.joint]["temperature_c"] == celsius
    assert after.late_rx_bytes > before.late_rx_bytes
    assert not any("hardware error" in m for m in rig.messages)


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_a_late_monitoring_reply_is_not_taken_for_the_ticks_position(path, default_robot) -> None:
    """The other way round: a health reply that came after the monitoring read gave up, landing in
    the next tick's read, is not that servo's position (the Feetech voltage and temperature bytes
    read as a position 3.5 turns away)."""
    hw = monitor_every_tick(path)
    with Rig(path, default_robot, hardware=hw) as rig:
        last = rig.backend.channels[-1]
        read_with_monitoring(rig)
        # The next read's tick reply on time, its monitoring reply late (as above: by 1.5 margins).
        rig.emulator.faults.delay_status(last.servo_id, 1.5 * hw.bus.status_timeout_ms / 1000.0, after=1)
        read_with_monitoring(rig)
        measured = rig.backend.read()  # the late health reply lands in this tick's read
        stats = rig.backend.stats()
    assert measured.q_rad[last.index] == pytest.approx(default_robot.stance_rad[last.index], abs=0.002)
    assert stats.missing_status == {}
    assert stats.late_rx_bytes > 0


def test_a_late_reply_that_lands_before_a_fast_sync_read_frame_is_passed_over_not_taken_for_it(default_robot) -> None:
    """The SDK's Fast receive takes any valid status packet for the frame: a late reply of one servo
    arriving first used to fail the frame (a corrupt frame no fault caused, and a Sync Read of all
    servos after it). It is a stray: counted late, passed over, and the frame behind it is taken."""
    with Rig(DYNAMIXEL_FILE, default_robot) as rig:
        assert rig.backend.read_mode.value == "fast"
        elbow = rig.channel("l_elbow")
        temperature = elbow.model.register("present_temperature")
        rig.ticks(1)
        rig.backend.monitor.pause()
        before = rig.backend.stats()
        rig.emulator.faults.delay_status(elbow.servo_id, 1.5 * rig.hw.bus.status_timeout_ms / 1000.0)
        with pytest.raises(StatusError):
            rig.backend.link.read(elbow.servo_id, temperature.address, temperature.size_bytes)
        rig.backend.read()
        after = rig.backend.stats()
    layout = rig.backend.link.status_layout
    reply_bytes = layout.length_index + layout.length_size_bytes + temperature.size_bytes + layout.length_overhead
    assert sum(after.failed_status.values()) - sum(before.failed_status.values()) == 1  # the read that gave up
    assert after.fast_read_fallbacks == before.fast_read_fallbacks and after.missing_status == before.missing_status
    assert after.late_rx_bytes - before.late_rx_bytes == reply_bytes


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_the_margin_rises_to_late_replies_and_a_silent_servo_still_stops_the_robot(path, default_robot) -> None:
    """A loaded host answers late in bursts: a reply 1.2 margins late is missing once (unless the test host's
    own delays raised the margin first), its silence is measured when it comes, and the margin (up to
    ``status_timeout_max_ms``) then waits for the next ones, which are taken, not missing. A servo that stays silent is still missing on every read, and
    ``max_missed_status_in_a_row`` misses still stop the robot."""
    floor_ms = TEST_STATUS_TIMEOUT_MS  # the rigs' margin: a busy test host's thread switch is not a miss
    ceiling_ms = 2 * floor_ms
    hw = with_changes(path, bus={"fast_sync_read": "off", "status_timeout_max_ms": ceiling_ms})
    with Rig(path, default_robot, hardware=hw) as rig:
        last = rig.backend.channels[-1]  # the last to answer: the others are not held up behind it
        rig.backend.monitor.pause()
        rig.ticks(1)
        late_s = 1.2 * floor_ms / 1000.0  # late enough to be missed at the floor; the margin it raises (1.5 x)
        # leaves room below the ceiling for a loaded test host's own delays on top of it
        rig.emulator.faults.delay_status(last.servo_id, late_s)
        rig.ticks(1)
        # Missing once at the floor's margin; or not at all where the host's own delays had raised it already.
        missed_first = rig.backend.stats().missing_status.get(last.joint, 0)
        assert missed_first <= 1
        rig.ticks(2)  # the late reply is found, and measured
        rig.emulator.faults.delay_status(last.servo_id, late_s, count=3)
        rig.ticks(3)
        stats = rig.backend.stats()
        assert stats.missing_status.get(last.joint, 0) == missed_first  # the same lateness is waited for now
        assert floor_ms < stats.status_margin_highest_ms <= ceiling_ms
        rig.emulator.faults.silence(last.servo_id)
        limit = rig.hw.safety.max_missed_status_in_a_row
        for _ in range(limit - 1):
            rig.ticks(1)
        with pytest.raises(BusError) as info:
            rig.ticks(1)
    assert f"servo {last.servo_id} ({last.joint}" in str(info.value) and f"{limit} times in a row" in str(info.value)
    assert rig.backend.stats().missing_status == {last.joint: 1 + limit}


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_the_start_up_read_retries_until_every_servo_answered(path, default_robot) -> None:
    hw = with_changes(path, bus={"fast_sync_read": "off"})
    with Rig(path, default_robot, hardware=hw) as rig:
        knee = rig.channel("l_knee")
        retries = rig.backend.stats().retries  # the start-up ping's, if a reply came late
        rig.emulator.faults.drop_status(knee.servo_id, 1)
        q = rig.backend.read_positions()  # no last position to stand in yet: asked again
        assert q[knee.index] == pytest.approx(default_robot.stance_rad[knee.index], abs=0.002)
        assert rig.backend.stats().retries == retries + 1
        rig.emulator.faults.silence(knee.servo_id)
        with pytest.raises(BusError) as info:
            rig.backend.read_positions()
    assert f"servo {knee.servo_id} (l_knee" in str(info.value) and "did not answer" in str(info.value)


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_corrupt_replies_to_monitoring_reads_are_counted(path, default_robot) -> None:
    with Rig(path, default_robot) as rig:
        elbow = rig.channel("l_elbow")
        for _ in range(30):
            rig.emulator.faults.corrupt_status(elbow.servo_id, 1)
            assert rig.backend.monitor.sample(elbow) is not None  # the retry read it
        stats = rig.backend.stats()
        assert rig.emulator.counters().corrupted_status == 30
    assert stats.corrupt_status == {"l_elbow": 30}
    assert (stats.retries, stats.monitor_samples) == (30, 30)


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_silent_servo_stops_the_robot_after_the_configured_misses(path, default_robot) -> None:
    with Rig(path, default_robot) as rig:
        ankle = rig.channel("l_ankle_roll")
        limit = rig.hw.safety.max_missed_status_in_a_row
        rig.emulator.faults.silence(ankle.servo_id)
        for _ in range(limit - 1):  # the last known position stands in meanwhile
            measured = rig.backend.read()
            assert measured.q_rad[ankle.index] == pytest.approx(default_robot.stance_rad[ankle.index], abs=0.002)
        with pytest.raises(BusError) as info:
            rig.backend.read()
    message = str(info.value)
    assert f"servo {ankle.servo_id} (l_ankle_roll" in message and f"{limit} times in a row" in message
    assert rig.backend.stats().missing_status == {"l_ankle_roll": limit}


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_error_bits_stop_the_robot_naming_servo_joint_and_fault(path, default_robot) -> None:
    with Rig(path, default_robot) as rig:
        hip = rig.channel("r_hip_pitch")
        rig.ticks(2)
        rig.emulator.faults.set_error_bits(hip.servo_id, 0x20)  # overload, in every vendor's encoding
        with pytest.raises(ServoFault) as info:
            rig.ticks(2)
    message = str(info.value)
    assert f"servo {hip.servo_id} (r_hip_pitch" in message and "overload" in message


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_rising_temperature_derates_then_stops(path, default_robot) -> None:
    hw = with_changes(path, monitoring={"rate_hz": 5.0})
    with Rig(path, default_robot, hardware=hw) as rig:
        elbow = rig.channel("l_elbow")
        rig.emulator.faults.set_temperature(elbow.servo_id, hw.safety.derate_temperature_c + 1)
        rig.monitor_passes(MONITOR_PASSES)
        assert rig.backend.stats().derated == ("l_elbow",)
        assert any("l_elbow" in m and "limited to 60%" in m for m in rig.messages), rig.messages
        register = "goal_pwm" if rig.hw.bus.vendor == "dynamixel" else "torque_limit"
        written = [v for _, v in rig.emulator.logged_values(elbow.servo_id, register)]
        default = elbow.model.register(register).default
        assert written == [round(0.6 * default)]
        rig.emulator.faults.set_temperature(elbow.servo_id, hw.safety.max_temperature_c + 0.5)
        with pytest.raises(ServoFault) as info:
            rig.monitor_passes(MONITOR_PASSES)
    message = str(info.value)
    assert f"servo {elbow.servo_id} (l_elbow)" in message and "max_temperature_c" in message
    assert f"{hw.safety.max_temperature_c + 0.5:.0f} C" in message


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_low_voltage_stops_after_the_trip_samples(path, default_robot) -> None:
    hw = with_changes(path, monitoring={"rate_hz": 5.0})
    low = hw.safety.min_voltage_v - 0.2
    with Rig(path, default_robot, hardware=hw) as rig:
        rig.emulator.faults.set_voltage(low)
        with pytest.raises(ServoFault) as info:
            rig.monitor_passes(MONITOR_PASSES)
    message = str(info.value)
    assert f"{low:.1f} V" in message and f"{hw.safety.voltage_trip_samples} samples in a row" in message
    assert "servo " in message and "(" in message


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_vanished_port_is_one_line_naming_the_port(path, default_robot) -> None:
    with Rig(path, default_robot) as rig:
        rig.ticks(2)
        rig.emulator.faults.vanish()
        with pytest.raises(PortLost) as info:
            rig.ticks(3)
        assert rig.backend.port_lost
    message = str(info.value)
    assert message.startswith(rig.emulator.port) and "vanished" in message and "\n" not in message


def test_watchdog_stops_servos_when_the_host_goes_quiet_and_is_rearmed(default_robot) -> None:
    # No feeder (ride-through 0): the whole process frozen, nothing on the host could feed it.
    hardware = with_changes(DYNAMIXEL_FILE, bus={"stall_ride_through_ms": 0})
    with Rig(DYNAMIXEL_FILE, default_robot, hardware=hardware) as rig:
        rig.backend.write(default_robot.stance_rad)
        rig.backend.torque_on()
        assert rig.backend.arm_watchdog()
        rig.ticks(2)
        time.sleep(3 * rig.hw.bus.watchdog_ms / 1000.0)  # the host stalls
        fired = [rig.emulator.servo(ch.servo_id).snapshot().watchdog_fired for ch in rig.backend.channels]
        assert all(fired)  # the servos stopped by themselves
        # The next tick notices the silence, re-arms the watchdog, and goals are accepted again.
        target = default_robot.stance_rad.copy()
        knee = rig.channel("l_knee")
        target[knee.index] += 0.2
        rig.backend.read()
        rig.backend.write(target)
        rig.backend.read()
        assert rig.emulator.servo(knee.servo_id).goal_tick() == knee.units.rad_to_ticks(target[knee.index])
        assert rig.backend.stats().watchdog_rearms == 1
    assert any("bus watchdog" in m and "re-armed" in m for m in rig.messages)


@pytest.mark.parametrize(
    ("path", "fast"), [(DYNAMIXEL_FILE, "auto"), (DYNAMIXEL_FILE, "off"), (FEETECH_FILE, "auto")], ids=str
)
def test_every_random_fault_is_counted_by_the_host(path, fast, default_robot) -> None:
    """Random drops and corruptions (5 % each): every status frame the emulator spoilt is one the
    host counted failed, before retries (a Fast Sync Read frame counts once however many pieces).

    The count is the subject, not the stop: on a loaded host the starved emulator thread's late replies add misses
    to the injected ones, and five in a row of one servo stopped the run (a CI run beside other jobs: servo 16, Sync
    Read without Fast), so the run may miss more in a row here than the shipped files allow."""
    hardware = with_changes(
        path,
        bus={"fast_sync_read": fast},
        monitoring={"rate_hz": 5.0},
        safety={"max_missed_status_in_a_row": 1000},
    )
    with Rig(path, default_robot, hardware=hardware) as rig:
        rig.emulator.reset_counters()
        rig.emulator.faults.set_rates(drop=0.05, corrupt=0.05, seed=3)
        rig.ticks(150)
        rig.emulator.faults.set_rates(0.0, 0.0)
        injected = rig.emulator.counters()
        stats = rig.backend.stats()
    assert injected.dropped_status > 10 and injected.corrupted_status > 10  # the rates did act
    seen = stats.failed_status["missing"] + stats.failed_status["corrupt"]
    # Every spoilt frame counted. The host may count more: a reply the starved emulator thread
    # sent after the status timeout is one failure more (its bytes are discarded as late, or
    # skipped as a stray reply in the next Sync Read); never fewer.
    assert seen >= injected.faulted_frames
    if stats.late_rx_bytes == 0:
        assert seen <= injected.faulted_frames + 2  # none late at the next instruction: at most a stray or two
    assert sum(stats.corrupt_status.values()) >= 1
