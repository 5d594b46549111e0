"""Servos behind gears: the IK and the limits work on the joint, the actuator is commanded in
servo radians, and every MJCF joint is either driven or declared passive."""

from __future__ import annotations

import shutil
from pathlib import Path

import mujoco
import numpy as np
import pytest
import yaml

from robot_idle.cli import main
from robot_idle.errors import ModelError
from robot_idle.pipeline.control.body_scale import BodyScale
from robot_idle.robot.model import RobotModel
from robot_idle.robot.validate import check_robot
from robot_idle.simulation.mujoco_backend import MujocoSim

ROBOTS = Path(__file__).resolve().parent / "data" / "robots"


@pytest.fixture(scope="module")
def geared(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("geared")
    shutil.copy(ROBOTS / "geared" / "robot.xml", folder / "robot.xml")
    assert main(["init", str(folder / "robot.xml")]) == 0
    return folder / "robot.yaml"


def test_geared_knee_limits_speed_and_resolution_are_the_joints(geared: Path) -> None:
    robot = RobotModel.load(geared)
    i = robot.joint_index("knee_l")
    assert robot.servo_matrix[i, i] == 2.0
    assert (robot.lower_rad[i], robot.upper_rad[i]) == pytest.approx((0.0, 2.2))  # ctrlrange 0..4.4 servo rad
    hip = robot.joint_index("hip_pitch_l")  # the same servo class, no gear
    assert robot.max_speed_rad_s[i] == pytest.approx(robot.max_speed_rad_s[hip] / 2)
    assert robot.encoder_step_rad[i] == pytest.approx(robot.encoder_step_rad[hip] / 2)


def test_servo_commanded_through_the_gear_holds_the_joint(geared: Path) -> None:
    sim = MujocoSim(RobotModel.load(geared))
    robot = sim.robot
    knee = robot.joint_index("knee_l")
    q = robot.stance_rad.copy()
    q[knee] += 0.2
    for k in range(100):  # 1 s of holding, with the backend's latency
        sim.write(q)
        sim.step_until((k + 1) * 0.01)
    assert sim.data.ctrl[robot.actuator_ids[knee]] == pytest.approx(2.0 * q[knee], abs=1e-3)  # servo radians
    assert sim.read().q_rad[knee] == pytest.approx(q[knee], abs=0.03)  # the joint went where it was sent
    assert np.all(np.isfinite(sim.data.qpos))


def test_every_mjcf_joint_is_listed_or_passive(geared: Path, tmp_path: Path) -> None:
    data = yaml.safe_load(geared.read_text())
    assert data["passive_joints"] == ["flag_hinge"]
    problems = check_robot(geared).problems
    assert problems == []
    del data["passive_joints"]
    data["mjcf"] = str(geared.parent / "robot.xml")
    forgot = tmp_path / "robot.yaml"
    forgot.write_text(yaml.safe_dump(data, sort_keys=False))
    problems = check_robot(forgot).problems
    assert [p.line() for p in problems] == [
        "joints: the MJCF joint 'flag_hinge' is neither listed under 'joints' nor under 'passive_joints'; "
        "fix: list it with its servo, or under passive_joints if no servo drives it"
    ]


def test_differential_waist_servo_matrix_and_commands(geared: Path) -> None:
    sim = MujocoSim(RobotModel.load(geared))
    robot = sim.robot
    p, y = robot.joint_index("waist_pitch"), robot.joint_index("waist_yaw")
    assert robot.servo_matrix[np.ix_([p, y], [p, y])] == pytest.approx(np.array([[1.0, 1.0], [1.0, -1.0]]))
    # Start-up pose consistent: the joints in the stance, the servos commanded to match them.
    assert sim.data.ctrl[robot.actuator_ids] == pytest.approx(robot.transmission.servo_of(robot.stance_rad))
    assert robot.joint_positions(sim.data) == pytest.approx(robot.stance_rad)
    # The pair shares its servos' speed: both joints at full speed make one servo twice as fast.
    assert robot.max_speed_rad_s[p] == pytest.approx(robot.max_speed_rad_s[robot.joint_index("shoulder_l")] / 2)
    q = robot.stance_rad.copy()
    q[p], q[y] = 0.1, 0.3
    for k in range(100):
        sim.write(q)
        sim.step_until((k + 1) * 0.01)
    a, b = robot.actuator_ids[p], robot.actuator_ids[y]
    assert (sim.data.ctrl[a], sim.data.ctrl[b]) == pytest.approx((0.4, -0.2), abs=1e-3)  # pitch + yaw, pitch - yaw
    measured = sim.read().q_rad
    assert (measured[p], measured[y]) == pytest.approx((0.1, 0.3), abs=0.03)


def _variant(geared: Path, tmp_path: Path, xml_edit=lambda x: x, yaml_edit=lambda d: None) -> Path:  # type: ignore[no-untyped-def]
    (tmp_path / "robot.xml").write_text(xml_edit((geared.parent / "robot.xml").read_text()))
    data = yaml.safe_load(geared.read_text())
    yaml_edit(data)
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def test_joint_limits_must_keep_each_differential_servo_in_range(geared: Path, tmp_path: Path) -> None:
    narrow = _variant(geared, tmp_path, xml_edit=lambda x: x.replace('ctrlrange="-1.2 1.2"', 'ctrlrange="-1.0 1.0"'))
    problems = check_robot(narrow).problems
    lines = [p.line() for p in problems]
    assert lines[0].startswith(
        "joints.waist_pitch.limits_rad: within the limits of waist_pitch, waist_yaw its servo is commanded over "
        "[-1.1, 1.1], beyond its ctrlrange [-1, 1]; fix: narrow limits_rad of waist_pitch and waist_yaw"
    )
    assert len(lines) == 2  # both servos of the pair
    with pytest.raises(ModelError, match="waist_pitch.limits_rad: within the limits"):
        RobotModel.load(narrow)
    # Narrowing the joints' limits as the fix says makes it pass.
    fixed = _variant(
        geared,
        tmp_path,
        xml_edit=lambda x: x.replace('ctrlrange="-1.2 1.2"', 'ctrlrange="-1.0 1.0"'),
        yaml_edit=lambda d: d["joints"]["waist_yaw"].update(limits_rad=[-0.7, 0.7]),
    )
    assert check_robot(fixed).problems == []


def test_a_differential_with_one_joint_left_out(geared: Path, tmp_path: Path) -> None:
    path = _variant(geared, tmp_path, yaml_edit=lambda d: d["joints"].pop("waist_yaw"))
    lines = [p.line() for p in check_robot(path).problems]
    assert any("actuator's tendon also moves 'waist_yaw', which is not under 'joints'" in line for line in lines)
    assert any("the MJCF joint 'waist_yaw' is neither listed" in line for line in lines)


def test_linkages_are_read_from_the_mjcf_equalities(geared: Path) -> None:
    """Elbows and the neck tilt: each servo turns a horn joint the MJCF ties to the joint by a
    linear joint equality; init lists the kinematic joint (no line to write), the servo joint is
    neither listed nor passive, and the ratio and offset are the equality's."""
    data = yaml.safe_load(geared.read_text())
    assert {"elbow_l", "elbow_r", "neck_tilt"} <= set(data["joints"])
    assert not {"elbow_servo_l", "elbow_servo_r", "neck_tilt_servo"} & (
        set(data["joints"]) | set(data["passive_joints"])
    )
    assert "actuator" not in data["joints"]["neck_tilt"]  # the actuator is named like the joint
    robot = RobotModel.load(geared)
    elbow, tilt, pan = (robot.joint_index(n) for n in ("elbow_l", "neck_tilt", "neck_pan"))
    # elbow_servo = 1.5 elbow (joint1 = servo); neck_tilt = 0.05 + 0.5 servo (joint1 = joint), so servo = 2 tilt - 0.1
    assert robot.servo_matrix[elbow, elbow] == pytest.approx(1.5)
    assert robot.servo_matrix[tilt, tilt] == pytest.approx(2.0)
    assert robot.transmission.offset[tilt] == pytest.approx(-0.1)
    assert robot.transmission.offset[elbow] == 0.0
    # Limits: the joint range, and the servo's ctrlrange taken back through the linkage.
    assert (robot.lower_rad[tilt], robot.upper_rad[tilt]) == pytest.approx((-0.5, 0.8))  # ctrlrange -1.1..1.5
    assert robot.max_speed_rad_s[tilt] == pytest.approx(robot.max_speed_rad_s[pan] / 2)
    assert robot.max_speed_rad_s[elbow] == pytest.approx(robot.max_speed_rad_s[pan] / 1.5)


def test_servo_commanded_through_the_linkage_moves_the_joint(geared: Path) -> None:
    sim = MujocoSim(RobotModel.load(geared))
    robot, model, data = sim.robot, sim.model, sim.data
    tilt = robot.joint_index("neck_tilt")
    servo_joint = model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "neck_tilt_servo")]
    # Start-up pose consistent: the servo's joint placed where the equality puts it.
    assert data.qpos[servo_joint] == pytest.approx(2.0 * robot.stance_rad[tilt] - 0.1)
    assert data.ctrl[robot.actuator_ids[tilt]] == pytest.approx(2.0 * robot.stance_rad[tilt] - 0.1)
    q = robot.stance_rad.copy()
    q[tilt] = 0.4
    for k in range(100):
        sim.write(q)
        sim.step_until((k + 1) * 0.01)
    assert data.ctrl[robot.actuator_ids[tilt]] == pytest.approx(0.7, abs=1e-3)  # 2 x 0.4 - 0.1 servo radians
    assert sim.read().q_rad[tilt] == pytest.approx(0.4, abs=0.03)


def test_a_nonlinear_linkage_is_named_with_its_linear_fit(geared: Path, tmp_path: Path) -> None:
    bent = _variant(
        geared, tmp_path, xml_edit=lambda x: x.replace('polycoef="0.05 0.5 0 0 0"', 'polycoef="0.05 0.5 0.1 0 0"')
    )
    lines = [p.line() for p in check_robot(bent).problems]
    assert lines == [
        "joints.neck_tilt.actuator: its servo drives it through equality 'neck_link', whose polycoef "
        '"0.05 0.5 0.1 0 0" is not linear (the stack commands a servo through a fixed ratio); fix: give the '
        'equality its straight-line fit polycoef="0.1175 0.56 0 0 0"'
    ]
    with pytest.raises(ModelError, match="equality 'neck_link', whose polycoef"):
        RobotModel.load(bent)
    # The fix as given passes (the tilt's drafted limits were the old linkage's: left to the MJCF).
    fixed = _variant(
        geared,
        tmp_path,
        xml_edit=lambda x: x.replace('polycoef="0.05 0.5 0 0 0"', 'polycoef="0.1175 0.56 0 0 0"'),
        yaml_edit=lambda d: d["joints"]["neck_tilt"].pop("limits_rad"),
    )
    assert check_robot(fixed).problems == []


def test_joint_stiffness_is_the_servos_through_the_gear(geared: Path) -> None:
    # What MuJoCo's actuator does to the joint, per radian of goal: g kp (g dq) = g^2 kp dq.
    robot = RobotModel.load(geared)
    model = robot.model
    data = mujoco.MjData(model)
    robot.set_joint_positions(data, robot.stance_rad)
    data.ctrl[robot.actuator_ids] = robot.transmission.servo_of(robot.stance_rad)
    knee = robot.joint_index("knee_l")
    dq = 0.01
    goal = robot.stance_rad.copy()
    goal[knee] += dq
    data.ctrl[robot.actuator_ids] = robot.transmission.servo_of(goal)
    mujoco.mj_forward(model, data)
    torque = float(data.qfrc_actuator[robot.dof_adr[knee]])
    assert robot.servo_kp_nm_per_rad[knee] == 5.0  # the MJCF's kp, at the servo's shaft
    assert robot.joint_stiffness_nm_per_rad[knee, knee] == pytest.approx(torque / dq, rel=1e-6)
    assert robot.joint_stiffness_nm_per_rad[knee, knee] == pytest.approx(20.0)


def test_the_servos_lag_is_the_joints_whatever_the_gear(geared: Path, tmp_path: Path) -> None:
    # geared is own_floor with its knees through a 2:1 gear at a quarter of the kp: the same joints, the same lag.
    shutil.copy(ROBOTS / "own_floor" / "robot.xml", tmp_path / "robot.xml")
    assert main(["init", str(tmp_path / "robot.xml")]) == 0
    direct = BodyScale.of(RobotModel.load(tmp_path / "robot.yaml"))
    through_gears = BodyScale.of(RobotModel.load(geared))
    assert through_gears.servo_lag_s == pytest.approx(direct.servo_lag_s, rel=1e-9)
