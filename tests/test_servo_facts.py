"""One source per servo fact: the catalogue's speed, encoder and torque reach every consumer.

The robot description names a catalogue model per joint; a hardware file fits that model or
declares a substitute; the MJCF's actuators must simulate the described servo. These tests
run the real loaders, the real run assembly and the real ``check`` command.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from bus_support import DYNAMIXEL_FILE, FEETECH_FILE
from conftest import REPO

from robot_idle.app.run_hardware import HardwareOptions, assemble
from robot_idle.app.settings import load_settings
from robot_idle.bus.bringup import move_duration_s
from robot_idle.cli import main
from robot_idle.errors import ConfigError, ModelError
from robot_idle.robot.actuator_check import FORCE_TOLERANCE, actuator_findings
from robot_idle.robot.description import shipped_robot_names
from robot_idle.robot.model import RobotModel
from robot_idle.robot.validate import compile_robot, load_robot
from robot_idle.servos.catalogue import servo_model

DT_S = 0.01


@pytest.mark.parametrize("name", shipped_robot_names())
def test_robot_speeds_and_encoders_are_the_catalogues(name: str) -> None:
    robot = RobotModel.load(name)
    for i, joint in enumerate(robot.joint_names):
        servo = servo_model(robot.description.joints[joint].servo)
        assert robot.max_speed_rad_s[i] == servo.no_load_speed_rad_s, joint
        assert robot.encoder_step_rad[i] == servo.rad_per_tick, joint


def test_default_robot_keeps_its_simulated_speeds(default_robot) -> None:
    # The figures the description carried before the catalogue became their source: unchanged.
    by_servo = {"XL430-W250": 6.0, "XM430-W350": 4.8}
    for i, joint in enumerate(default_robot.joint_names):
        assert default_robot.max_speed_rad_s[i] == by_servo[default_robot.description.joints[joint].servo]
    assert np.all(default_robot.encoder_step_rad == 2.0 * np.pi / 4096)


@pytest.mark.parametrize("name", shipped_robot_names())
def test_shipped_mjcf_actuators_agree_with_the_catalogue(name: str) -> None:
    description, path = load_robot(name)
    assert actuator_findings(description, compile_robot(path, description)) == []


def test_a_description_with_its_own_servo_figures_is_refused(tmp_path: Path) -> None:
    text = (REPO / "sim" / "default" / "robot.yaml").read_text()
    old_style = text.replace(
        "joints:\n",
        "servos:\n  XL430-W250: {stall_torque_nm: 1.4, no_load_speed_rad_s: 9.0, resolution_steps_per_rev: 4096}\n"
        "joints:\n",
        1,
    )
    path = tmp_path / "robot.yaml"
    path.write_text(old_style)
    with pytest.raises(ConfigError) as info:
        load_robot(path)
    assert info.value.key == "servos" and "\n" not in str(info.value)
    assert "catalogue" in info.value.message and "delete this section" in info.value.message


# --- which servo is on each joint of a hardware run -----------------------------------------------


def _parts(hardware: Path, behaviour: str = "alive"):
    return assemble(HardwareOptions(hardware=hardware, imu_off=True, behaviour=behaviour), say=lambda _m: None)


def test_feetech_file_gives_sts3215_speeds_to_ik_safety_filter_and_bringup() -> None:
    sts = servo_model("STS3215").no_load_speed_rad_s
    assert sts == 4.72
    settings = load_settings(None)
    parts = _parts(FEETECH_FILE)
    n = parts.robot.n_joints
    assert np.all(parts.robot.max_speed_rad_s == sts)
    assert parts.behaviour.ik.speed_cap_rad_s == pytest.approx(np.full(n, sts * settings.ik.speed_cap_scale))
    assert parts.safety.max_speed_rad_s == pytest.approx(np.full(n, sts * settings.safety.speed_scale))
    assert parts.bringup.max_speed_rad_s == pytest.approx(np.full(n, sts))
    # The safety filter's per-tick travel, as it filters: a target at each joint's farther limit
    # (at least half the range away) moves every joint by one tick's worth of the servo's speed.
    safety = parts.safety
    safety.reset(parts.robot.stance_rad)
    before = safety.last_rad
    middle = 0.5 * (safety.lower_rad + safety.upper_rad)
    farther = np.where(before < middle, safety.upper_rad, safety.lower_rad)
    travel = np.abs(safety.filter(farther, DT_S).q_rad - before)
    assert travel == pytest.approx(np.full(n, sts * settings.safety.speed_scale * DT_S))


def test_dynamixel_file_keeps_each_joints_own_servo_speed(default_robot) -> None:
    settings = load_settings(None)
    parts = _parts(DYNAMIXEL_FILE, behaviour="hold")
    assert parts.robot.max_speed_rad_s == pytest.approx(default_robot.max_speed_rad_s)
    assert parts.safety.max_speed_rad_s == pytest.approx(default_robot.max_speed_rad_s * settings.safety.speed_scale)
    knee, head = default_robot.joint_index("l_knee"), default_robot.joint_index("head_pan")
    assert (parts.bringup.max_speed_rad_s[knee], parts.bringup.max_speed_rad_s[head]) == (4.8, 6.0)


def test_bringup_moves_are_timed_by_the_fitted_servo() -> None:
    parts = _parts(FEETECH_FILE, behaviour="hold")
    start = parts.robot.stance_rad.copy()
    start[parts.robot.joint_index("head_pan")] += 1.0
    fitted = move_duration_s(start, parts.robot.stance_rad, 0.05, parts.bringup.max_speed_rad_s, 1.0)
    described = move_duration_s(start, parts.robot.stance_rad, 0.05, RobotModel.load("default").max_speed_rad_s, 1.0)
    assert fitted == pytest.approx(described * 6.0 / 4.72)  # the head's XL430 would have moved it sooner


def test_a_fitted_servo_holds_its_joint_with_its_own_stiffness() -> None:
    # The MJCF's kp models the described XM430 (21.1 N m/rad); a hardware file that fits an XL430 on the knee gets
    # the XL430's 8.0 in every stiffness figure (lag, hips, load offset); one with no stiffness in the catalogue
    # (STS3215) keeps the MJCF's.
    described = RobotModel.load("default")
    knee = described.joint_index("l_knee")
    assert described.servo_kp_nm_per_rad[knee] == 21.1
    weaker = RobotModel.load("default", fitted_servos={"l_knee": "XL430-W250"})
    assert weaker.servo_kp_nm_per_rad[knee] == 8.0
    assert weaker.joint_stiffness_nm_per_rad[knee, knee] == 8.0
    assert RobotModel.load("default", fitted_servos={"l_knee": "STS3215"}).servo_kp_nm_per_rad[knee] == 21.1
    others = np.arange(described.n_joints) != knee
    assert np.array_equal(weaker.servo_kp_nm_per_rad[others], described.servo_kp_nm_per_rad[others])


# --- check: every disagreement at once, in words ------------------------------------------------------


def _robot_copy(tmp_path: Path, xml_edit=lambda xml: xml) -> Path:
    xml = (REPO / "sim" / "default" / "humanoid.xml").read_text()
    (tmp_path / "humanoid.xml").write_text(xml_edit(xml))
    path = tmp_path / "robot.yaml"
    path.write_text((REPO / "sim" / "default" / "robot.yaml").read_text())
    return path


def _knee_forcerange(value: float):
    line = '<position name="l_knee" joint="l_knee" class="xm430" ctrlrange="0 2.2"/>'

    def edit(xml: str) -> str:
        assert line in xml
        return xml.replace(line, line.replace("/>", f' forcerange="-{value} {value}"/>'))

    return edit


def test_check_names_an_actuator_whose_forcerange_is_not_the_servos(tmp_path: Path, capsys) -> None:
    path = _robot_copy(tmp_path)
    assert main(["check", str(path)]) == 0  # the copy itself is fine: the failure below is the edit's
    capsys.readouterr()
    path = _robot_copy(tmp_path, _knee_forcerange(2.0))
    assert main(["check", str(path)]) == 2
    out = capsys.readouterr().out
    line = next(line for line in out.splitlines() if "'l_knee'" in line)
    assert "forcerange [-2, 2]" in line and "XM430-W350" in line and "4.1 N m" in line and '"-4.1 4.1"' in line
    with pytest.raises(ModelError) as info:
        RobotModel.load(path)
    assert "'l_knee'" in str(info.value) and "\n" not in str(info.value)


def test_force_tolerance_is_what_the_check_applies(tmp_path: Path) -> None:
    stall = servo_model("XM430-W350").stall_torque_nm
    inside = round(stall * (1 + 0.8 * FORCE_TOLERANCE), 3)
    outside = round(stall * (1 + 1.2 * FORCE_TOLERANCE), 3)
    RobotModel.load(_robot_copy(tmp_path, _knee_forcerange(inside)))
    with pytest.raises(ModelError, match="forcerange"):
        RobotModel.load(_robot_copy(tmp_path, _knee_forcerange(outside)))


def test_check_lists_every_actuator_problem_and_warns_on_stiffness(tmp_path: Path, capsys) -> None:
    def edit(xml: str) -> str:
        xml = _knee_forcerange(9.0)(xml)
        xml = xml.replace(
            '<position name="head_tilt" joint="head_tilt" class="xl430" ctrlrange="-0.6 0.8"/>',
            '<position name="head_tilt" joint="head_tilt" class="xl430" ctrlrange="-0.6 0.5"/>',
        )
        return xml.replace(
            '<position name="l_elbow" joint="l_elbow" class="xl430" ctrlrange="-2.0 0.1"/>',
            '<position name="l_elbow" joint="l_elbow" class="xl430" ctrlrange="-2.0 0.1" kp="16"/>',
        )

    path = _robot_copy(tmp_path, edit)
    # A ctrlrange narrower than the joint's range narrows the joint's default limits (no problem);
    # explicit limits beyond it are one.
    assert main(["check", str(path)]) == 2
    out = capsys.readouterr().out
    assert "1 problem:" in out and "'l_knee'" in out and "head_tilt" not in out
    text = path.read_text().replace(
        "head_tilt:        {servo: XL430-W250}", "head_tilt: {servo: XL430-W250, limits_rad: [-0.6, 0.8]}"
    )
    path.write_text(text)
    assert main(["check", str(path)]) == 2
    out = capsys.readouterr().out
    assert "2 problems" in out
    assert "'l_knee'" in out and "joints.head_tilt.limits_rad" in out and "ctrlrange [-0.6, 0.5]" in out
    warning = next(line for line in out.splitlines() if "warning" in line)
    assert "'l_elbow'" in warning and "kp 16" in warning and "8 N m/rad" in warning


def test_check_reports_every_hardware_servo_that_is_not_the_descriptions(tmp_path: Path, capsys) -> None:
    text = FEETECH_FILE.read_text()
    assert "  XL430-W250: STS3215\n" in text
    undeclared = tmp_path / "hardware.yaml"
    undeclared.write_text(text.replace("  XL430-W250: STS3215\n", ""))
    assert main(["check", "default", "--hardware", str(FEETECH_FILE)]) == 0
    capsys.readouterr()
    assert main(["check", "default", "--hardware", str(undeclared)]) == 2
    out = capsys.readouterr().out
    default = RobotModel.load("default")
    xl430_joints = [j for j, s in default.description.joints.items() if s.servo == "XL430-W250"]
    assert f"{len(xl430_joints)} problems" in out
    for joint in xl430_joints:
        assert f"joints.{joint}.model: STS3215 is not the XL430-W250" in out
    assert "servo_substitutions: {XL430-W250: STS3215}" in out
