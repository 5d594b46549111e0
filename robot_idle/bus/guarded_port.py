"""What both vendor SDKs' ``PortHandler`` lacks for a control loop, as a mixin.

Both SDKs (dynamixel_sdk and scservo_sdk) ship the same PortHandler design. Used as they
are, they: wait ``2 * 16 ms + 2 ms`` for every status packet whatever the adapter's real
latency; spin the CPU while waiting (``timeout=0`` reads in a tight loop, which also starves
other threads); let a vanished USB adapter surface as a raw ``SerialException`` traceback; and
(scservo_sdk) "clear" the port with ``flush()``, which drains output and leaves stale input
in place, so one late status packet poisons the next transaction. This mixin fixes those and
counts the bytes on the wire for the benchmark.

Use: ``class Port(GuardedPortMixin, dynamixel_sdk.PortHandler)`` and call
``configure(status_timeout_ms)`` before ``openPort()``.
"""

from __future__ import annotations

import select
import time

import serial

from robot_idle.errors import BusError

try:
    from termios import error as _TermiosError  # a vanished tty fails tcflush with this, not OSError
except ImportError:  # pragma: no cover - Windows
    _TermiosError = OSError

_PORT_FAILURES = (serial.SerialException, OSError, _TermiosError, TypeError)

# Upper bound on one wait inside a read, so the SDK's own timeout check runs often.
_MAX_WAIT_S = 0.002


class PortLost(BusError):
    """The serial port vanished mid-run (adapter unplugged, power cut): nothing more can be sent."""


class GuardedPortMixin:
    """Mixin over an SDK PortHandler: bounded waits, no busy spin, named port failures."""

    status_timeout_ms: float = 10.0
    tx_bytes: int = 0
    rx_bytes: int = 0

    def configure(self, status_timeout_ms: float) -> None:
        """Wait this long for a status packet beyond its own transmission time."""
        self.status_timeout_ms = float(status_timeout_ms)
        self.tx_bytes = 0
        self.rx_bytes = 0

    # --- overrides of the SDK PortHandler -------------------------------------------
    def setupPort(self, cflag_baud: int) -> bool:
        if self.is_open:
            self.closePort()
        try:
            self.ser = serial.Serial(
                port=self.port_name,
                baudrate=self.baudrate,
                bytesize=serial.EIGHTBITS,
                timeout=0,
                exclusive=True,
            )
        except (serial.SerialException, OSError, ValueError) as exc:
            raise BusError(
                f"{self.port_name}: cannot open the serial port ({_reason(exc)}); check the adapter "
                "is plugged in, the path (ls /dev/serial/by-id/), your permission (the dialout group) "
                "and that no other program holds it"
            ) from None
        self.is_open = True
        self.ser.reset_input_buffer()
        self.tx_time_per_byte = (1000.0 / self.baudrate) * 10.0
        return True

    def closePort(self) -> None:
        if self.ser is not None:
            try:
                self.ser.close()
            except (serial.SerialException, OSError):
                pass  # closing a vanished port: nothing left to release
        self.is_open = False

    def clearPort(self) -> None:
        try:
            self.ser.reset_input_buffer()
        except _PORT_FAILURES as exc:
            raise self._vanished(exc) from None

    def readPort(self, length: int) -> bytes:
        try:
            if self.ser.in_waiting == 0:
                remaining_s = (self.packet_timeout - self.getTimeSinceStart()) / 1000.0
                wait_s = min(max(remaining_s, 0.0), _MAX_WAIT_S)
                if wait_s > 0.0:
                    select.select([self.ser.fileno()], [], [], wait_s)
            data = self.ser.read(length)
        except _PORT_FAILURES as exc:
            raise self._vanished(exc) from None
        self.rx_bytes += len(data)
        return data

    def writePort(self, packet) -> int:
        try:
            written = self.ser.write(bytes(packet))
            self.ser.flush()
        except _PORT_FAILURES as exc:
            raise self._vanished(exc) from None
        self.tx_bytes += written or 0
        return written

    def setPacketTimeout(self, packet_length: int) -> None:
        self.packet_start_time = self.getCurrentTime()
        self.packet_timeout = self.tx_time_per_byte * packet_length + self.status_timeout_ms

    def getCurrentTime(self) -> float:
        # The SDKs use wall time, which jumps with NTP; a timeout wants a monotonic clock.
        return time.monotonic() * 1000.0

    # ------------------------------------------------------------------------------------
    def release(self) -> None:
        """Mark the port free after a transaction was interrupted midway."""
        self.is_using = False

    def _vanished(self, exc: BaseException) -> PortLost:
        return PortLost(
            f"{self.port_name}: the serial port vanished ({_reason(exc)}); check the USB cable and "
            "the adapter's power, then start again"
        )


def _reason(exc: BaseException) -> str:
    text = str(exc).strip() or type(exc).__name__
    return text.splitlines()[0]
