"""The whole real-robot code path against physics: 10 s of the full loop (controller, IK,
gestures) in `robot-idle run`'s own process, as a user runs it, through the real SDK, a real pty
and the emulated servos coupled to MuJoCo (in this process), with the WitMotion IMU fed from the
simulated trunk, the robot held up until its servos stand it (as on a stand). The robot must stand,
and no goal outside the joint limits may reach a servo. A run in which the host stopped everything
for longer than the servos' bus watchdog (bus_support.host_spoiled_run) is judged on what the host
cannot spoil (its end, limits, rest, the goals on the wire), and says so in a warning."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from bus_support import (
    DYNAMIXEL_FILE,
    FEETECH_FILE,
    coupled_rig,
    hardware_with_imu,
    host_spoiled_run,
    load_for_tests,
    run_in_own_process,
    torque_off_at,
)

from robot_idle.bus.bringup import Outcome
from robot_idle.emulator.start_hold import StartHold
from robot_idle.simulation.mujoco_backend import MujocoSim

pytestmark = pytest.mark.serial  # physics that must keep up with the wall clock: run alone (pyproject markers)

SECONDS = 10.0


@pytest.mark.parametrize("base", [DYNAMIXEL_FILE, FEETECH_FILE], ids=lambda p: p.name)
def test_full_loop_stands_through_the_bus(tmp_path, base, default_robot) -> None:
    hw = load_for_tests(base)
    sim = MujocoSim(default_robot)
    record = tmp_path / "run.npz"
    with coupled_rig(hw, base, sim, StartHold.for_sim(sim)) as (bus, coupling, imu, tilt):
        path = hardware_with_imu(tmp_path, base, imu)
        said, status, report = run_in_own_process(
            path, bus.port, tmp_path / "report.json", "--seconds", str(SECONDS), "--record", str(record)
        )
        coupling.raise_if_failed()
        log = bus.write_log()
        off = torque_off_at(bus)
        channels = {spec.id: joint for joint, spec in hw.joints.items()}
    truth = sim.truth()

    assert status == report["exit_status"] and status in (Outcome.COMPLETED, Outcome.FELL), said
    assert report["limit_violations"] == 0 and report["rested"], said
    assert report["ticks"] > 0 and np.isfinite(truth.trunk_pos_m).all()
    # Independently of the backend's own accounting: every goal the servos received, from the log.
    from robot_idle.bus.channels import build_channels

    units = {
        ch.joint: ch
        for ch in build_channels(
            hw, str(base), default_robot.joint_names, default_robot.lower_rad, default_robot.upper_rad
        )
    }
    checked = 0
    for entry in log:
        ch = units[channels[entry.servo_id]]
        ticks = entry.register_value(ch.model, "goal_position")
        if ticks is None:
            continue
        low, high = ch.units.allowed_ticks()
        assert low <= ticks <= high, (ch.joint, ticks, low, high)
        checked += 1
    assert checked >= report["ticks"] * len(units)
    balance = report["balance"]
    assert balance["steps"] == len(balance["step_records"])
    excuse = host_spoiled_run(report, coupling, hw)
    if excuse is not None:  # the host spoiled the run: the stance is not judged, and it says so
        warnings.warn(f"stance not judged: {excuse}", stacklevel=1)
        return
    assert status == Outcome.COMPLETED, said
    assert report["seconds"] >= SECONDS - 0.5
    imu_quat = np.load(record)["imu_quat"]
    assert len(imu_quat) == report["ticks"] and np.isfinite(imu_quat).all()  # the IMU was read every tick
    assert tilt.max_rad(until_wall_s=off) < math.radians(45.0)  # stood the whole run
    assert truth.trunk_pos_m[2] > 0.6 * sim.nominal_trunk_height_m
    # The report carries the controller's balance entry, as sim's does: no fall in quiet stance.
    assert report["exit_status"] == 0 and report["strategies"]["step"] is True
    assert balance["fall_detected_s"] is None and balance["protective_pose"] is False
