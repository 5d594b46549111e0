"""The whole real-robot code path against physics: 10 s of the full loop (controller, IK,
gestures) through the real SDK, a real pty and the emulated servos coupled to MuJoCo, with the
WitMotion IMU fed from the simulated trunk, the robot held up until its servos stand it (as on a
stand). The robot must stand, and no goal outside the
joint limits may reach a servo."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from bus_support import DYNAMIXEL_FILE, FEETECH_FILE, emulator_for, imu_board, load_for_tests, write_hardware

from robot_idle.app.run_hardware import HardwareOptions, run_on_hardware
from robot_idle.bus.bringup import Outcome
from robot_idle.emulator.coupling import SimCoupling, links_from_hardware
from robot_idle.emulator.start_hold import StartHold
from robot_idle.emulator.witmotion import WitMotionEmulator
from robot_idle.runtime.loop import TickRecord
from robot_idle.simulation.mujoco_backend import MujocoSim

pytestmark = pytest.mark.serial  # physics that must keep up with the wall clock: run alone (pyproject markers)

SECONDS = 10.0


class TiltWatch:
    """The simulated trunk's tilt each tick, from the coupling's latest physics state."""

    def __init__(self, coupling: SimCoupling) -> None:
        self.coupling = coupling
        self.max_tilt_rad = 0.0
        self.imu_ticks = 0

    def on_tick(self, record: TickRecord) -> None:
        imu = self.coupling.latest().imu
        _w, x, y, _z = imu.quat_wxyz
        up_z = 1.0 - 2.0 * (x * x + y * y)  # world z of the trunk's z axis
        self.max_tilt_rad = max(self.max_tilt_rad, math.acos(max(-1.0, min(1.0, up_z))))
        self.imu_ticks += record.measured.imu is not None


@pytest.mark.usefixtures("kernels_loaded")
@pytest.mark.parametrize("base", [DYNAMIXEL_FILE, FEETECH_FILE], ids=lambda p: p.name)
def test_full_loop_stands_through_the_bus(tmp_path, base, default_robot) -> None:
    hw = load_for_tests(base)
    sim = MujocoSim(default_robot)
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
                hardware=path, port=bus.port, seconds=SECONDS, behaviour="alive", report=tmp_path / "report.json"
            )
            result = run_on_hardware(options, say=lambda _m: None, extra_observers=(watch,))
        log = bus.write_log()
        channels = {spec.id: joint for joint, spec in hw.joints.items()}
    truth = sim.truth()

    assert result.outcome is Outcome.COMPLETED, result.message
    assert result.seconds >= SECONDS - 0.5 and result.ticks > 0
    assert watch.imu_ticks == result.ticks  # the IMU was read every tick
    assert watch.max_tilt_rad < math.radians(45.0)  # stood the whole run
    assert truth.trunk_pos_m[2] > 0.6 * sim.nominal_trunk_height_m
    assert result.limit_violations == 0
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
    assert checked >= result.ticks * len(units)
    # The report carries the controller's balance entry, as sim's does: no fall in quiet stance.
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["exit_status"] == 0 and report["strategies"]["step"] is True
    balance = report["balance"]
    assert balance == result.balance
    assert balance["fall_detected_s"] is None and balance["protective_pose"] is False
    assert balance["steps"] == len(balance["step_records"])
    assert np.isfinite(truth.trunk_pos_m).all()
