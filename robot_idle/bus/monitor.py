"""Health monitoring on the bus: temperature, voltage and error bits, and derating a hot servo.

Each servo's temperature and voltage (and its error-status register where it sits beside
them) are read at ``monitoring.rate_hz`` full passes per second. A bus with a group read
(Fast Sync Read, Sync Read) reads a whole pass in one, as the tick reads positions: two
transactions a second instead of forty unicast reads (each a request, a reply and the SDK's
Python around them: a fifth of the host's CPU on the bus path before). A bus without one
spreads the pass over the ticks (at most ``MAX_MONITORED_PER_TICK`` servos a tick, so a late
loop does not stall on twenty round trips). The error byte
of every per-tick status packet is checked too. ``health.ServoHealth`` judges each reading;
this module acts on the verdict: a stop raises ``ServoFault``, a derate writes the servo's
output limit, anything else worth saying becomes a warning.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from robot_idle.bus.channels import ServoChannel, shared_register, span
from robot_idle.bus.hardware_file import HardwareConfig
from robot_idle.bus.health import HealthReading, ServoHealth, Verdict
from robot_idle.bus.link import StatusError
from robot_idle.bus.stats import BusCounters, Warnings
from robot_idle.bus.tick_io import ReadMode, TickIO
from robot_idle.bus.transactions import Transactions
from robot_idle.errors import ServoFault
from robot_idle.servos.catalogue import Register

# Present-voltage registers count 0.1 V on every supported model; temperatures are in C.
VOLTAGE_STEP_V = 0.1
# At most this many servos are monitored in one tick, so a late loop does not stall.
MAX_MONITORED_PER_TICK = 2
# The error-status register joins the monitoring read if it costs at most this many extra bytes.
MONITOR_GAP_BYTES = 4
# Registers that limit a servo's output, in order of preference, for derating.
# (output limit, the register it may not exceed): Dynamixel X, AX/MX, Feetech STS.
DERATE_REGISTERS = (("goal_pwm", "pwm_limit"), ("torque_limit", "max_torque"), ("torque_limit", "max_torque_limit"))


def monitor_registers(channels: Sequence[ServoChannel], hardware_file: str) -> tuple[Register, ...]:
    """Voltage and temperature, plus the error-status register when it sits right beside them.

    Every status packet already carries the error byte (its alert bit on Dynamixel 2.0, the
    fault bits themselves elsewhere) and is checked each tick; a separate read of a distant
    error-status register at the low rate would only double the monitoring traffic.
    """
    registers = [
        shared_register(channels, name, hardware_file)
        for name in ("present_input_voltage", "present_temperature")
        if all(ch.model.has(name) for ch in channels)
    ]
    if registers and all(ch.model.has("hardware_error_status") for ch in channels):
        error_status = shared_register(channels, "hardware_error_status", hardware_file)
        _start, length = span(registers)
        if span([*registers, error_status])[1] <= length + MONITOR_GAP_BYTES:
            registers.append(error_status)
    return tuple(registers)


class HealthMonitor:
    """Low-rate health reads spread over the ticks, error bytes checked, verdicts acted on."""

    def __init__(
        self,
        channels: Sequence[ServoChannel],
        registers: Sequence[Register],
        hardware: HardwareConfig,
        transactions: Transactions,
        counters: BusCounters,
        warnings: Warnings,
        tick_io: TickIO,
    ) -> None:
        """``tick_io``: the bus's reads: its group read, for a whole pass in one (unless the bus has
        none), and the blocks of its repeated reads."""
        self.channels = tuple(channels)
        self.registers = tuple(registers)
        self._tick_io = tick_io
        self._safety = hardware.safety
        self._rate_hz = hardware.monitoring.rate_hz
        self._tx = transactions
        self._counters = counters
        self._warnings = warnings
        self._by_id = {ch.servo_id: ch for ch in self.channels}
        self._health = {ch.servo_id: ServoHealth(ch.servo_id, ch.joint, hardware.safety) for ch in self.channels}
        self._next = 0
        self._due_s: float | None = None
        self._paused = False
        self._derated: list[str] = []

    @property
    def port(self) -> str:
        return self._tx.link.port_name

    @property
    def derated(self) -> tuple[str, ...]:
        """Joints whose servo output was limited, in the order it happened."""
        return tuple(self._derated)

    def last_health(self) -> dict[str, dict[str, float]]:
        """joint -> last temperature and voltage, for servos sampled at least once."""
        health = {}
        for ch in self.channels:
            last = self._health[ch.servo_id].last
            if last is not None and not math.isnan(last.temperature_c):
                health[ch.joint] = {"temperature_c": last.temperature_c, "voltage_v": last.voltage_v}
        return health

    def pause(self) -> None:
        """No more scheduled samples (``sample`` still works): the benchmark of the per-tick
        transactions measures them alone."""
        self._paused = True

    # --- scheduled samples --------------------------------------------------------------
    def step(self, t: float) -> None:
        """Sample the servos due at time ``t``."""
        if not self.registers or self._paused:
            return
        group = self._tick_io if self._tick_io.read_mode is not ReadMode.EACH else None
        period = 1.0 / (self._rate_hz * (1 if group is not None else len(self.channels)))
        if self._due_s is None or t - self._due_s > 1.0:
            self._due_s = t  # first tick, or the loop stalled: do not try to catch up
        if group is not None:
            if t >= self._due_s:
                self._due_s += period
                self._sample_all(group)
            return
        polled = 0
        while t >= self._due_s and polled < MAX_MONITORED_PER_TICK:
            ch = self.channels[self._next]
            self._next = (self._next + 1) % len(self.channels)
            self._due_s += period
            polled += 1
            self.sample(ch)

    def _sample_all(self, tick_io: TickIO) -> None:
        """One pass in one group read; a servo whose reply is missing or corrupt skips this pass (the
        failure is counted, a corrupt one against its joint)."""
        start, length = span(self.registers)
        result = tick_io.group_read(start, length)
        for servo_id in result.corrupt:
            self._counters.count_corrupt(self._by_id[servo_id].joint)
        for ch in self.channels:
            data = result.data.get(ch.servo_id)
            if data is not None:
                self._act_on(ch, data, start)

    def sample(self, ch: ServoChannel) -> HealthReading | None:
        """Read one servo's temperature, voltage and error status and act on them."""
        start, length = span(self.registers)
        try:
            # As every repeated read, in a block of its own reply length: a late reply of another
            # read must not pass for this one's (``reply_lengths``).
            reply = self._tick_io.read_one(ch.servo_id, start, length)
        except StatusError:
            return None  # the per-tick position read counts misses; monitoring just skips a beat
        return self._act_on(ch, reply.data, start)

    def _act_on(self, ch: ServoChannel, data: bytes, start: int) -> HealthReading:
        link = self._tx.link
        values = {reg.name: link.decode(reg, data, start) for reg in self.registers}
        faults = link.hardware_error_names(values.get("hardware_error_status", 0))
        reading = HealthReading(
            temperature_c=float(values.get("present_temperature", math.nan)),
            voltage_v=values.get("present_input_voltage", math.nan) * VOLTAGE_STEP_V,
            hardware_faults=faults,
        )
        self._counters.monitor_samples += 1
        self._judge(ch, reading)
        return reading

    # --- error bytes of the per-tick reads ----------------------------------------------
    def check_error_bytes(self, errors: Mapping[int, int]) -> None:
        """Act on the error byte of each status packet of a tick (faults stop, refusals warn)."""
        link = self._tx.link
        for servo_id, error in errors.items():
            if not error:
                continue
            decoded = link.decode_error_byte(error)
            ch = self._by_id[servo_id]
            faults = decoded.faults
            if decoded.alert:
                faults = faults + self._read_hardware_errors(ch)
            if faults:
                self._judge(ch, HealthReading(math.nan, math.nan, tuple(dict.fromkeys(faults))))
            if decoded.refused:
                self._warnings.warn(f"{self.port}: {ch.label()} refused an instruction: {decoded.refused}")

    def _read_hardware_errors(self, ch: ServoChannel) -> tuple[str, ...]:
        if not ch.model.has("hardware_error_status"):
            return ("hardware alert",)
        register = ch.model.register("hardware_error_status")
        reply = self._tick_io.read_one(ch.servo_id, register.address, register.size_bytes)
        value = self._tx.link.decode(register, reply.data)
        return self._tx.link.hardware_error_names(value) or ("hardware alert",)

    # --- verdicts -----------------------------------------------------------------------
    def _judge(self, ch: ServoChannel, reading: HealthReading) -> None:
        if math.isnan(reading.temperature_c):
            # An error byte between monitoring samples: only its faults are news.
            if reading.hardware_faults and self._safety.stop_on_error_bits:
                raise ServoFault(
                    f"{self.port}: {ch.label()} reports a hardware error: {', '.join(reading.hardware_faults)}"
                )
            if reading.hardware_faults:
                self._warnings.warn(
                    f"{self.port}: {ch.label()} reports: {', '.join(reading.hardware_faults)} (stop_on_error_bits is off)"
                )
            return
        decision = self._health[ch.servo_id].judge(reading)
        if decision.verdict is Verdict.STOP:
            raise ServoFault(f"{self.port}: {decision.reason}")
        if decision.verdict is Verdict.DERATE:
            self._derate(ch, decision.reason)
        elif reading.hardware_faults:
            self._warnings.warn(
                f"{self.port}: {ch.label()} reports: {', '.join(reading.hardware_faults)} (stop_on_error_bits is off)"
            )

    def _derate(self, ch: ServoChannel, reason: str) -> None:
        for name, ceiling_name in DERATE_REGISTERS:
            if ch.model.has(name) and ch.model.has(ceiling_name):
                reg = ch.model.register(name)
                ceiling = self._tx.read_value(ch.servo_id, ch.model.register(ceiling_name))
                value = int(round(ceiling * self._safety.derate_torque_fraction))
                self._tx.write_value(ch.servo_id, reg, value)
                self._derated.append(ch.joint)
                self._warnings.warn(f"{self.port}: {reason} ({name} = {value} of {ceiling})")
                return
        self._derated.append(ch.joint)
        self._warnings.warn(
            f"{self.port}: {reason}; but {ch.model.name} has no output-limit register, so only the stop remains"
        )
