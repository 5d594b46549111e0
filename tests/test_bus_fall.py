"""A fall on the real-robot path: `robot-idle run` in its own process, as a user runs it, the
emulated servos coupled to MuJoCo, the WitMotion IMU fed from the simulated trunk. The robot is held up (as on a stand) until its servos stand it; a hard
push then topples it, and the run must see it through the IMU, stop with exit status 7, move to
its rest pose and turn torque off. With the balance controller (``alive``) the stop is its early
detection, and the report says what it saw as sim's does; under ``hold`` (no controller) it is
the IMU's tilt guard. A robot put down lying (no hold) is stopped at once; a robot held up as
``robot-idle emulate`` holds it, under the bus soak's faults, runs with no fall. A run in which the
host stopped everything for longer than the servos' bus watchdog (bus_support.host_spoiled_run) is
not judged on standing before the push (the rest is), and says so in a warning."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest
import yaml
from bus_support import (
    DYNAMIXEL_FILE,
    coupled_rig,
    emulator_for,
    hardware_with_imu,
    host_spoiled_run,
    imu_board,
    load_for_tests,
    run_in_own_process,
    write_hardware,
)

from robot_idle.app.run_hardware import HardwareOptions, run_on_hardware
from robot_idle.bus.bringup import Outcome
from robot_idle.emulator.coupling import SimCoupling, links_from_hardware
from robot_idle.emulator.start_hold import StartHold
from robot_idle.emulator.witmotion import WitMotionEmulator
from robot_idle.simulation.mujoco_backend import MujocoSim, Push

pytestmark = pytest.mark.serial  # physics that must keep up with the wall clock: run alone (pyproject markers)

PUSH_AFTER_RELEASE_S = 1.0  # the push comes this long (simulated) after the robot is let go
SECONDS = 15.0


def _tilt_rad(coupling: SimCoupling) -> float:
    _w, x, y, _z = coupling.latest().imu.quat_wxyz
    return math.acos(max(-1.0, min(1.0, 1.0 - 2.0 * (x * x + y * y))))  # the trunk's z axis from world up


@pytest.mark.parametrize("behaviour", ["alive", "hold"])
def test_a_fall_is_seen_through_the_imu_and_brings_the_robot_down(tmp_path, default_robot, behaviour) -> None:
    hw = load_for_tests(DYNAMIXEL_FILE)
    sim = MujocoSim(default_robot)
    pushed: list[float] = []

    def push(released_s: float) -> None:  # in the simulation's thread, as it lets the robot go
        pushed.append(released_s + PUSH_AFTER_RELEASE_S)
        sim.schedule_push(Push(t_s=pushed[0], direction_deg=180.0, impulse_ns=6.0))

    with coupled_rig(hw, DYNAMIXEL_FILE, sim, StartHold.for_sim(sim, on_release=push)) as (bus, coupling, imu, world):
        said, status, report = run_in_own_process(
            hardware_with_imu(tmp_path, DYNAMIXEL_FILE, imu, rest_move_s=0.3),
            bus.port,
            tmp_path / "report.json",
            *("--seconds", str(SECONDS), "--behaviour", behaviour),
        )
        torque = [servo.torque_enabled() for servo in bus.servos]
    assert status == 7 and report["outcome"] == "fell" and report["exit_status"] == 7, said
    assert report["message"].startswith("the robot fell: ")
    assert report["seconds"] < SECONDS - 1.0  # stopped by the fall, not at the end of the run
    assert report["rested"] and not any(torque)
    assert report["limit_violations"] == 0
    # It stood until the push: held up until its servos stood it, not lying from the start.
    assert pushed and report["ticks"] > 0
    standing = [a for _w, t, a in world.samples if t < pushed[0]]
    excuse = host_spoiled_run(report, coupling, hw)
    if excuse is not None:  # the host spoiled the run: standing is not judged, and it says so
        warnings.warn(f"standing before the push not judged: {excuse}", stacklevel=1)
    else:
        assert standing and max(standing) < math.radians(20.0), max(standing, default=None)
    balance = report["balance"]
    if behaviour == "hold":  # no controller: the IMU guard's confirmed tilt stopped it
        assert balance is None and "tilted" in report["message"] and "deg" in report["message"]
        return
    # The controller saw the fall first (its early detection), stopped stepping, crouched, and that stopped the run.
    assert isinstance(balance["fall_detected_s"], float) and balance["fall_detected_s"] > 0.0
    assert balance["fall_reason"] and balance["protective_pose"] is True
    assert balance["steps"] == len(balance["step_records"])
    assert f"balance controller detected it at {balance['fall_detected_s']:.2f} s" in report["message"]
    assert balance["fall_reason"] in report["message"]


def test_a_robot_lying_at_start_is_stopped_by_the_controller(tmp_path, default_robot) -> None:
    """The IMU guard takes the start-up attitude as upright; the controller knows a lying trunk."""
    hw = load_for_tests(DYNAMIXEL_FILE)
    sim = MujocoSim(default_robot)
    with (
        emulator_for(hw, DYNAMIXEL_FILE, default_robot) as bus,
        SimCoupling(bus, sim, links_from_hardware(hw)) as coupling,  # not held: put down free
    ):
        # Before torque on the servos are limp: the emulated robot folds to the floor.
        deadline = time.monotonic() + 30.0
        while _tilt_rad(coupling) < math.radians(60.0) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert _tilt_rad(coupling) >= math.radians(60.0), "the limp robot did not fall over"
        with WitMotionEmulator(sample=imu_board(coupling)) as imu:
            said, status, report = run_in_own_process(
                hardware_with_imu(tmp_path, DYNAMIXEL_FILE, imu, rest_move_s=0.3),
                bus.port,
                tmp_path / "report.json",
                "--seconds",
                "5",
            )
        torque = [servo.torque_enabled() for servo in bus.servos]
    assert status == 7 and report["outcome"] == "fell", said
    assert "balance controller detected it" in report["message"]
    assert report["seconds"] < 1.0  # at once, not after the run's 5 s
    assert report["rested"] and not any(torque) and report["limit_violations"] == 0
    balance = report["balance"]
    assert balance["protective_pose"] is True and balance["steps"] == 0


def test_the_emulators_robot_stands_through_a_run_on_a_faulty_bus(tmp_path: Path) -> None:
    """``robot-idle emulate`` as ``benchmarks/bus_soak.py`` runs it (its own process, 1 % of status
    packets dropped and 1 % corrupted), the run started a while after it as a user would: the
    emulator holds the robot up until its servos stand it, so the run completes and the
    controller saw no fall."""
    rehearsal = tmp_path / "rehearsal.yaml"
    # Its output to files, not pipes: nothing reads them during the run, and a full pipe would block it.
    out_log, err_log = tmp_path / "emulate.out", tmp_path / "emulate.err"
    with out_log.open("w") as out, err_log.open("w") as errors:
        emulator = subprocess.Popen(
            [sys.executable, "-m", "robot_idle.cli", "emulate", "--hardware", str(DYNAMIXEL_FILE)]
            + ["--write-hardware", str(rehearsal), "--drop-rate", "0.01", "--corrupt-rate", "0.01"],
            stdout=out,
            stderr=errors,
            text=True,
        )
    try:
        # The port comes first (stdout), then the rehearsal file's note (stderr); a guard, not a measure.
        deadline = time.monotonic() + 120.0
        while "wrote" not in err_log.read_text() and emulator.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        port = out_log.read_text().strip()
        assert port.startswith("/dev/") and rehearsal.exists(), (port, err_log.read_text())
        # A limp robot left free folds to the floor well within this (tests/test_bus_fall.py above).
        time.sleep(2.0)
        data = yaml.safe_load(rehearsal.read_text())
        path = write_hardware(
            tmp_path,
            rehearsal,
            imu={**data["imu"], "max_age_s": 1.0},  # the emulated IMU is Python on the same two cores
            startup={"stance_move_s": 0.5},
            shutdown={"rest_move_s": 0.3},
        )
        options = HardwareOptions(hardware=path, seconds=4.0, behaviour="alive", report=tmp_path / "report.json")
        result = run_on_hardware(options, say=lambda _m: None)
    finally:
        emulator.terminate()
        emulator.wait(timeout=60)
    err = err_log.read_text()
    assert result.outcome is Outcome.COMPLETED, result.message
    assert "let go of the robot" in err, err
    balance = json.loads((tmp_path / "report.json").read_text())["balance"]
    assert balance["fall_detected_s"] is None and balance["protective_pose"] is False, balance
