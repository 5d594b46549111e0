"""Walking on the real-robot code path: 5 s of `robot-idle run --walk` in its own process, as a user
runs it, through the real SDK, a real pty and the emulated servos coupled to MuJoCo (in this process),
with the IMU fed from the simulated trunk. The robot must walk (steps taken, trunk moved forward) and
stay up, and no goal outside the limits may reach a servo. The robot is held up until its servos stand
it, as on a stand. A run in which the host stopped everything for longer than the servos' bus watchdog
(bus_support.host_spoiled_run) is judged on what the host cannot spoil (its end, limits, rest), and
says so in a warning.

The controller has a process (and an interpreter lock) of its own, as on a robot: sharing one with a
500 Hz physics, the bus and the IMU emulators, its ticks came late on a busy two-core host (half its
slots skipped in some runs) and the robot fell now and then on the host's load, not on the code."""

from __future__ import annotations

import math
import warnings

import pytest
from bus_support import (
    DYNAMIXEL_FILE,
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

SECONDS = 6.0


def test_walks_5_s_through_the_bus(tmp_path, default_robot) -> None:
    base = DYNAMIXEL_FILE
    hw = load_for_tests(base)
    sim = MujocoSim(default_robot)
    start_x = float(sim.truth().com_pos_m[0])
    with coupled_rig(hw, base, sim, StartHold.for_sim(sim)) as (bus, coupling, imu, tilt):
        path = hardware_with_imu(tmp_path, base, imu)
        said, status, result = run_in_own_process(
            path, bus.port, tmp_path / "report.json", "--seconds", str(SECONDS), "--walk", "0.1,0,0"
        )
        coupling.raise_if_failed()
        off = torque_off_at(bus)
    truth = sim.truth()
    # Whatever the host did: the run ends as it should, inside the limits, at rest.
    assert status in (Outcome.COMPLETED, Outcome.FELL) and result["exit_status"] == status, said
    assert result["limit_violations"] == 0 and result["rested"], said
    assert result["behaviour"] == "walk", result["behaviour"]  # what ran, not --behaviour's default (alive)
    # The range its commands were clipped to, as `sim` reports it: the gait's own (sim/default has no walk_range).
    assert result["walking_range"]["measured"] is False and result["walking_range"]["forward_m_s"] > 0.1, result
    assert coupling.released_s is not None  # held up until its servos stood it, then let go
    # The walk stands on the balance controller, whose early fall detection stops a fall; walking has none of
    # its own: the run says so, the IMU guard stays.
    assert "controller fall stop: standing only" in said, said
    excuse = host_spoiled_run(result, coupling, hw)
    if excuse is not None:  # the host spoiled the run: the walk is not judged, and it says so
        warnings.warn(f"walk not judged: {excuse}", stacklevel=1)
        return
    # What the host gave the run, for a failure's message.
    host = (
        f"{result['ticks']} ticks of {result['ticks'] + result['skipped_slots']} slots, a tick "
        f"{result['tick_us']['p50'] / 1000:.1f} ms for {result['cpu_us_per_tick'] / 1000:.1f} ms of CPU (median), "
        f"watchdog lapses {result['bus']['watchdog_lapses']}, feeds {result['bus']['watchdog_feeds']}, "
        f"emulator {coupling.stats()}"
    )
    assert status == Outcome.COMPLETED and result["outcome"] == "completed", said
    assert tilt.max_rad(until_wall_s=off) < math.radians(45.0), (tilt.max_rad(until_wall_s=off), host, said)
    assert truth.trunk_pos_m[2] > 0.6 * sim.nominal_trunk_height_m, host
    # Walked: 5 s at 0.1 m/s is about 0.5 m; the coupled path lags more than the simulator alone.
    assert float(truth.com_pos_m[0]) - start_x > 0.2, host
