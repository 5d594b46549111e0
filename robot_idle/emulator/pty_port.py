"""A real pseudo-terminal pair: the host opens ``port`` (the slave) like a USB serial adapter.

The emulator keeps its own handle on the slave so the master stays readable while the host
closes and reopens the port, and reads the host's baud setting from it (Linux TCGETS2), so
a servo only hears a host that talks at its baud rate, as on a real bus.
"""

from __future__ import annotations

import fcntl
import os
import struct
import termios
import tty

from robot_idle.errors import BusError

# struct termios2 { tcflag_t c_iflag, c_oflag, c_cflag, c_lflag; cc_t c_line; cc_t c_cc[19];
#                   speed_t c_ispeed, c_ospeed; } -> 44 bytes, speeds at offset 36.
_TCGETS2 = getattr(termios, "TCGETS2", 0x802C542A)
_TERMIOS2_SIZE = 44
_SPEED_OFFSET = 36


class PseudoTerminal:
    """Master side for the emulator, slave path for the host."""

    def __init__(self) -> None:
        try:
            self.master_fd, self._slave_fd = os.openpty()
        except OSError as error:
            raise BusError(f"emulator: cannot open a pseudo-terminal: {error}") from error
        # Raw on both ends: no echo, no line editing, no CR/LF translation, 8 bits clean.
        tty.setraw(self._slave_fd, termios.TCSANOW)
        tty.setraw(self.master_fd, termios.TCSANOW)
        flags = fcntl.fcntl(self.master_fd, fcntl.F_GETFL)
        fcntl.fcntl(self.master_fd, fcntl.F_SETFL, flags | os.O_NONBLOCK)
        self.path = os.ttyname(self._slave_fd)
        self._closed = False

    @property
    def closed(self) -> bool:
        return self._closed

    def host_baud_bps(self) -> int | None:
        """Baud rate the host set on its end; None where the platform does not say."""
        if self._closed:
            return None
        buffer = bytearray(_TERMIOS2_SIZE)
        try:
            fcntl.ioctl(self._slave_fd, _TCGETS2, buffer)
        except OSError:
            return None
        _, output_speed = struct.unpack_from("II", buffer, _SPEED_OFFSET)
        return int(output_speed) or None

    def close(self) -> None:
        """Close both ends we hold: the host's next read or write on the port fails."""
        if self._closed:
            return
        self._closed = True
        for fd in (self.master_fd, self._slave_fd):
            try:
                os.close(fd)
            except OSError:
                pass  # already gone; closing is all we wanted
