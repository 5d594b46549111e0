"""A fall on the real-robot path: the emulated servos coupled to MuJoCo, the WitMotion IMU fed
from the simulated trunk. The robot is held up (as on a stand) until its servos stand it; a hard
push then topples it, and the run must see it through the IMU, stop with exit status 7, move to
its rest pose and turn torque off. With the balance controller (``alive``) the stop is its early
detection, and the report says what it saw as sim's does; under ``hold`` (no controller) it is
the IMU's tilt guard. A robot put down lying (no hold) is stopped at once; a robot held up as
``robot-idle emulate`` holds it, under the bus soak's faults, runs with no fall."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from bus_support import DYNAMIXEL_FILE, emulator_for, imu_board, load_for_tests, write_hardware

from robot_idle.app.run_hardware import HardwareOptions, run_on_hardware
from robot_idle.bus.bringup import Outcome
from robot_idle.emulator.coupling import SimCoupling, links_from_hardware
from robot_idle.emulator.start_hold import StartHold
from robot_idle.emulator.witmotion import WitMotionEmulator
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim, Push

pytestmark = pytest.mark.serial  # physics that must keep up with the wall clock: run alone (pyproject markers)

PUSH_AFTER_RELEASE_S = 1.0  # the push comes this long (simulated) after the robot is let go
SECONDS = 15.0


def _tilt_rad(coupling: SimCoupling) -> float:
    _w, x, y, _z = coupling.latest().imu.quat_wxyz
    return math.acos(max(-1.0, min(1.0, 1.0 - 2.0 * (x * x + y * y))))  # the trunk's z axis from world up


def _options(tmp_path: Path, port: str, imu: WitMotionEmulator, seconds: float, behaviour: str) -> HardwareOptions:
    """A run of ``behaviour`` on the emulated bus at ``port`` with the emulated IMU: a short stance move and rest,
    the report in ``tmp_path``."""
    path = write_hardware(
        tmp_path,
        DYNAMIXEL_FILE,
        imu={"kind": "witmotion", "port": imu.device_path, "max_age_s": 0.5},
        startup={"stance_move_s": 0.5},
        shutdown={"rest_move_s": 0.3},
    )
    return HardwareOptions(
        hardware=path, port=port, seconds=seconds, behaviour=behaviour, report=tmp_path / "report.json"
    )


class BeforeThePush:
    """The trunk's largest tilt over the loop's ticks before the push (simulated time), and their count."""

    def __init__(self, coupling: SimCoupling) -> None:
        self.coupling = coupling
        self.ticks = 0
        self.max_tilt_rad = 0.0

    def on_tick(self, _record: TickRecord) -> None:
        released = self.coupling.released_s
        if released is not None and self.coupling.latest().t_s >= released + PUSH_AFTER_RELEASE_S:
            return
        self.ticks += 1
        self.max_tilt_rad = max(self.max_tilt_rad, _tilt_rad(self.coupling))


@pytest.mark.usefixtures("kernels_loaded")
@pytest.mark.parametrize("behaviour", ["alive", "hold"])
def test_a_fall_is_seen_through_the_imu_and_brings_the_robot_down(tmp_path, default_robot, behaviour) -> None:
    hw = load_for_tests(DYNAMIXEL_FILE)
    sim = MujocoSim(default_robot)

    def push(released_s: float) -> None:  # in the simulation's thread, as it lets the robot go
        sim.schedule_push(Push(t_s=released_s + PUSH_AFTER_RELEASE_S, direction_deg=180.0, impulse_ns=6.0))

    messages: list[str] = []
    with (
        emulator_for(hw, DYNAMIXEL_FILE, default_robot) as bus,
        SimCoupling(bus, sim, links_from_hardware(hw), hold=StartHold.for_sim(sim, on_release=push)) as coupling,
    ):
        before = BeforeThePush(coupling)
        with WitMotionEmulator(sample=imu_board(coupling)) as imu:
            options = _options(tmp_path, bus.port, imu, SECONDS, behaviour)
            result = run_on_hardware(options, say=messages.append, extra_observers=(before,))
        torque = [servo.torque_enabled() for servo in bus.servos]
    assert result.outcome is Outcome.FELL and int(result.outcome) == 7, result.message
    assert result.message.startswith("the robot fell: ")
    assert result.seconds < SECONDS - 1.0  # stopped by the fall, not at the end of the run
    # It stood until the push: held up until its servos stood it, not lying from the start.
    assert before.ticks > 0 and before.max_tilt_rad < math.radians(20.0), before.max_tilt_rad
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


@pytest.mark.usefixtures("kernels_loaded")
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
            options = _options(tmp_path, bus.port, imu, 5.0, "alive")
            result = run_on_hardware(options, say=lambda _m: None)
        torque = [servo.torque_enabled() for servo in bus.servos]
    assert result.outcome is Outcome.FELL, result.message
    assert "balance controller detected it" in result.message
    assert result.seconds < 1.0  # at once, not after the run's 5 s
    assert result.rested and not any(torque) and result.limit_violations == 0
    balance = json.loads((tmp_path / "report.json").read_text())["balance"]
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
