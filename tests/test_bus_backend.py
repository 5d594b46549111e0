"""The servo-bus backend over a real pty: start-up checks, units, read modes, limits on the wire."""

from __future__ import annotations

import numpy as np
import pytest
from bus_support import (
    DYNAMIXEL_FILE,
    FEETECH_FILE,
    backend_on,
    connected_backend,
    emulator_for,
    load_for_tests,
    with_changes,
)

from robot_idle.errors import BusError

FILES = [DYNAMIXEL_FILE, FEETECH_FILE]


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_reads_the_pose_the_servos_are_in(path, default_robot) -> None:
    hw = load_for_tests(path)
    pose = np.clip(default_robot.stance_rad + 0.1, default_robot.lower_rad, default_robot.upper_rad)
    with emulator_for(hw, path, default_robot, q_rad=pose) as emulator:
        with connected_backend(emulator, hw, path, default_robot) as backend:
            measured = backend.read()
            assert np.allclose(measured.q_rad, pose, atol=0.002)
            assert measured.imu is None
            expected_mode = "fast" if hw.bus.vendor == "dynamixel" else "sync"
            assert backend.read_mode.value == expected_mode


def test_missing_and_wrong_model_servos_are_named_with_their_joint(default_robot) -> None:
    hw = load_for_tests(DYNAMIXEL_FILE)
    knee_id = hw.joints["l_knee"].id
    head_id = hw.joints["head_pan"].id
    with emulator_for(
        hw, DYNAMIXEL_FILE, default_robot, skip_ids=[knee_id], models={head_id: "XM430-W350"}
    ) as emulator:
        backend = backend_on(emulator, hw, DYNAMIXEL_FILE, default_robot)
        with pytest.raises(BusError) as info:
            backend.connect()
        backend.close()
    message = str(info.value)
    assert f"id {knee_id} (l_knee)" in message
    assert f"id {head_id} (head_pan) is XM430-W350, the file says XL430-W250" in message
    assert emulator.port in message and "\n" not in message


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_targets_outside_limits_never_reach_the_bus(path, default_robot) -> None:
    """Whatever write() is given, the goals the servos receive stay inside the joint limits."""
    hw = load_for_tests(path)
    rng = np.random.default_rng(7)
    with emulator_for(hw, path, default_robot) as emulator:
        with connected_backend(emulator, hw, path, default_robot) as backend:
            targets = [np.full(default_robot.n_joints, 10.0), np.full(default_robot.n_joints, -10.0)]
            targets += [rng.uniform(-4, 4, default_robot.n_joints) for _ in range(30)]
            for q in targets:
                sent = backend.write(q)
                assert np.all(sent >= default_robot.lower_rad - 1e-9) and np.all(sent <= default_robot.upper_rad + 1e-9)
                assert np.allclose(sent, np.clip(q, default_robot.lower_rad, default_robot.upper_rad), atol=0.002)
        goal_writes = 0
        for ch in backend.channels:
            low, high = ch.units.tick_range_of_limits()
            for _, ticks in emulator.logged_values(ch.servo_id, "goal_position"):
                goal_writes += 1
                assert np.floor(low) <= ticks <= np.ceil(high), (ch.joint, ticks, low, high)
        assert goal_writes == len(targets) * len(backend.channels)


def test_one_sync_write_per_tick(default_robot) -> None:
    hw = load_for_tests(DYNAMIXEL_FILE)
    with emulator_for(hw, DYNAMIXEL_FILE, default_robot) as emulator:
        with connected_backend(emulator, hw, DYNAMIXEL_FILE, default_robot) as backend:
            emulator.reset_counters()
            backend.write(default_robot.stance_rad)
            assert backend.link.ping(1) is not None  # a round trip: the emulator has seen the write
            counts = emulator.counters()
    n = default_robot.n_joints
    ping_bytes = 10
    assert counts.instruction_packets == 2
    assert counts.host_to_servo_bytes == 14 + n * (4 + 1) + ping_bytes  # Sync Write of 4-byte goals


def test_watchdog_armed_on_dynamixel_x(default_robot) -> None:
    hw = load_for_tests(DYNAMIXEL_FILE)
    with emulator_for(hw, DYNAMIXEL_FILE, default_robot) as emulator:
        with connected_backend(emulator, hw, DYNAMIXEL_FILE, default_robot) as backend:
            assert backend.arm_watchdog()
            backend.read()  # a round trip: the emulator has applied the writes before it
            for ch in backend.channels:
                assert emulator.servo(ch.servo_id).value("bus_watchdog") == hw.bus.watchdog_ms // 20


def test_no_watchdog_on_feetech(default_robot) -> None:
    hw = with_changes(FEETECH_FILE, bus={"watchdog_ms": 100})
    with emulator_for(hw, FEETECH_FILE, default_robot) as emulator:
        with connected_backend(emulator, hw, FEETECH_FILE, default_robot) as backend:
            assert not backend.has_watchdog
            assert not backend.arm_watchdog()


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_torque_on_off_and_torque_disabled_block(path, default_robot) -> None:
    hw = load_for_tests(path)
    with emulator_for(hw, path, default_robot) as emulator:
        with connected_backend(emulator, hw, path, default_robot) as backend:
            servos = [emulator.servo(ch.servo_id) for ch in backend.channels]
            backend.torque_on()
            assert all(s.torque_enabled() for s in servos)
            with backend.torque_disabled():
                assert not any(s.torque_enabled() for s in servos)
            assert all(s.torque_enabled() for s in servos)
        assert not any(s.torque_enabled() for s in servos)  # the file says torque_off: true


def test_velocity_read_with_the_position(default_robot) -> None:
    hw = load_for_tests(DYNAMIXEL_FILE)
    with emulator_for(hw, DYNAMIXEL_FILE, default_robot) as emulator:
        with connected_backend(emulator, hw, DYNAMIXEL_FILE, default_robot) as backend:
            ch = backend.channels[default_robot.joint_index("l_knee")]
            servo = emulator.servo(ch.servo_id)
            servo.drive_externally()
            velocity_rad_s = 1.5
            tick_per_rad = 1.0 / ch.model.rad_per_tick
            servo.set_external_state(
                ch.units.rad_to_ticks_exact(0.5), velocity_rad_s * tick_per_rad * ch.units.direction
            )
            measured = backend.read()
            assert measured.qd_rad_s[ch.index] == pytest.approx(velocity_rad_s, abs=0.03)
            assert measured.q_rad[ch.index] == pytest.approx(0.5, abs=0.002)


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_the_sdk_waits_for_replies_in_the_kernel_not_in_a_poll_loop(path, default_robot) -> None:
    """Issue 13's finding: the SDKs open the port non-blocking and spin in their receive loop,
    reading nothing, until the status packets arrive (a core busy for the wire time). Each ask
    of the SDK's parser now blocks until its bytes are in: none comes back short in 50 ticks
    of reads and writes, and a read takes a handful of calls, not thousands."""
    hw = load_for_tests(path)
    with emulator_for(hw, path, default_robot, q_rad=default_robot.stance_rad) as emulator:
        with connected_backend(emulator, hw, path, default_robot) as backend:
            backend.monitor.pause()
            port = backend.link._port
            asks: list[tuple[int, int]] = []
            read_port = port.readPort

            def counted(length: int) -> bytes:
                data = read_port(length)
                asks.append((length, len(data)))
                return data

            port.readPort = counted
            for _ in range(50):
                backend.read()
                backend.write(default_robot.stance_rad)
            port.readPort = read_port  # the shutdown's reads are not counted
    short = [ask for ask in asks if ask[1] < ask[0]]
    assert not short, f"{len(short)} of {len(asks)} asks came back short (polled)"
    assert len(asks) <= 50 * 2 * len(backend.channels)  # header and rest of each reply at most
