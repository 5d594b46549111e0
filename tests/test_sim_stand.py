"""The default robot in MuJoCo: placement, standing, pushes, sensing, record and report formats."""

from __future__ import annotations

import json
from pathlib import Path

import mujoco
import numpy as np
import pytest

from robot_idle.app.simulate import SimOptions, parse_push, run_simulation
from robot_idle.geometry.side import Side
from robot_idle.robot.model import RobotModel
from robot_idle.simulation.mujoco_backend import MujocoSim, Push, SimSettings
from robot_idle.simulation.scene import SteppedGround


def test_default_robot_proportions(default_robot: RobotModel) -> None:
    assert 18 <= default_robot.n_joints <= 24
    assert 2.0 <= default_robot.total_mass_kg <= 3.0
    sim = MujocoSim(default_robot)
    top = max(
        sim.data.geom_xpos[i][2] + sim.model.geom_size[i][2]
        for i in range(sim.model.ngeom)
        if sim.model.geom_bodyid[i] > 0
    )
    assert 0.35 <= top <= 0.50


def test_placed_with_feet_flat_on_the_ground(default_robot: RobotModel) -> None:
    sim = MujocoSim(default_robot)
    for side in Side:
        pos, rot = sim.robot.feet[side].frame.pose(sim.data)
        assert abs(pos[2]) < 1e-6
        assert rot[2, 2] > 0.9999  # sole level


def test_placement_on_uneven_ground_rests_on_the_tiles(default_robot: RobotModel) -> None:
    terrain = SteppedGround(seed=3, clear_radius_m=0.0)
    sim = MujocoSim(default_robot, terrain)
    clearances = []
    for side in Side:
        foot = sim.robot.feet[side]
        pos, rot = foot.frame.pose(sim.data)
        for sx in (-0.5, 0.5):
            for sy in (-0.5, 0.5):
                c = pos + rot @ np.array([sx * foot.length_m, sy * foot.width_m, 0.0])
                clearances.append(c[2] - terrain.height_at(c[0], c[1]))
    assert abs(min(clearances)) < 1e-6  # resting on the ground, nowhere below it
    assert max(clearances) < terrain.max_step_m + 1e-6


def test_stands_60_s_in_nominal_stance() -> None:
    outcome = run_simulation(SimOptions(seconds=60.0, behaviour="hold"))
    r = outcome.report
    assert not r.fell
    assert r.max_stance_slip_mm < 2.0
    assert r.limit_violations == 0 and r.nan_events == 0
    assert r.ticks == 6000


def test_push_visibly_moves_the_trunk(default_robot: RobotModel) -> None:
    def trunk_travel(pushes: tuple[Push, ...]) -> float:
        sim = MujocoSim(default_robot, settings=SimSettings(command_latency_ticks=0))
        for p in pushes:
            sim.schedule_push(p)
        start = sim.truth().trunk_pos_m.copy()
        peak = 0.0
        for k in range(100):
            sim.write(sim.robot.stance_rad)
            sim.clock.sleep_until((k + 1) * 0.01)
            peak = max(peak, float(np.linalg.norm(sim.truth().trunk_pos_m[:2] - start[:2])))
        return peak

    still = trunk_travel(())
    pushed = trunk_travel((Push(t_s=0.2, direction_deg=90.0, impulse_ns=1.2),))
    assert still < 0.002 and pushed > 0.01


def test_push_direction_is_relative_to_heading(default_robot: RobotModel) -> None:
    sim = MujocoSim(default_robot, settings=SimSettings(command_latency_ticks=0))
    sim.schedule_push(Push(t_s=0.0, direction_deg=90.0, impulse_ns=0.5))
    sim.write(sim.robot.stance_rad)
    sim.clock.sleep_until(0.1)
    v = sim.truth().com_vel_m_s
    assert v[1] > 0.02 and abs(v[0]) < 0.3 * v[1]  # 90 deg = the robot's left (+y at yaw 0)


def test_read_is_what_hardware_senses(default_robot: RobotModel) -> None:
    sim = MujocoSim(default_robot)
    for k in range(50):  # settle onto the ground (placed just touching, it starts in free fall)
        sim.write(sim.robot.stance_rad)
        sim.clock.sleep_until((k + 1) * 0.01)
    m = sim.read()
    step = sim.robot.encoder_step_rad
    assert m.q_rad.shape == (default_robot.n_joints,)
    assert np.allclose(np.round(m.q_rad / step) * step, m.q_rad)  # encoder steps
    assert m.imu is not None and abs(np.linalg.norm(m.imu.quat_wxyz) - 1.0) < 1e-9
    assert 9.0 < m.imu.acc_m_s2[2] < 10.6  # still and level: +g on z


def test_command_latency_in_ticks(default_robot: RobotModel) -> None:
    sim = MujocoSim(default_robot, settings=SimSettings(command_latency_ticks=2))
    target = sim.robot.stance_rad.copy()
    target[-1] = 0.3
    aid = sim.robot.actuator_ids[-1]
    sim.write(target)
    assert sim.data.ctrl[aid] == 0.0
    sim.write(target)
    assert sim.data.ctrl[aid] == 0.0
    sim.write(target)
    assert abs(sim.data.ctrl[aid] - 0.3) < 1e-3


def test_parse_push() -> None:
    p = parse_push("t=1.5,dir=90,impulse=0.8")
    assert (p.t_s, p.direction_deg, p.impulse_ns, p.duration_s) == (1.5, 90.0, 0.8, 0.1)


def test_record_and_report_formats(tmp_path: Path) -> None:
    options = SimOptions(
        seconds=1.0, record=tmp_path / "run.npz", report=tmp_path / "run.json", pushes=(Push(0.5, 45.0, 0.3),)
    )
    outcome = run_simulation(options)
    data = np.load(tmp_path / "run.npz")
    for key in ("t", "qpos", "ctrl", "joint_names", "actuator_names", "model_path"):
        assert key in data.files
    model = mujoco.MjModel.from_xml_path(str(data["model_path"]))
    assert data["qpos"].shape == (100, model.nq) and data["ctrl"].shape == (100, model.nu)
    assert list(data["joint_names"]) == list(outcome.sim.robot.joint_names)
    # The record replays: the saved qpos reproduces the same body poses in the saved model.
    d = mujoco.MjData(model)
    d.qpos[:] = data["qpos"][-1]
    mujoco.mj_kinematics(model, d)
    assert np.allclose(d.xpos, outcome.sim.data.xpos, atol=1e-3)
    report = json.loads((tmp_path / "run.json").read_text())
    for key in (
        "robot",
        "model_path",
        "seconds",
        "ticks",
        "fell",
        "fall_time",
        "min_trunk_height_m",
        "max_stance_slip_mm",
        "limit_violations",
        "nan_events",
        "tick_us",
        "overruns",
    ):
        assert key in report
    assert set(report["tick_us"]) == {"p50", "p99", "max"}
    assert report["ticks"] == 100 and report["fell"] is False and report["model_path"] == str(data["model_path"])


def test_a_hard_push_is_reported_as_a_fall() -> None:
    outcome = run_simulation(SimOptions(seconds=2.0, behaviour="hold", pushes=(Push(0.2, 0.0, 6.0),)))
    assert outcome.report.fell and 0.2 < outcome.report.fall_time < 2.0


@pytest.mark.parametrize("terrain", ["uneven"])
def test_stands_on_uneven_ground(terrain: str) -> None:
    outcome = run_simulation(SimOptions(seconds=3.0, terrain=terrain, behaviour="hold"))
    assert not outcome.report.fell


def test_an_outside_force_like_the_viewers_drag_is_not_overwritten(default_robot: RobotModel) -> None:
    """The viewer's mouse perturbation writes xfrc_applied; the backend must leave it alone between pushes."""
    from robot_idle.runtime.behaviour import HoldStance
    from robot_idle.runtime.loop import Loop
    from robot_idle.runtime.safety import SafetyFilter

    sim = MujocoSim(default_robot)
    sim.schedule_push(Push(0.05, 0.0, 0.01))  # a push that starts and ends before the drag
    loop = Loop(
        sim,
        HoldStance(sim.robot),
        SafetyFilter(sim.robot.lower_rad, sim.robot.upper_rad, sim.robot.max_speed_rad_s, 0.02),
        100.0,
    )
    loop.run(0.3)
    start = sim.truth().trunk_pos_m.copy()

    class Drag:
        def on_tick(self, tick: object) -> None:
            sim.data.xfrc_applied[sim.robot.trunk_body_id, :3] = [0.0, 6.0, 0.0]  # as mjv_applyPerturbForce does

    loop.observers.append(Drag())
    loop.run(0.3)
    assert sim.truth().trunk_pos_m[1] - start[1] > 0.005
