"""The servo-bus backend shared by every vendor: the loop sees ``read() -> Measured`` and ``write(q) -> sent``.

``ServoBusBackend`` is handed the vendor's link (``link.ServoLink``, made by a vendor module's
link factory) and composes the jobs written once for every vendor:

- ``tick_io.TickIO``: the per-tick group read of positions (and velocities) and the goal Sync
  Write, radians <-> ticks per joint, clamps that return what was really sent, a missed reply
  skipped for the tick (the last value stands in, counted) and a safe stop after too many
  missing status packets in a row;
- ``watchdog.BusWatchdog``: the servos' bus watchdog where the model has one, fed through
  stalls of the loop by its own thread;
- ``monitor.HealthMonitor``: low-rate temperature, voltage and error-status reads spread over
  the ticks, the error byte of every status packet, derating and safe stops;
- ``reboot.RebootCheck``: every servo's torque-enable register at the monitoring rate while
  torque is on: a servo that rebooted (a power blip) stops the robot, named;
- ``stats.BusCounters`` / ``BusStats``: the counters and the report's snapshot of them.

What stays here is the life of the connection: ping-all at start (``startup.ping_all``), the
choice of read mode, torque on and off (``torque_disabled()``), and closing.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator, Sequence

import numpy as np

from robot_idle.bus.channels import BusRegisters, ServoChannel, build_channels
from robot_idle.bus.hardware_file import HardwareConfig
from robot_idle.bus.joint_space import JointSpace
from robot_idle.bus.link import ServoLink, StatusError
from robot_idle.bus.monitor import HealthMonitor, monitor_registers
from robot_idle.bus.reboot import RebootCheck
from robot_idle.bus.startup import StartupCheck, ping_all
from robot_idle.bus.stats import BusCounters, BusStats, Warnings
from robot_idle.bus.tick_io import ReadMode, TickIO
from robot_idle.bus.transactions import Transactions
from robot_idle.bus.watchdog import BusWatchdog
from robot_idle.errors import BusError, ServoFault
from robot_idle.imu.sources import ImuSource, NoImu
from robot_idle.runtime.backend import Backend
from robot_idle.runtime.clock import Clock, MonotonicClock
from robot_idle.runtime.measured import Measured
from robot_idle.servos.catalogue import Register


class ServoBusBackend(Backend):
    """A robot on one serial servo bus, seen by the loop in radians."""

    def __init__(
        self,
        hardware: HardwareConfig,
        hardware_file: str,
        joint_names: Sequence[str],
        lower_rad: np.ndarray,
        upper_rad: np.ndarray,
        link: ServoLink,
        *,
        imu: ImuSource | None = None,
        clock: Clock | None = None,
        say: Callable[[str], None] = print,
        joint_space: JointSpace | None = None,
    ) -> None:
        """``lower_rad``/``upper_rad``: the joint limits. ``joint_space``: how the servos reach
        the joints (gears, linkages, differentials); without it each joint has its servo 1:1."""
        self.hardware = hardware
        self.hardware_file = hardware_file
        self.link = link
        self.port = link.port_name
        self._joint_names = tuple(joint_names)
        self._clock = clock or MonotonicClock()
        self._imu = imu or NoImu()
        # Channels, ticks and clamps are the servos'; the loop reads and writes joints.
        self.joint_space = joint_space or JointSpace.direct(lower_rad, upper_rad)
        space = self.joint_space
        self.channels = build_channels(
            hardware, hardware_file, joint_names, space.servo_lower_rad, space.servo_upper_rad
        )
        self.registers = BusRegisters.for_channels(self.channels, hardware, hardware_file)

        self.counters = BusCounters.for_joints(ch.joint for ch in self.channels)
        self.warnings = Warnings(say)
        self.transactions = Transactions(link, hardware.bus.retries, self.counters, self.channels)
        self.tick_io = TickIO(
            self.channels,
            self.registers,
            hardware.bus,
            hardware.safety.max_missed_status_in_a_row,
            self.transactions,
            self.counters,
        )
        self.monitor = HealthMonitor(
            self.channels,
            monitor_registers(self.channels, hardware_file),
            hardware,
            self.transactions,
            self.counters,
            self.warnings,
            self.tick_io,
        )
        self.watchdog = BusWatchdog(
            self.channels,
            hardware.bus.watchdog_ms,
            hardware.bus.stall_ride_through_ms,
            self.transactions,
            self.counters,
            self.warnings,
            self._clock,
            self.tick_io.resend_goals,
            self.tick_io.group_read,
        )
        self.reboots = RebootCheck(
            self.channels,
            self.registers.torque,
            hardware.monitoring.rate_hz,
            self.transactions,
            self.counters,
            self.tick_io,
        )
        self._torque_on = False
        self.torque_unconfirmed: tuple[ServoChannel, ...] = ()  # the last torque_off's servos that did not answer
        self._connected = False

    # --- Backend interface ----------------------------------------------------------------
    @property
    def joint_names(self) -> tuple[str, ...]:
        return self._joint_names

    @property
    def clock(self) -> Clock:
        return self._clock

    @property
    def imu_source(self) -> ImuSource:
        return self._imu

    @property
    def port_lost(self) -> bool:
        """True once the serial port vanished: nothing more can be sent."""
        return self.transactions.port_lost

    def read(self) -> Measured:
        t = self._clock.now()
        self.watchdog.keep(t)
        q, qd = self._read_state(t)
        self.monitor.step(t)
        self.reboots.step(t)
        imu = self._imu.latest(t)
        return Measured(t_s=t, q_rad=q, qd_rad_s=qd, imu=imu)

    def write(self, q_target_rad: np.ndarray) -> np.ndarray:
        q = np.asarray(q_target_rad, dtype=float)
        if q.shape != (len(self.channels),) or not np.all(np.isfinite(q)):
            raise BusError(f"{self.port}: write() needs {len(self.channels)} finite joint targets, got {q.shape}")
        self.watchdog.keep(self._clock.now())
        sent = self.tick_io.write_goals(self.joint_space.servo_goals(q))
        # A Sync Write has no reply: a watchdog that fired unseen would refuse these goals without a word.
        self.watchdog.check(self._clock.now())
        return self.joint_space.joints(sent)

    @property
    def last_sent_rad(self) -> np.ndarray | None:
        """The joint targets of the last write (None before the first)."""
        sent = self.tick_io.last_sent_rad
        return None if sent is None else self.joint_space.joints(sent)

    @property
    def joint_lower_rad(self) -> np.ndarray:
        return self.joint_space.joint_lower_rad

    @property
    def joint_upper_rad(self) -> np.ndarray:
        return self.joint_space.joint_upper_rad

    def servo_angles(self, q_rad: np.ndarray) -> np.ndarray:
        """Each joint's servo angle (servo radians, the channels' units) for joint angles ``q_rad``."""
        return self.joint_space.servo_goals(np.asarray(q_rad, dtype=float))

    @property
    def read_mode(self) -> ReadMode:
        """How positions are read each tick: fast (one frame), sync (one reply each) or each (one read each)."""
        return self.tick_io.read_mode

    def read_positions(self) -> np.ndarray:
        """Present joint positions, all servos answering (used before the loop starts: a servo
        that misses its reply is asked again, ``bus.retries`` times, there being no last
        position to stand in)."""
        q, _ = self._read_state(self._clock.now(), complete=True)
        return q

    def _read_state(self, t: float, complete: bool = False) -> tuple[np.ndarray, np.ndarray]:
        state = self.tick_io.read_all(t) if complete else self.tick_io.read_state(t)
        # Error bits first: a servo in fault says why before its silence is counted against it.
        self.monitor.check_error_bytes(state.errors)
        self.tick_io.raise_if_silent()
        return self.joint_space.joints(state.q_rad), self.joint_space.joint_velocities(state.qd_rad_s)

    def close(self) -> None:
        """Torque off if the file says so, disarm the watchdog, release port and IMU."""
        try:
            self.watchdog.stop_feeding()
            if self._connected and not self.port_lost:
                self.link.release()
                if self.hardware.shutdown.torque_off:
                    self.torque_off()
                elif self.watchdog.armed:
                    self.watchdog.disarm()  # torque stays on: let a later run write goals again
        except BusError as exc:
            self.warnings.warn(str(exc))
        finally:
            self._connected = False
            self.link.close()
            self._imu.close()

    # --- start-up -------------------------------------------------------------------------
    def open_port(self) -> None:
        """Open the serial port only (no ping): enough for a broadcast such as torque off."""
        self.transactions.guard(self.link.open)
        self._connected = True

    def connect(self) -> StartupCheck:
        """Open the port and the IMU, ping every servo, pick the fastest read that works."""
        self.open_port()
        self._imu.open()
        check = self.transactions.guard(self.ping_all)
        self.transactions.guard(self.tick_io.choose_read_mode)
        return check

    def ping_all(self) -> StartupCheck:
        """Every configured servo must answer with the configured model; one line names the rest."""
        return ping_all(self.channels, self.transactions, self.hardware_file)

    # --- torque ---------------------------------------------------------------------------
    def torque_on(self) -> None:
        """Torque on for every servo at once, then verified servo by servo."""
        self._set_torque(True)
        for ch in self.channels:
            if self.read_value(ch.servo_id, self.registers.torque) != 1:
                raise ServoFault(f"{self.port}: {ch.label()} did not enable torque; check its error status with scan")
        self._torque_on = True
        self.reboots.start()

    def torque_off(self) -> None:
        """Torque off for every servo: one broadcast (reaches them all even if one is silent),
        then each servo is asked, and told again one by one if it did not listen."""
        self.reboots.stop()
        self._set_torque(False)
        self._torque_on = False
        self.watchdog.torque_went_off()
        torque = self.registers.torque
        unconfirmed: list[ServoChannel] = []
        first: StatusError | None = None
        for ch in self.channels:
            try:
                if self.read_value(ch.servo_id, torque) != 0:
                    self.write_value(ch.servo_id, torque, 0)
            except StatusError as exc:
                unconfirmed.append(ch)
                first = first or exc
        # A servo that did not answer may not have heard the broadcast either: it may still hold torque.
        self.torque_unconfirmed = tuple(unconfirmed)
        if first is not None:
            names = ", ".join(ch.label() for ch in unconfirmed)
            self.warnings.warn(
                f"{self.port}: could not confirm torque off on {len(unconfirmed)} servo(s), {names}: {first}"
            )

    def _set_torque(self, on: bool) -> None:
        torque = self.registers.torque
        data = self.link.encode(torque, 1 if on else 0)
        self.transactions.guard(lambda: self.link.broadcast_write(torque.address, data))

    @contextlib.contextmanager
    def torque_disabled(self) -> Iterator[None]:
        """Torque off inside the block (EEPROM writes need it), restored afterwards."""
        was_on = self._torque_on
        self.torque_off()
        try:
            yield
        finally:
            if was_on:
                self.torque_on()

    # --- watchdog -------------------------------------------------------------------------
    @property
    def has_watchdog(self) -> bool:
        return self.watchdog.available

    def arm_watchdog(self) -> bool:
        """Arm the servos' bus watchdog (if they have one and the file asks): a dead host stops them."""
        return self.watchdog.arm()

    # --- single registers and the report ----------------------------------------------------
    def read_value(self, servo_id: int, register: Register) -> int:
        """One register of one servo (retried like any read), decoded."""
        self.watchdog.keep_one(self._clock.now())  # after a stall the servos would refuse the writes around it
        return self.transactions.read_value(servo_id, register)

    def write_value(self, servo_id: int, register: Register, value: int) -> None:
        """Write one register and wait for the servo's answer; a refusal is a BusError naming it.

        The watchdog is kept first (``BusWatchdog.keep_one``: only this servo hears the write): a host
        stall since the last packet may have fired it, and a fired watchdog refuses goal and output-limit
        writes."""
        self.watchdog.keep_one(self._clock.now())
        try:
            self.transactions.write_value(servo_id, register, value)
        except BusError:
            if not self.watchdog.rearm_if_fired(servo_id):
                raise
            self.transactions.write_value(servo_id, register, value)

    def stats(self) -> BusStats:
        c = self.counters
        return BusStats(
            reads=c.reads,
            writes=c.writes,
            read_mode=self.read_mode.value,
            retries=c.retries,
            missing_status={k: v for k, v in c.missing_status.items() if v},
            corrupt_status={k: v for k, v in c.corrupt_status.items() if v},
            fast_read_fallbacks=c.fast_read_fallbacks,
            monitor_samples=c.monitor_samples,
            derated=self.monitor.derated,
            warnings=self.warnings.summary(),
            watchdog_rearms=c.watchdog_rearms,
            watchdog_feeds=c.watchdog_feeds,
            watchdog_lapses=c.watchdog_lapses,
            failed_status={kind.value: n for kind, n in self.link.failed_status.items()},
            late_rx_bytes=self.link.late_rx_bytes,
            status_margin_highest_ms=self.link.status_margin_highest_ms,
            reply_silences=dict(self.link.reply_silences),
            tx_bytes=self.link.tx_bytes,
            rx_bytes=self.link.rx_bytes,
            last_health=self.monitor.last_health(),
        )
