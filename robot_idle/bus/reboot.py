"""A servo that rebooted mid-run: found by its torque-enable register, and the robot stopped naming it.

A power blip (the supply dipping under a current peak, a connector bouncing) restarts a servo:
torque off, every RAM register back to its power-on default (gains, profile, output limit, the
bus watchdog: 0, not armed, so the watchdog check reads nothing wrong), no error bit, its status
packets as good as before. The host would run on with that joint limp, its goals written to a
servo that ignores them.

So while the host holds torque on, every servo's torque-enable register is read at the monitoring
rate (``monitoring.rate_hz`` passes a second: one group read of a byte a servo, as the tick reads;
on a bus without group reads a few servos a tick). A servo that reads torque off stops the robot
with a one-line error naming it. It is not re-armed: the joint went limp mid-stance and sagged,
and its RAM settings are the defaults, so torque on would jerk it from where it fell to its goal
with the power-on gains; a servo that blips once is one that may blip again under load.
"""

from __future__ import annotations

from collections.abc import Sequence

from robot_idle.bus.channels import ServoChannel
from robot_idle.bus.link import SyncReadResult
from robot_idle.bus.stats import BusCounters
from robot_idle.bus.tick_io import ReadMode, TickIO
from robot_idle.bus.transactions import Transactions
from robot_idle.errors import ServoFault
from robot_idle.servos.catalogue import Register

# On a bus without group reads, at most this many servos are checked in one tick (as the monitoring reads).
MAX_CHECKED_PER_TICK = 2


class RebootCheck:
    """Reads every servo's torque-enable register while torque is on; a servo found off stops the robot."""

    def __init__(
        self,
        channels: Sequence[ServoChannel],
        torque: Register,
        rate_hz: float,
        transactions: Transactions,
        counters: BusCounters,
        tick_io: TickIO,
    ) -> None:
        self.channels = tuple(channels)
        self._torque = torque
        self._rate_hz = rate_hz
        self._tx = transactions
        self._counters = counters
        self._tick_io = tick_io
        self._by_id = {ch.servo_id: ch for ch in self.channels}
        self._active = False
        self._due_s: float | None = None
        self._next = 0

    def start(self) -> None:
        """Torque is on (every servo confirmed it): from now on torque off is news."""
        self._active, self._due_s = True, None

    def stop(self) -> None:
        """The host turned torque off (or is about to)."""
        self._active = False

    def step(self, t: float) -> None:
        """Check the servos due at time ``t``; ServoFault naming a servo found with torque off."""
        if not self._active or self._rate_hz <= 0.0:
            return
        group = self._tick_io.read_mode is not ReadMode.EACH
        period = 1.0 / (self._rate_hz * (1 if group else len(self.channels)))
        if self._due_s is None or t - self._due_s > 1.0:
            self._due_s = t  # first tick with torque on, or the loop stalled: do not catch up
        ids: list[int] = []
        while t >= self._due_s and len(ids) < (len(self.channels) if group else MAX_CHECKED_PER_TICK):
            self._due_s += period
            if group:
                ids = [ch.servo_id for ch in self.channels]
                break
            ids.append(self.channels[self._next].servo_id)
            self._next = (self._next + 1) % len(self.channels)
        if ids:
            self._judge(self._read(ids))

    def _read(self, ids: list[int]) -> SyncReadResult:
        reg = self._torque
        if len(ids) == len(self.channels):
            return self._tick_io.group_read(reg.address, reg.size_bytes)
        return self._tick_io.read_each(reg.address, reg.size_bytes, ids)

    def _judge(self, result: SyncReadResult) -> None:
        # A missing reply is the tick's to count (and to stop on, five in a row); a corrupt one is counted here.
        for servo_id in result.corrupt:
            self._counters.count_corrupt(self._by_id[servo_id].joint)
        link = self._tx.link
        off = [
            self._by_id[servo_id]
            for servo_id, data in result.data.items()
            if link.decode(self._torque, data) == 0 and servo_id in self._by_id
        ]
        if not off:
            return
        self._active = False  # the shutdown that follows turns torque off itself
        for ch in off:
            # A servo that cut its torque for a hardware error (overload, overheating) says so in its error byte.
            decoded = link.decode_error_byte(result.errors.get(ch.servo_id, 0))
            if decoded.faults or decoded.alert:
                raise ServoFault(
                    f"{link.port_name}: {ch.label()}: torque found off while the host holds it on, with a hardware "
                    f"error: {', '.join(decoded.faults or ('alert (see its hardware error status)',))}"
                )
        who = ", ".join(ch.label() for ch in off)
        raise ServoFault(
            f"{link.port_name}: {who}: torque found off while the host holds it on, no hardware error reported: "
            "the servo rebooted (a power blip: its registers are back to their power-on defaults, the joint "
            "went limp); stopped rather than turning it on again where it sagged: check its power and cable"
        )
