"""Walking on the real-robot code path: 5 s of `robot-idle run --walk` (HardwareOptions.walk) through the
real SDK, a real pty and the emulated servos coupled to MuJoCo, with the IMU fed from the simulated trunk.
The robot must walk (steps taken, trunk moved forward) and stay up, and no goal outside the limits may
reach a servo. The robot is held up until its servos stand it, as on a stand."""

from __future__ import annotations

import math

import pytest
from bus_support import DYNAMIXEL_FILE, emulator_for, imu_board, load_for_tests, write_hardware
from test_bus_full_loop import TiltWatch

from robot_idle.app.run_hardware import HardwareOptions, run_on_hardware
from robot_idle.app.walk_command import ConstantCommand
from robot_idle.bus.bringup import Outcome
from robot_idle.emulator.coupling import SimCoupling, links_from_hardware
from robot_idle.emulator.start_hold import StartHold
from robot_idle.emulator.witmotion import WitMotionEmulator
from robot_idle.pipeline.control.footsteps import WalkCommand
from robot_idle.simulation.mujoco_backend import MujocoSim

pytestmark = pytest.mark.serial  # physics that must keep up with the wall clock: run alone (pyproject markers)

SECONDS = 6.0


@pytest.mark.usefixtures("kernels_loaded")
def test_walks_5_s_through_the_bus(tmp_path, default_robot) -> None:
    base = DYNAMIXEL_FILE
    hw = load_for_tests(base)
    sim = MujocoSim(default_robot)
    start_x = float(sim.truth().com_pos_m[0])
    with (
        emulator_for(hw, base, default_robot) as bus,
        SimCoupling(bus, sim, links_from_hardware(hw), hold=StartHold.for_sim(sim)) as coupling,
    ):
        with WitMotionEmulator(sample=imu_board(coupling)) as imu:
            path = write_hardware(
                tmp_path,
                base,
                imu={"kind": "witmotion", "port": imu.device_path, "max_age_s": 0.5},
                startup={"stance_move_s": 0.5},
                shutdown={"rest_move_s": 0.5},
            )
            watch = TiltWatch(coupling)
            options = HardwareOptions(
                hardware=path,
                port=bus.port,
                seconds=SECONDS,
                walk=ConstantCommand(WalkCommand(0.1), start_s=1.0),
                report=tmp_path / "report.json",
            )
            said: list[str] = []
            result = run_on_hardware(options, say=said.append, extra_observers=(watch,))
    truth = sim.truth()
    assert result.outcome is Outcome.COMPLETED, result.message
    assert coupling.released_s is not None  # held up until its servos stood it, then let go
    # Walking has no early fall detection of the controller's own: the run says so, the IMU guard stays.
    assert any(m.startswith("controller fall stop: off") for m in said), said
    assert result.limit_violations == 0
    assert watch.max_tilt_rad < math.radians(45.0)
    assert truth.trunk_pos_m[2] > 0.6 * sim.nominal_trunk_height_m
    # Walked: 5 s at 0.1 m/s is about 0.5 m; the coupled path lags more than the simulator alone.
    assert float(truth.com_pos_m[0]) - start_x > 0.2
