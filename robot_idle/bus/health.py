"""Judging a servo's temperature, voltage and error bits against the hardware file's limits.

Pure logic, no bus: the backend feeds it readings, it answers with what to do. Derating is
latched for the rest of the run (a hot servo cools slowly; toggling would make it oscillate
around the threshold). A stop names the servo, its joint and the value that tripped it.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from robot_idle.bus.hardware_file import SafetyConfig


class Verdict(enum.Enum):
    OK = "ok"
    DERATE = "derate"
    STOP = "stop"


@dataclass(frozen=True)
class HealthReading:
    """One low-rate sample of a servo."""

    temperature_c: float
    voltage_v: float
    hardware_faults: tuple[str, ...]


@dataclass(frozen=True)
class HealthDecision:
    verdict: Verdict
    reason: str


class ServoHealth:
    """Per-servo state: low-voltage streak and whether it is derated."""

    def __init__(self, servo_id: int, joint: str, limits: SafetyConfig) -> None:
        self.servo_id = servo_id
        self.joint = joint
        self.limits = limits
        self.derated = False
        self._voltage_streak = 0
        self.last: HealthReading | None = None

    def _who(self) -> str:
        return f"servo {self.servo_id} ({self.joint})"

    def judge(self, reading: HealthReading) -> HealthDecision:
        self.last = reading
        lim = self.limits
        if reading.hardware_faults and lim.stop_on_error_bits:
            return HealthDecision(
                Verdict.STOP, f"{self._who()} reports a hardware error: {', '.join(reading.hardware_faults)}"
            )
        if reading.temperature_c >= lim.max_temperature_c:
            return HealthDecision(
                Verdict.STOP,
                f"{self._who()} is at {reading.temperature_c:.0f} C, above max_temperature_c {lim.max_temperature_c:.0f} C; "
                "let it cool and lighten its load",
            )
        outside = not (lim.min_voltage_v <= reading.voltage_v <= lim.max_voltage_v)
        self._voltage_streak = self._voltage_streak + 1 if outside else 0
        if self._voltage_streak >= lim.voltage_trip_samples:
            return HealthDecision(
                Verdict.STOP,
                f"{self._who()} sees {reading.voltage_v:.1f} V, outside [{lim.min_voltage_v:.1f}, {lim.max_voltage_v:.1f}] V "
                f"for {self._voltage_streak} samples in a row; check the battery and the power wiring",
            )
        if reading.temperature_c >= lim.derate_temperature_c and not self.derated:
            self.derated = True
            return HealthDecision(
                Verdict.DERATE,
                f"{self._who()} is at {reading.temperature_c:.0f} C (derate_temperature_c {lim.derate_temperature_c:.0f} C): "
                f"output limited to {lim.derate_torque_fraction:.0%} for the rest of the run",
            )
        return HealthDecision(Verdict.OK, "")
