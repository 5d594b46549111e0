"""The servos' bus watchdog (Dynamixel X, address 98): a host that stops talking stops the servos.

Armed after torque on, disarmed when torque stays on at shutdown (so a later run can write
goals again). After a long quiet spell (a slow first tick, a stalled host) it may have
fired, and the servos then refuse new goals without a word: ``keep`` re-arms it first.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from robot_idle.bus.channels import ServoChannel
from robot_idle.bus.stats import BusCounters, Warnings
from robot_idle.bus.transactions import Transactions

# A watchdog step on the Dynamixel X series.
WATCHDOG_STEP_MS = 20
# The watchdog is re-armed when the host was quiet for this fraction of it (it may have fired).
WATCHDOG_REARM_FRACTION = 0.7


class BusWatchdog:
    """Arms, keeps and disarms the watchdog of every servo on the bus, where they have one."""

    def __init__(
        self,
        channels: Sequence[ServoChannel],
        watchdog_ms: int,
        transactions: Transactions,
        counters: BusCounters,
        warnings: Warnings,
    ) -> None:
        self.channels = tuple(channels)
        self.watchdog_ms = watchdog_ms
        self._tx = transactions
        self._counters = counters
        self._warnings = warnings
        self._ids = [ch.servo_id for ch in self.channels]
        self._armed = False
        self._last_io_s: float | None = None

    @property
    def available(self) -> bool:
        """Every servo on the bus has a watchdog register."""
        return all(ch.model.has("bus_watchdog") for ch in self.channels)

    @property
    def armed(self) -> bool:
        return self._armed

    def arm(self) -> bool:
        """Arm it (if the servos have one and the file asks): a dead host stops them."""
        ms = self.watchdog_ms
        if ms == 0 or not self.available:
            return False
        steps = max(1, min(127, math.ceil(ms / WATCHDOG_STEP_MS)))
        # Writing 0 first clears a watchdog error left by an earlier run.
        for value in (0, steps):
            self._write_all(value)
        self._armed = True
        return True

    def disarm(self) -> None:
        if not self.available:
            return
        self._write_all(0)
        self._armed = False

    def torque_went_off(self) -> None:
        """With torque off a fired watchdog holds nothing back: no re-arming until armed again."""
        self._armed = False

    def keep(self, now_s: float) -> None:
        """Called before each tick's traffic: re-arm after a quiet spell long enough to have fired it."""
        last, self._last_io_s = self._last_io_s, now_s
        if not self._armed or last is None:
            return
        quiet_ms = 1000.0 * (now_s - last)
        if quiet_ms > WATCHDOG_REARM_FRACTION * self.watchdog_ms:
            self.arm()
            self._counters.watchdog_rearms += 1
            self._warnings.warn(
                f"{self._tx.link.port_name}: the host went quiet for longer than {WATCHDOG_REARM_FRACTION:.0%} of the "
                f"{self.watchdog_ms} ms bus watchdog (a slow tick?); re-armed it, the servos may have paused"
            )

    def _write_all(self, value: int) -> None:
        link = self._tx.link
        reg = self.channels[0].model.register("bus_watchdog")
        data = link.encode(reg, value)
        self._tx.guard(lambda: link.sync_write(reg.address, reg.size_bytes, dict.fromkeys(self._ids, data)))
