"""A WitMotion serial AHRS on a pseudo-terminal, for tests and rehearsals.

It streams the board's real frames (acceleration, angular rate, quaternion, and optionally
the angle frame) at a fixed rate from a ``sample()`` callable, like the board does whether
anyone listens or not: when the reader falls behind, bytes are dropped as a full UART buffer
would. Faults: ``silent`` stops the stream, ``corrupt_every`` spoils one frame in N.
"""

from __future__ import annotations

import errno
import os
import threading
import time
import tty
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from robot_idle.imu.witmotion import (
    ACC_FULL_SCALE_G,
    ANGLE_FULL_SCALE_DEG,
    GRAVITY_M_S2,
    GYRO_FULL_SCALE_DEG_S,
    TYPE_ACC,
    TYPE_ANGLE,
    TYPE_GYRO,
    TYPE_QUAT,
    encode_frame,
)


@dataclass(frozen=True)
class BoardState:
    """What the emulated board senses, in its own frame (z up when level)."""

    quat_wxyz: np.ndarray
    gyro_rad_s: np.ndarray
    acc_m_s2: np.ndarray


def level_and_still() -> BoardState:
    return BoardState(np.array([1.0, 0.0, 0.0, 0.0]), np.zeros(3), np.array([0.0, 0.0, GRAVITY_M_S2]))


def _int16(values: np.ndarray, full_scale: float) -> list[int]:
    return [int(np.clip(round(v / full_scale * 32768.0), -32768, 32767)) for v in values]


def _int16_xyz(values: np.ndarray, full_scale: float) -> tuple[int, int, int]:
    """A 3-vector's raw values (a frame carries three, then a fourth field)."""
    x, y, z = _int16(values, full_scale)
    return x, y, z


def rpy_from_quat(q: np.ndarray) -> tuple[float, float, float]:
    w, x, y, z = q
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return float(roll), float(pitch), float(yaw)


def frames_for(state: BoardState, send_quaternion: bool = True, send_angle: bool = True) -> bytes:
    """The frames one output cycle of the board carries, in the board's order."""
    acc_g = state.acc_m_s2 / GRAVITY_M_S2
    out = encode_frame(TYPE_ACC, (*_int16_xyz(acc_g, ACC_FULL_SCALE_G), 2500))
    gyro_deg = np.degrees(state.gyro_rad_s)
    out += encode_frame(TYPE_GYRO, (*_int16_xyz(gyro_deg, GYRO_FULL_SCALE_DEG_S), 2500))
    if send_angle:
        rpy_deg = np.degrees(np.array(rpy_from_quat(state.quat_wxyz)))
        out += encode_frame(TYPE_ANGLE, (*_int16_xyz(rpy_deg, ANGLE_FULL_SCALE_DEG), 0))
    if send_quaternion:
        w, x, y, z = _int16(state.quat_wxyz, 1.0)
        out += encode_frame(TYPE_QUAT, (w, x, y, z))
    return out


class WitMotionEmulator:
    """Owns a pty; ``device_path`` is what the IMU reader opens."""

    def __init__(
        self,
        sample: Callable[[], BoardState] = level_and_still,
        rate_hz: float = 200.0,
        send_quaternion: bool = True,
        send_angle: bool = True,
    ) -> None:
        self._sample = sample
        self._period_s = 1.0 / rate_hz
        self._send_quaternion = send_quaternion
        self._send_angle = send_angle
        self._master_fd, self._slave_fd = os.openpty()
        tty.setraw(self._slave_fd)
        # Holding the slave open keeps its raw settings and keeps writes to the master
        # from failing with EIO before the reader opens the device.
        self.device_path = os.ttyname(self._slave_fd)
        os.set_blocking(self._master_fd, False)
        self.silent = False
        self.corrupt_every = 0
        self.frames_sent = 0
        self.bytes_dropped = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="witmotion-emulator", daemon=True)

    def start(self) -> WitMotionEmulator:
        self._thread.start()
        return self

    def _run(self) -> None:
        next_t = time.monotonic()
        cycle = 0
        while not self._stop.is_set():
            next_t += self._period_s
            if not self.silent:
                data = bytearray(frames_for(self._sample(), self._send_quaternion, self._send_angle))
                cycle += 1
                if self.corrupt_every and cycle % self.corrupt_every == 0:
                    data[-1] ^= 0xFF
                self._send(bytes(data))
            self._stop.wait(max(0.0, next_t - time.monotonic()))

    def _send(self, data: bytes) -> None:
        try:
            written = os.write(self._master_fd, data)
        except BlockingIOError:
            written = 0
        except OSError as exc:
            if exc.errno in (errno.EIO, errno.EBADF):
                return  # reader side closed
            raise
        self.frames_sent += written // 11
        self.bytes_dropped += len(data) - written

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=1.0)
        for fd in (self._master_fd, self._slave_fd):
            try:
                os.close(fd)
            except OSError:
                pass

    def __enter__(self) -> WitMotionEmulator:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()
