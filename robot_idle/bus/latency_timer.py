"""The USB serial adapter's latency timer (Linux), and how to fix it.

FTDI adapters (and the U2D2, which is one) hold received bytes for up to the latency timer,
16 ms by default, before handing them to the host: every status packet then costs up to
16 ms, and a 100 Hz loop that reads the bus each tick cannot keep up. 1 ms is what a fast
loop needs. Linux exposes it at /sys/bus/usb-serial/devices/<tty>/latency_timer.
"""

from __future__ import annotations

import importlib
import os
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

SYSFS_USB_SERIAL = Path("/sys/bus/usb-serial/devices")
WANTED_MS = 1
UDEV_RULE_NAME = "99-robot-idle-serial.rules"


@dataclass(frozen=True)
class LatencyCheck:
    """What we learnt about one port's latency timer.

    latency_ms is None when the port has no such setting (not a USB serial adapter, a
    pseudo-terminal, or not Linux).
    """

    port: str
    tty: str
    latency_ms: int | None
    sysfs_path: Path | None

    @property
    def ok(self) -> bool:
        return self.latency_ms is None or self.latency_ms <= WANTED_MS

    def message(self) -> str:
        """One or a few lines for the user."""
        if self.latency_ms is None:
            return f"{self.port}: no USB latency timer to check (not a USB serial adapter)"
        if self.ok:
            return f"{self.port}: USB latency timer {self.latency_ms} ms (good)"
        rule = rule_path()
        return (
            f"{self.port}: USB latency timer is {self.latency_ms} ms; a fast loop needs {WANTED_MS} ms. "
            f"Fix now: echo {WANTED_MS} | sudo tee {self.sysfs_path}  "
            f"Fix for good: sudo cp {rule} /etc/udev/rules.d/ && sudo udevadm control --reload-rules "
            "&& sudo udevadm trigger, then replug the adapter"
        )


def status_margin_ms(latency_ms: float) -> float:
    """The silence to allow for a status packet behind an adapter with this latency timer: the
    vendor SDKs' own allowance (dynamixel_sdk and scservo_sdk: 2 x latency timer + 2 ms).
    At the 1 ms a fast loop needs, 4 ms: the shipped files' ``bus.status_timeout_ms``."""
    return 2.0 * latency_ms + 2.0


def rule_path() -> Path:
    """The shipped udev rule (hardware/ in a checkout, robot_idle/hardware when installed)."""
    try:
        # Package data of the installed layout only (no such package in a checkout), hence by name.
        shipped: ModuleType | None = importlib.import_module("robot_idle.hardware")
    except ImportError:
        shipped = None
    if shipped is not None and shipped.__file__:
        return Path(shipped.__file__).resolve().parent / UDEV_RULE_NAME
    return Path(__file__).resolve().parents[2] / "hardware" / UDEV_RULE_NAME


def check_latency_timer(port: str, sysfs_root: Path = SYSFS_USB_SERIAL) -> LatencyCheck:
    """Read the latency timer of the adapter behind ``port`` (symlinks such as by-id resolved)."""
    tty = os.path.basename(os.path.realpath(port))
    path = sysfs_root / tty / "latency_timer"
    try:
        value = int(path.read_text().strip())
    except (OSError, ValueError):
        return LatencyCheck(port=port, tty=tty, latency_ms=None, sysfs_path=None)
    return LatencyCheck(port=port, tty=tty, latency_ms=value, sysfs_path=path)
