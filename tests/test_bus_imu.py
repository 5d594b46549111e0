"""The WitMotion IMU path: real frames over a real pty from the emulated board."""

from __future__ import annotations

import time

import numpy as np
import pytest

from robot_idle.emulator.witmotion import BoardState, WitMotionEmulator, frames_for
from robot_idle.errors import BackendError
from robot_idle.imu.sources import NoImu
from robot_idle.imu.witmotion import WitMotionImu, WitMotionParser, encode_frame, quat_from_rpy, rotation_matrix

TILTED = BoardState(quat_from_rpy(0.1, -0.2, 0.3), np.array([0.1, 0.2, -0.3]), np.array([0.5, 0.2, 9.7]))


def _first_reading(imu: WitMotionImu, limit_s: float = 2.0):
    start = time.monotonic()
    while time.monotonic() - start < limit_s:
        reading = imu.latest(time.monotonic() - start)
        if reading is not None:
            return reading
        time.sleep(0.005)
    raise AssertionError("no IMU sample")


def _same_rotation(a: np.ndarray, b: np.ndarray, tol: float) -> bool:
    return abs(abs(float(np.dot(a, b))) - 1.0) < tol


@pytest.mark.parametrize("send_quaternion", [True, False], ids=["quaternion", "angle-only"])
def test_reading_matches_what_the_board_senses(send_quaternion: bool) -> None:
    with WitMotionEmulator(lambda: TILTED, send_quaternion=send_quaternion) as board:
        imu = WitMotionImu(board.device_path, 115200, (0.0, 0.0, 0.0), max_age_s=1.0)
        imu.open()
        try:
            reading = _first_reading(imu)
        finally:
            imu.close()
    assert _same_rotation(reading.quat_wxyz, TILTED.quat_wxyz, 1e-4)
    assert np.allclose(reading.gyro_rad_s, TILTED.gyro_rad_s, atol=2e-3)  # 2000 deg/s over 16 bits
    assert np.allclose(reading.acc_m_s2, TILTED.acc_m_s2, atol=6e-3)  # 16 g over 16 bits


def test_mounting_rotation_is_applied() -> None:
    mount = (0.0, 0.0, np.pi / 2)  # board turned 90 degrees about z in the robot's IMU frame
    with WitMotionEmulator(lambda: TILTED) as board:
        imu = WitMotionImu(board.device_path, 115200, mount, max_age_s=1.0)
        imu.open()
        try:
            reading = _first_reading(imu)
        finally:
            imu.close()
    r_imu_board = rotation_matrix(quat_from_rpy(*mount))
    assert np.allclose(reading.acc_m_s2, r_imu_board @ TILTED.acc_m_s2, atol=6e-3)
    # World from IMU = world from board, times board from IMU.
    expected = rotation_matrix(TILTED.quat_wxyz) @ r_imu_board.T
    assert np.allclose(rotation_matrix(reading.quat_wxyz), expected, atol=1e-3)


def test_corrupt_frames_are_skipped() -> None:
    parser = WitMotionParser()
    good = frames_for(TILTED)
    spoilt = bytearray(good)
    spoilt[15] ^= 0x5A  # inside the gyro frame: its checksum fails
    sample = parser.feed(b"\x00\x13garbage" + bytes(spoilt) + good)
    assert parser.bad_frames >= 1
    assert sample is not None and _same_rotation(sample.quat_wxyz, TILTED.quat_wxyz, 1e-4)


def test_frames_split_across_reads_are_joined() -> None:
    parser = WitMotionParser()
    data = frames_for(TILTED)
    samples = [parser.feed(data[i : i + 7]) for i in range(0, len(data), 7)]
    assert [s for s in samples if s is not None]


def test_silent_imu_stops_with_its_port_named() -> None:
    with WitMotionEmulator(lambda: TILTED) as board:
        imu = WitMotionImu(board.device_path, 115200, (0.0, 0.0, 0.0), max_age_s=0.05)
        imu.open()
        try:
            _first_reading(imu)
            board.silent = True
            t0 = time.monotonic()
            with pytest.raises(BackendError) as info:
                while True:  # frames in flight when it went quiet still count, then nothing comes
                    imu.latest(10.0 + time.monotonic() - t0)
                    time.sleep(0.01)
        finally:
            imu.close()
    assert board.device_path in str(info.value) and "silent" in str(info.value)


def test_encode_frame_checksum() -> None:
    frame = encode_frame(0x51, (1, -2, 3, 4))
    assert len(frame) == 11 and frame[0] == 0x55 and frame[10] == sum(frame[:10]) & 0xFF


def test_no_imu_says_push_sensing_is_off() -> None:
    source = NoImu()
    assert source.latest(0.0) is None
    assert not source.push_sensing and "push sensing" in source.describe()
