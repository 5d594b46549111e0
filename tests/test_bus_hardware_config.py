"""Hardware files: the shipped ones load; each kind of mistake gives its one-line ConfigError."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from bus_support import DYNAMIXEL_FILE, FEETECH_FILE

from robot_idle.app.hardware_factory import load_robot_for
from robot_idle.bus.hardware_file import load_hardware
from robot_idle.errors import ConfigError


@pytest.mark.parametrize("path", [DYNAMIXEL_FILE, FEETECH_FILE], ids=lambda p: p.name)
def test_shipped_files_map_every_joint_of_the_default_robot(path: Path, default_robot) -> None:
    hw = load_hardware(path)
    assert set(hw.joints) == set(default_robot.joint_names)
    assert len({j.id for j in hw.joints.values()}) == len(hw.joints)


def _broken(tmp_path: Path, edit) -> Path:
    data = yaml.safe_load(DYNAMIXEL_FILE.read_text())
    edit(data)
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _expect(tmp_path: Path, edit, key: str, *words: str) -> None:
    path = _broken(tmp_path, edit)
    with pytest.raises(ConfigError) as info:
        load_hardware(path)
    error = info.value
    message = str(error)
    assert "\n" not in message
    assert error.file == str(path)
    assert error.key == key, message
    for word in words:
        assert word in message, message


def test_unknown_key_is_rejected(tmp_path: Path) -> None:
    _expect(tmp_path, lambda d: d["bus"].update(baudrate=57600), "bus.baudrate", "unknown key")


def test_unknown_servo_model_lists_the_valid_ones(tmp_path: Path) -> None:
    _expect(
        tmp_path,
        lambda d: d["joints"]["l_knee"].update(model="XM999"),
        "joints.l_knee.model",
        "XM999",
        "XL430-W250",
        "XM430-W350",
        "XL330-M288",
    )


def test_model_of_another_protocol_is_rejected(tmp_path: Path) -> None:
    _expect(
        tmp_path,
        lambda d: d["joints"]["l_knee"].update(model="AX-12A"),
        "joints.l_knee.model",
        "AX-12A",
        "protocol 2.0",
    )


def test_duplicate_id_names_both_joints(tmp_path: Path) -> None:
    _expect(tmp_path, lambda d: d["joints"]["r_knee"].update(id=4), "joints.r_knee.id", "l_knee", "4")


def test_joint_without_servo_is_named(tmp_path: Path) -> None:
    _expect(tmp_path, lambda d: d["joints"].pop("head_tilt"), "joints", "head_tilt")


def test_joint_the_robot_does_not_have_is_named(tmp_path: Path) -> None:
    _expect(tmp_path, lambda d: d["joints"].update(tail={"id": 40, "model": "XL430-W250"}), "joints.tail", "tail")


def test_baud_rate_the_servos_cannot_do(tmp_path: Path) -> None:
    _expect(tmp_path, lambda d: d["bus"].update(baud_bps=250000), "bus.baud_bps", "250000", "1000000")


def test_derate_above_max_temperature(tmp_path: Path) -> None:
    _expect(
        tmp_path,
        lambda d: d["safety"].update(derate_temperature_c=80),
        "safety.derate_temperature_c",
        "80",
        "max_temperature_c",
    )


def test_direction_must_be_plus_or_minus_one(tmp_path: Path) -> None:
    _expect(tmp_path, lambda d: d["joints"]["l_knee"].update(direction=2), "joints.l_knee.direction", "2")


def test_feetech_bus_takes_no_protocol(tmp_path: Path) -> None:
    def edit(d):
        d["bus"].update(vendor="feetech")

    _expect(tmp_path, edit, "bus.protocol", "dynamixel only")


def test_rest_pose_names_an_unknown_joint(tmp_path: Path) -> None:
    _expect(tmp_path, lambda d: d["shutdown"]["rest_pose"].update(l_toe=0.1), "shutdown.rest_pose.l_toe", "l_toe")


def test_imu_kind_is_checked(tmp_path: Path) -> None:
    _expect(tmp_path, lambda d: d.update(imu={"kind": "bno055"}), "imu", "bno055")


# --- the servo on each joint: the description's model, or a declared substitute ---------------------


def test_model_other_than_the_descriptions_is_refused_with_the_fix(tmp_path: Path) -> None:
    # l_knee is an XM430-W350 in the robot description; an XL430-W250 speaks the same protocol.
    _expect(
        tmp_path,
        lambda d: d["joints"]["l_knee"].update(model="XL430-W250"),
        "joints.l_knee.model",
        "XL430-W250 is not the XM430-W350",
        "servo_substitutions: {XM430-W350: XL430-W250}",
    )


def _xm430_joints(data: dict) -> list[str]:
    return [joint for joint, spec in data["joints"].items() if spec["model"] == "XM430-W350"]


def _substitute_xl430_for_xm430(data: dict) -> None:
    data["servo_substitutions"] = {"XM430-W350": "XL430-W250"}
    for joint in _xm430_joints(data):
        data["joints"][joint]["model"] = "XL430-W250"


def test_declared_substitution_loads_and_its_speeds_reach_the_robot(tmp_path: Path, default_robot) -> None:
    path = _broken(tmp_path, _substitute_xl430_for_xm430)
    hw = load_hardware(path)
    robot = load_robot_for(hw, path)
    knee = robot.joint_index("l_knee")
    assert hw.joint_servos()["l_knee"] == "XL430-W250" and robot.servo_model("l_knee").name == "XL430-W250"
    assert default_robot.max_speed_rad_s[knee] == 4.8  # the description's XM430-W350...
    assert robot.max_speed_rad_s[knee] == 6.0  # ...the fitted XL430-W250's speed is the one used
    assert robot.description.joints["l_knee"].servo == "XM430-W350"  # the MJCF still stands for it


def test_substituted_joint_left_on_the_old_model_is_named(tmp_path: Path) -> None:
    def edit(d: dict) -> None:
        _substitute_xl430_for_xm430(d)
        d["joints"]["r_knee"]["model"] = "XM430-W350"

    _expect(tmp_path, edit, "joints.r_knee.model", "replaces XM430-W350 with XL430-W250", "fit XL430-W250 here")


def test_substitution_of_a_servo_the_robot_does_not_use_is_named(tmp_path: Path) -> None:
    _expect(
        tmp_path,
        lambda d: d.update(servo_substitutions={"XL330-M288": "XL430-W250"}),
        "servo_substitutions.XL330-M288",
        "names no XL330-M288",
        "remove the entry",
    )


def test_substitution_to_an_unknown_model_lists_the_known_ones(tmp_path: Path) -> None:
    _expect(
        tmp_path,
        lambda d: d.update(servo_substitutions={"XM430-W350": "XM999"}),
        "servo_substitutions.XM430-W350",
        "XM999",
        "STS3215",
    )


def test_a_baud_rate_the_sdk_cannot_open_is_rejected(tmp_path: Path) -> None:
    """1000001 bps is within a servo's 3 % tolerance of 1 Mbps, but the SDK opens the port at listed rates only."""
    _expect(tmp_path, lambda d: d["bus"].update(baud_bps=1_000_001), "bus.baud_bps", "1000001", "1000000")
