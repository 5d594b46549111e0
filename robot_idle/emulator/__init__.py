"""Servo-bus emulator: Dynamixel 1.0/2.0 and Feetech servos on a real pseudo-terminal.

The host's real SDK opens ``BusEmulator.port`` like a USB serial adapter. See docs/emulator.md.
"""

from robot_idle.emulator.bus import BusEmulator
from robot_idle.emulator.faults import FaultInjector
from robot_idle.emulator.records import RegisterWrite, WireCounters
from robot_idle.emulator.servo import EmulatedServo, ServoSnapshot, WriteStatus

__all__ = [
    "BusEmulator",
    "EmulatedServo",
    "FaultInjector",
    "RegisterWrite",
    "ServoSnapshot",
    "WireCounters",
    "WriteStatus",
]
