"""The servos' bus watchdog (Dynamixel X, address 98): a host that stops talking stops the servos.

Armed after torque on, disarmed when torque stays on at shutdown (so a later run can write
goals again). Each tick's traffic feeds it. A tick that stalls (a slow stage, a blocking call,
a busy host) would starve it and stop the servos mid-stance, so a feeder thread, asleep in the
kernel between checks, re-sends the last goals byte for byte (nothing moves; every servo hears
the host) whenever the bus has been quiet for ``WATCHDOG_FEED_FRACTION`` of the watchdog time,
for at most ``bus.stall_ride_through_ms`` after the loop's last traffic: a loop that does not
come back by then is treated as dead, and the watchdog stops the servos as it should. A stall
the feeder could not cover (the whole process frozen) may have fired it, and the servos then
refuse new goals without a word: ``keep`` re-arms it first.

The host's clock cannot see every fire: the goals go by Sync Write, which has no reply, so a
fire between a tick's ``keep`` and its write (a stall there, the bus held by another
transaction), or a servo that missed the host's packets for a while (a cable dropping out),
leaves servos that refuse every goal while the host believes they hold them. So ``check`` reads
the servos' own watchdog registers, one group read once a watchdog time, and re-arms a fired
one and sends the goals again; a servo found fired at ``MAX_FIRES_IN_A_ROW`` checks running is
not hearing the host, and the robot stops with a one-line error naming it.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable, Sequence

from robot_idle.bus.channels import ServoChannel
from robot_idle.bus.link import SyncReadResult
from robot_idle.bus.stats import BusCounters, Warnings
from robot_idle.bus.transactions import Transactions
from robot_idle.errors import BusError
from robot_idle.runtime.clock import Clock
from robot_idle.servos.catalogue import Register

# A watchdog step on the Dynamixel X series.
WATCHDOG_STEP_MS = 20
# What the watchdog register reads once it fired (-1 in its one unsigned byte); goal writes are then refused.
WATCHDOG_FIRED = 0xFF
# The watchdog is re-armed when the host was quiet for this fraction of it (it may have fired).
WATCHDOG_REARM_FRACTION = 0.7
# The feeder sends when the bus was quiet for this fraction of it: a late wake-up of up to
# 0.7 of the watchdog time still lands before it fires.
WATCHDOG_FEED_FRACTION = 0.3
# The servos' watchdog registers are read once in this fraction of the watchdog time (one group read of a
# byte each): a fire the host's clock did not see is found and re-armed within one watchdog time.
WATCHDOG_CHECK_FRACTION = 1.0
# A servo found fired at this many checks in a row (re-armed after each) is not hearing the host.
MAX_FIRES_IN_A_ROW = 3


class BusWatchdog:
    """Arms, keeps, feeds and disarms the watchdog of every servo on the bus, where they have one.

    ``resend`` sends the last goals again (False before there were any); ``read_group(address,
    length)`` reads that block of every servo in one group read (the tick's read mode). ``keep``
    is the loop's side (before each tick's traffic), ``check`` too (after a tick's goals),
    ``keep_one`` before a transaction with one servo, ``feed`` the feeder thread's; all under the
    bus lock.
    """

    def __init__(
        self,
        channels: Sequence[ServoChannel],
        watchdog_ms: int,
        ride_through_ms: int,
        transactions: Transactions,
        counters: BusCounters,
        warnings: Warnings,
        clock: Clock,
        resend: Callable[[], bool],
        read_group: Callable[[int, int], SyncReadResult],
    ) -> None:
        self.channels = tuple(channels)
        self.watchdog_ms = watchdog_ms
        self.ride_through_ms = ride_through_ms
        self._tx = transactions
        self._counters = counters
        self._warnings = warnings
        self._clock = clock
        self._resend = resend
        self._read_group = read_group
        self._ids = [ch.servo_id for ch in self.channels]
        self._armed = False
        self._last_heard_s: float | None = None  # the last packet every servo heard (a tick's or a feed)
        self._last_tick_s: float | None = None  # the loop's last traffic
        self._feeds_seen = 0  # feeds already reported by ``keep``
        self._feeder_rearms = 0  # re-arms by the feeder not yet reported by ``keep``
        self._feeder: WatchdogFeeder | None = None
        self._checked_s: float | None = None  # the last read of the servos' watchdog registers
        self._fires_in_a_row = 0  # checks in a row that found a servo fired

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
        with self._tx.lock:
            # Writing 0 first clears a watchdog error left by an earlier run.
            for value in (0, steps):
                self._write_all(value)
            self._armed = True
            self._last_heard_s = self._clock.now()
        if self.ride_through_ms > 0 and self._feeder is None:
            self._feeder = WatchdogFeeder(self, self._clock)
        return True

    def disarm(self) -> None:
        self.stop_feeding()
        if not self.available:
            return
        with self._tx.lock:
            self._write_all(0)
            self._armed = False

    def torque_went_off(self) -> None:
        """With torque off a fired watchdog holds nothing back: no re-arming until armed again."""
        with self._tx.lock:
            self._armed = False

    def stop_feeding(self) -> None:
        """End the feeder thread (before the port closes); an error it died of is raised here."""
        feeder, self._feeder = self._feeder, None
        if feeder is not None:
            feeder.stop()
            feeder.raise_if_failed()

    def keep(self, now_s: float) -> None:
        """Called before each tick's traffic: re-arm after a quiet spell long enough to have fired it."""
        if self._feeder is not None:
            self._feeder.raise_if_failed()
        with self._tx.lock:
            last, self._last_heard_s = self._last_heard_s, now_s
            self._last_tick_s = now_s
            fed = self._counters.watchdog_feeds - self._feeds_seen
            self._feeds_seen = self._counters.watchdog_feeds
            rearmed_by_feeder, self._feeder_rearms = self._feeder_rearms, 0
        if rearmed_by_feeder:
            self._warnings.warn(
                f"{self._tx.link.port_name}: the process froze for longer than {WATCHDOG_REARM_FRACTION:.0%} of the "
                f"{self.watchdog_ms} ms bus watchdog (the feeder too); re-armed it, the servos may have paused"
            )
        if fed:
            self._warnings.warn(
                f"{self._tx.link.port_name}: the loop stalled for longer than {WATCHDOG_FEED_FRACTION:.0%} of the "
                f"{self.watchdog_ms} ms bus watchdog; the watchdog was kept fed with the last goals (the servos held them)"
            )
        if not self._armed or last is None:
            return
        quiet_ms = 1000.0 * (now_s - last)
        if quiet_ms > WATCHDOG_REARM_FRACTION * self.watchdog_ms:
            self._rearm(stopped=quiet_ms > self.watchdog_ms)
            self._warnings.warn(
                f"{self._tx.link.port_name}: the host went quiet for longer than {WATCHDOG_REARM_FRACTION:.0%} of the "
                f"{self.watchdog_ms} ms bus watchdog (a slow tick?); re-armed it, the servos may have paused"
            )

    def keep_one(self, now_s: float) -> None:
        """Called before a transaction only one servo hears (a register read or write outside the ticks:
        identify's output limits, start-up and shutdown settings): the others hear nothing of it.

        ``keep`` takes the host's traffic as every servo's, which a tick's is; a run of these is not:
        identify's output limits take three transactions a servo, one servo after another (65 ms for
        twenty on the busy two-core test host), and the last servo hears nothing for all of it. Past the
        100 ms watchdog its watchdog fired and it refused its write (re-armed and written again: twice).
        So the quiet here is the servos' (since the last packet they all heard): past
        ``WATCHDOG_FEED_FRACTION`` of the watchdog they are sent the last goals (the feeder's feed, sent
        in line: the loop is busy, not stalled, and the feeder's thread would have to win the bus lock
        between back-to-back transactions); past ``WATCHDOG_REARM_FRACTION`` (a stall) the watchdog is
        re-armed first, as ``keep`` does."""
        if self._feeder is not None:
            self._feeder.raise_if_failed()
        with self._tx.lock:
            self._last_tick_s = now_s  # the loop is alive: the feeder's ride-through counts from here
            heard = self._last_heard_s
            if not self._armed or heard is None:
                return
            quiet_ms = 1000.0 * (now_s - heard)
            if quiet_ms < WATCHDOG_FEED_FRACTION * self.watchdog_ms:
                return
            stalled = quiet_ms > WATCHDOG_REARM_FRACTION * self.watchdog_ms
            if stalled:
                self._rearm(stopped=quiet_ms > self.watchdog_ms)  # arm() resets the quiet
            if self._resend():
                self._last_heard_s = now_s
        if stalled:
            self._warnings.warn(
                f"{self._tx.link.port_name}: the servos heard nothing for longer than {WATCHDOG_REARM_FRACTION:.0%} "
                f"of the {self.watchdog_ms} ms bus watchdog before a register transaction (a stall?); re-armed it, "
                "the servos may have paused"
            )

    def feed(self) -> bool:
        """The feeder's side: the last goals again if the bus has been quiet long enough and the
        loop's last traffic is within the ride-through; True when it sent them.

        The time is taken under the bus lock: a feeder that waited for the lock (or for the CPU)
        judges the quiet as it is when it can send. A quiet long enough that the watchdog may have
        fired (the whole process froze, the feeder with it) re-arms it before the goals, or the
        servos would refuse them without a word while the feed hid the gap from ``keep``.
        """
        with self._tx.lock:
            now_s = self._clock.now()
            heard, tick = self._last_heard_s, self._last_tick_s
            if not self._armed or heard is None or tick is None:
                return False
            quiet_ms = 1000.0 * (now_s - heard)
            if quiet_ms < WATCHDOG_FEED_FRACTION * self.watchdog_ms:
                return False
            if 1000.0 * (now_s - tick) > self.ride_through_ms:
                return False  # the loop is not coming back: let the watchdog stop the servos
            if quiet_ms > WATCHDOG_REARM_FRACTION * self.watchdog_ms:
                self._rearm(stopped=quiet_ms > self.watchdog_ms)
                self._feeder_rearms += 1
            if not self._resend():
                return False
            self._last_heard_s = now_s
            self._counters.watchdog_feeds += 1
            return True

    def check(self, now_s: float) -> None:
        """After a tick's goals, once a watchdog time: read every servo's watchdog register; a fired
        one (it refused the goals since, without a word) is re-armed and the goals sent again, with a
        warning naming it. BusError naming the servo when it is found fired ``MAX_FIRES_IN_A_ROW``
        checks running: re-arming does not hold, the servo does not hear the host."""
        if not self._armed:
            return
        if (
            self._checked_s is not None
            and 1000.0 * (now_s - self._checked_s) < WATCHDOG_CHECK_FRACTION * self.watchdog_ms
        ):
            return
        self._checked_s = now_s
        link = self._tx.link
        reg = self._register
        with self._tx.lock:
            # A servo whose reply is missing or corrupt is looked at next time (the failure is counted).
            result = self._tx.guard(lambda: self._read_group(reg.address, reg.size_bytes))
            fired = [
                ch
                for ch in self.channels
                if ch.servo_id in result.data and link.decode(reg, result.data[ch.servo_id]) == WATCHDOG_FIRED
            ]
            if not fired:
                self._fires_in_a_row = 0
                return
            self._fires_in_a_row += 1
            who = ", ".join(ch.label() for ch in fired)
            if self._fires_in_a_row >= MAX_FIRES_IN_A_ROW:
                raise BusError(
                    f"{link.port_name}: {who}: bus watchdog found fired at {self._fires_in_a_row} checks in a row, "
                    "re-armed after each; the servo does not hear the host: check its cable"
                )
            self._rearm(stopped=True)
            self._resend()
            self._last_heard_s = self._clock.now()
        self._warnings.warn(
            f"{link.port_name}: {who}: bus watchdog had fired (the goals sent since were refused: a Sync Write "
            "has no reply); re-armed it and sent the goals again"
        )

    def rearm_if_fired(self, servo_id: int) -> bool:
        """After a write the servo refused: if its watchdog had fired (a stall between the last keep and
        the write), re-arm it and say True, so the write can be sent again; False leaves the refusal."""
        if not self._armed:
            return False
        with self._tx.lock:
            if self._tx.read_value(servo_id, self._register) != WATCHDOG_FIRED:
                return False
            self._rearm(stopped=True)
        self._warnings.warn(
            f"{self._tx.link.port_name}: the host stalled past the {self.watchdog_ms} ms bus watchdog between two "
            "writes (servo refused the second); re-armed it and wrote again"
        )
        return True

    def _rearm(self, stopped: bool) -> None:
        """Arm again after a quiet spell that may have fired it; ``stopped``: it did (past the whole
        watchdog time, or the register read fired), which counts a lapse."""
        with self._tx.lock:
            if stopped:
                self._counters.watchdog_lapses += 1
            self.arm()
            self._counters.watchdog_rearms += 1

    @property
    def _register(self) -> Register:
        return self.channels[0].model.register("bus_watchdog")

    def seconds_to_next_feed(self, now_s: float) -> float:
        """How long the feeder may sleep before a feed could be due."""
        feed_after_s = WATCHDOG_FEED_FRACTION * self.watchdog_ms / 1000.0
        with self._tx.lock:
            heard = self._last_heard_s
        if heard is None:
            return feed_after_s
        return max(0.001, feed_after_s - (now_s - heard))

    def _write_all(self, value: int) -> None:
        link = self._tx.link
        reg = self._register
        data = link.encode(reg, value)
        self._tx.guard(lambda: link.sync_write(reg.address, reg.size_bytes, dict.fromkeys(self._ids, data)))


class WatchdogFeeder:
    """The thread that calls ``BusWatchdog.feed``: it sleeps in the kernel until a feed could be due."""

    def __init__(self, watchdog: BusWatchdog, clock: Clock) -> None:
        self._watchdog = watchdog
        self._clock = clock
        self._stop = threading.Event()
        self._error: BusError | None = None
        self._thread = threading.Thread(target=self._run, name="bus-watchdog-feeder", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        try:
            while not self._stop.wait(self._watchdog.seconds_to_next_feed(self._clock.now())):
                self._watchdog.feed()
        except BusError as exc:  # the port vanished, or a write failed: the loop's next tick says so
            self._error = exc

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)

    def raise_if_failed(self) -> None:
        if self._error is not None:
            error, self._error = self._error, None
            raise error
