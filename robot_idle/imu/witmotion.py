"""WitMotion serial AHRS (WT901, HWT901B, JY901, WT61 class) on a UART or USB-TTL adapter.

These boards stream 11-byte frames: ``0x55, type, 8 data bytes, checksum`` where the
checksum is the low byte of the sum of the first ten. The data are four little-endian int16:
  0x51 acceleration  a = raw / 32768 * 16 g          (+ temperature)
  0x52 angular rate  w = raw / 32768 * 2000 deg/s    (+ voltage or temperature)
  0x53 angle         roll, pitch, yaw = raw / 32768 * 180 deg  (Z-Y-X Euler, + version)
  0x59 quaternion    q0..q3 = raw / 32768  (q0 the scalar part)
The board's world frame is z-up, so a still, level board reads +1 g on z, which is the
specific force ``ImuReading`` wants. The quaternion frame is used when the board sends it,
else the angle frame. ``mount_rpy_rad`` is the board's orientation in the robot's IMU frame.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass

import numpy as np
import serial

from robot_idle.errors import BackendError
from robot_idle.imu.sources import ImuSource
from robot_idle.runtime.measured import ImuReading

FRAME_LENGTH = 11
HEADER = 0x55
TYPE_ACC = 0x51
TYPE_GYRO = 0x52
TYPE_ANGLE = 0x53
TYPE_QUAT = 0x59
GRAVITY_M_S2 = 9.80665
ACC_FULL_SCALE_G = 16.0
GYRO_FULL_SCALE_DEG_S = 2000.0
ANGLE_FULL_SCALE_DEG = 180.0


def checksum(frame_head: bytes) -> int:
    """Low byte of the sum of the ten bytes before the checksum."""
    return sum(frame_head) & 0xFF


def encode_frame(kind: int, values: tuple[int, int, int, int]) -> bytes:
    """One frame from four raw int16 values (used by the emulator and the tests)."""
    head = bytes([HEADER, kind]) + struct.pack("<4h", *values)
    return head + bytes([checksum(head)])


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of (w, x, y, z) quaternions."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ]
    )


def quat_from_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """(w, x, y, z) of R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ]
    )


def rotation_matrix(quat_wxyz: np.ndarray) -> np.ndarray:
    w, x, y, z = quat_wxyz
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


@dataclass(frozen=True)
class WitMotionSample:
    """One decoded set of frames, in the board's frame."""

    acc_m_s2: np.ndarray
    gyro_rad_s: np.ndarray
    quat_wxyz: np.ndarray


class WitMotionParser:
    """Turns a byte stream into samples; resynchronises on garbage and bad checksums.

    A read brings several frames of each kind (the board streams faster than the loop reads);
    only the newest complete sample is returned, so acceleration, angular rate and angle
    frames are kept as their raw bytes and converted once, for that sample. The orientation
    frame is converted as it comes: whether it closes a sample depends on its value.
    """

    def __init__(self) -> None:
        self._buffer = bytearray()
        self._acc_raw: bytes | None = None
        self._gyro_raw: bytes | None = None
        self._quat: np.ndarray | None = None
        self._angle_raw: bytes | None = None
        self.bad_frames = 0
        self.frames = 0

    def feed(self, data: bytes) -> WitMotionSample | None:
        """Consume bytes; return the newest complete sample they finished, if any."""
        self._buffer.extend(data)
        newest: tuple[bytes, bytes, np.ndarray | bytes] | None = None
        buf = self._buffer
        while len(buf) >= FRAME_LENGTH:
            if buf[0] != HEADER:
                start = buf.find(HEADER)
                del buf[: start if start > 0 else len(buf)]
                continue
            frame = bytes(buf[:FRAME_LENGTH])
            if checksum(frame[:10]) != frame[10]:
                self.bad_frames += 1
                del buf[0]
                continue
            del buf[:FRAME_LENGTH]
            self.frames += 1
            if self._decode(frame):
                closed = self._closed()
                if closed is not None:
                    newest = closed
        return None if newest is None else _sample_of(*newest)

    def _decode(self, frame: bytes) -> bool:
        """Store one frame; True when it closes a sample (its orientation frame)."""
        kind = frame[1]
        if kind == TYPE_ACC:
            self._acc_raw = frame[2:10]
        elif kind == TYPE_GYRO:
            self._gyro_raw = frame[2:10]
        elif kind == TYPE_QUAT:
            q = _values(frame[2:10]) / 32768.0
            norm = float(np.linalg.norm(q))
            if norm < 0.5:  # an all-zero frame before the filter has converged
                return False
            self._quat = q / norm
            return self._acc_raw is not None and self._gyro_raw is not None
        elif kind == TYPE_ANGLE:
            self._angle_raw = frame[2:10]
            # Boards that send quaternions close a sample on those; others on the angle frame.
            return self._quat is None and self._acc_raw is not None and self._gyro_raw is not None
        return False

    def _closed(self) -> tuple[bytes, bytes, np.ndarray | bytes] | None:
        """The frames of the sample that just closed; None until acceleration, angular velocity and
        an orientation all came."""
        orientation = self._quat if self._quat is not None else self._angle_raw
        if self._acc_raw is None or self._gyro_raw is None or orientation is None:
            return None
        return self._acc_raw, self._gyro_raw, orientation


def _values(data: bytes) -> np.ndarray:
    return np.array(struct.unpack("<4h", data), dtype=float)


def _sample_of(acc_raw: bytes, gyro_raw: bytes, orientation: np.ndarray | bytes) -> WitMotionSample:
    """A sample from its frames' data (the orientation a quaternion already, or an angle frame's bytes)."""
    if isinstance(orientation, bytes):
        roll, pitch, yaw = np.radians(_values(orientation)[:3] / 32768.0 * ANGLE_FULL_SCALE_DEG)
        quat = quat_from_rpy(roll, pitch, yaw)
    else:
        quat = orientation.copy()
    return WitMotionSample(
        acc_m_s2=_values(acc_raw)[:3] / 32768.0 * ACC_FULL_SCALE_G * GRAVITY_M_S2,
        gyro_rad_s=np.radians(_values(gyro_raw)[:3] / 32768.0 * GYRO_FULL_SCALE_DEG_S),
        quat_wxyz=quat,
    )


class WitMotionImu(ImuSource):
    """A WitMotion board on its own serial port, read without blocking each tick."""

    def __init__(self, port: str, baud_bps: int, mount_rpy_rad: tuple[float, float, float], max_age_s: float) -> None:
        self.port = port
        self.baud_bps = baud_bps
        self.max_age_s = max_age_s
        self._board_in_imu = quat_from_rpy(*mount_rpy_rad)
        self._board_in_imu_conj = self._board_in_imu * np.array([1.0, -1.0, -1.0, -1.0])
        self._rot_imu_board = rotation_matrix(self._board_in_imu)
        self._parser = WitMotionParser()
        self._serial: serial.Serial | None = None
        self._latest: ImuReading | None = None
        self._latest_t_s: float | None = None
        self._opened_t_s: float | None = None

    def describe(self) -> str:
        return f"IMU: WitMotion serial AHRS on {self.port} at {self.baud_bps} bps (push sensing on)"

    def open(self) -> None:
        try:
            self._serial = serial.Serial(self.port, self.baud_bps, timeout=0, exclusive=True)
        except (serial.SerialException, OSError, ValueError) as exc:
            raise BackendError(
                f"{self.port}: cannot open the IMU port ({str(exc).splitlines()[0]}); check the wiring and "
                "the imu.port in the hardware file, or run with --imu none"
            ) from None
        self._serial.reset_input_buffer()

    def latest(self, now_s: float) -> ImuReading | None:
        if self._serial is None:
            raise BackendError(f"{self.port}: the IMU was not opened")
        if self._opened_t_s is None:
            self._opened_t_s = now_s
        try:
            waiting = self._serial.in_waiting
            data = self._serial.read(waiting) if waiting else b""
        except (serial.SerialException, OSError, TypeError) as exc:
            raise BackendError(f"{self.port}: the IMU port vanished ({str(exc).splitlines()[0]})") from None
        sample = self._parser.feed(data)
        if sample is not None:
            self._latest = self._to_imu_frame(sample)
            self._latest_t_s = now_s
        last = self._latest_t_s if self._latest_t_s is not None else self._opened_t_s
        if now_s - last > self.max_age_s:
            heard = "no complete sample yet" if self._latest_t_s is None else f"last sample {now_s - last:.3f} s ago"
            raise BackendError(
                f"{self.port}: the IMU went silent ({heard}, allowed {self.max_age_s:.3f} s; "
                f"{self._parser.bad_frames} bad frames); check its wiring, baud rate and output content "
                "(acceleration, angular velocity and quaternion or angle)"
            )
        return self._latest

    def _to_imu_frame(self, sample: WitMotionSample) -> ImuReading:
        quat = quat_multiply(sample.quat_wxyz, self._board_in_imu_conj)
        return ImuReading(
            quat_wxyz=quat / np.linalg.norm(quat),
            gyro_rad_s=self._rot_imu_board @ sample.gyro_rad_s,
            acc_m_s2=self._rot_imu_board @ sample.acc_m_s2,
        )

    def close(self) -> None:
        if self._serial is not None:
            try:
                self._serial.close()
            except (serial.SerialException, OSError):
                pass  # already gone
            self._serial = None
