"""A fall on the real-robot path: the emulated servos coupled to MuJoCo, the WitMotion IMU fed
from the simulated trunk. A hard push topples the robot; the run must see it through the IMU,
stop with exit status 7, move to its rest pose and turn torque off. With the balance controller
(``alive``) the stop is its early detection, and the report says what it saw as sim's does;
under ``hold`` (no controller) it is the IMU's tilt guard."""

from __future__ import annotations

import json
import math
import time

import pytest
from bus_support import DYNAMIXEL_FILE, emulator_for, imu_board, load_for_tests, write_hardware

from robot_idle.app.run_hardware import HardwareOptions, run_on_hardware
from robot_idle.bus.bringup import Outcome
from robot_idle.emulator.coupling import SimCoupling, links_from_hardware
from robot_idle.emulator.witmotion import WitMotionEmulator
from robot_idle.simulation.mujoco_backend import MujocoSim, Push


@pytest.mark.usefixtures("kernels_loaded")
@pytest.mark.parametrize("behaviour", ["alive", "hold"])
def test_a_fall_is_seen_through_the_imu_and_brings_the_robot_down(tmp_path, default_robot, behaviour) -> None:
    hw = load_for_tests(DYNAMIXEL_FILE)
    sim = MujocoSim(default_robot)
    sim.schedule_push(Push(t_s=1.5, direction_deg=180.0, impulse_ns=6.0))  # after the 0.5 s stance move
    messages: list[str] = []
    with (
        emulator_for(hw, DYNAMIXEL_FILE, default_robot) as bus,
        SimCoupling(bus, sim, links_from_hardware(hw)) as coupling,
    ):
        with WitMotionEmulator(sample=imu_board(coupling)) as imu:
            path = write_hardware(
                tmp_path,
                DYNAMIXEL_FILE,
                imu={"kind": "witmotion", "port": imu.device_path, "max_age_s": 0.5},
                startup={"stance_move_s": 0.5},
                shutdown={"rest_move_s": 0.3},
            )
            options = HardwareOptions(
                hardware=path, port=bus.port, seconds=8.0, behaviour=behaviour, report=tmp_path / "report.json"
            )
            result = run_on_hardware(options, say=messages.append)
        torque = [servo.torque_enabled() for servo in bus.servos]
    assert result.outcome is Outcome.FELL and int(result.outcome) == 7, result.message
    assert result.message.startswith("the robot fell: ")
    assert result.seconds < 6.0  # stopped soon after the push, not at the end of the run
    assert result.rested and not any(torque)
    assert result.limit_violations == 0
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["outcome"] == "fell" and report["exit_status"] == 7
    balance = report["balance"]
    assert balance == result.balance
    if behaviour == "hold":  # no controller: the IMU guard's confirmed tilt stopped it
        assert balance is None and "tilted" in result.message and "deg" in result.message
        return
    # The controller saw the fall first (its early detection), stopped stepping, crouched, and that stopped the run.
    assert isinstance(balance["fall_detected_s"], float) and balance["fall_detected_s"] > 0.0
    assert balance["fall_reason"] and balance["protective_pose"] is True
    assert balance["steps"] == len(balance["step_records"])
    assert f"balance controller detected it at {balance['fall_detected_s']:.2f} s" in result.message
    assert balance["fall_reason"] in result.message


def _tilt_rad(coupling: SimCoupling) -> float:
    _w, x, y, _z = coupling.latest().imu.quat_wxyz
    return math.acos(max(-1.0, min(1.0, 1.0 - 2.0 * (x * x + y * y))))  # the trunk's z axis from world up


@pytest.mark.usefixtures("kernels_loaded")
def test_a_robot_lying_at_start_is_stopped_by_the_controller(tmp_path, default_robot) -> None:
    """The IMU guard takes the start-up attitude as upright; the controller knows a lying trunk."""
    hw = load_for_tests(DYNAMIXEL_FILE)
    sim = MujocoSim(default_robot)
    with (
        emulator_for(hw, DYNAMIXEL_FILE, default_robot) as bus,
        SimCoupling(bus, sim, links_from_hardware(hw)) as coupling,
    ):
        # Before torque on the servos are limp: the emulated robot folds to the floor.
        deadline = time.monotonic() + 30.0
        while _tilt_rad(coupling) < math.radians(60.0) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert _tilt_rad(coupling) >= math.radians(60.0), "the limp robot did not fall over"
        with WitMotionEmulator(sample=imu_board(coupling)) as imu:
            path = write_hardware(
                tmp_path,
                DYNAMIXEL_FILE,
                imu={"kind": "witmotion", "port": imu.device_path, "max_age_s": 0.5},
                startup={"stance_move_s": 0.5},
                shutdown={"rest_move_s": 0.3},
            )
            options = HardwareOptions(
                hardware=path, port=bus.port, seconds=5.0, behaviour="alive", report=tmp_path / "report.json"
            )
            result = run_on_hardware(options, say=lambda _m: None)
        torque = [servo.torque_enabled() for servo in bus.servos]
    assert result.outcome is Outcome.FELL, result.message
    assert "balance controller detected it" in result.message
    assert result.seconds < 1.0  # at once, not after the run's 5 s
    assert result.rested and not any(torque) and result.limit_violations == 0
    balance = json.loads((tmp_path / "report.json").read_text())["balance"]
    assert balance["protective_pose"] is True and balance["steps"] == 0
