"""A servo that reboots mid-run (a power blip: torque off, its registers back to their power-on
defaults, the bus watchdog reading 0 = not armed, no error bit) is found and the robot stopped with
a one-line error naming it; before, the run went on to its end with that joint limp.

The real vendor SDKs over a pty to the emulated servos; the emulator's ``power_cycle`` is the
reboot (EEPROM as persisted, RAM to defaults, the shaft where it was)."""

from __future__ import annotations

import pytest
from bus_support import (
    DYNAMIXEL_FILE,
    FEETECH_FILE,
    HoldAndAct,
    at_tick,
    connected_backend,
    emulator_for,
    servo_channels,
    with_changes,
)

from robot_idle.app.settings import load_settings
from robot_idle.app.simulate import make_safety
from robot_idle.errors import ServoFault
from robot_idle.runtime.loop import Loop

RATE_HZ = 100.0
REBOOT_TICK = 20
TICKS_AFTER = 400  # 4 s of ticks at least: eight monitoring passes at the shipped 2 Hz


@pytest.mark.parametrize("hardware_file", [DYNAMIXEL_FILE, FEETECH_FILE], ids=["dynamixel", "feetech"])
def test_a_servo_that_reboots_mid_run_stops_the_robot_naming_it(default_robot, hardware_file) -> None:
    hardware = with_changes(hardware_file)
    robot = default_robot
    knee = servo_channels(hardware, hardware_file, robot)[robot.joint_index("l_knee")]
    emulator = emulator_for(hardware, hardware_file, robot, q_rad=robot.stance_rad)
    with emulator, connected_backend(emulator, hardware, hardware_file, robot) as backend:
        backend.write(robot.stance_rad)
        backend.torque_on()
        backend.arm_watchdog()
        # At REBOOT_TICK the knee's servo loses power for an instant.
        behaviour = HoldAndAct(robot, at_tick(REBOOT_TICK, lambda: emulator.faults.power_cycle(knee.servo_id)))
        loop = Loop(backend, behaviour, make_safety(robot, load_settings()), RATE_HZ)
        with pytest.raises(ServoFault, match=rf"servo {knee.servo_id} \(l_knee.*rebooted") as stopped:
            loop.run(None, stop_requested=lambda: behaviour.ticks >= REBOOT_TICK + TICKS_AFTER)
        knee_after = emulator.servo(knee.servo_id).snapshot()
        others = [emulator.servo(ch.servo_id).snapshot() for ch in backend.channels if ch.servo_id != knee.servo_id]
    assert not knee_after.torque_enabled  # it did reboot (and was not turned on again)
    assert all(s.torque_enabled for s in others)  # found by its own register, not by anything the others did
    # Found after the power cycle: that happens in tick REBOOT_TICK's cycle, after its tick count, so a stop counted at
    # REBOOT_TICK came after it (in that tick's write or the next tick's read, the soonest it can be seen).
    assert behaviour.ticks >= REBOOT_TICK and "\n" not in str(stopped.value)
