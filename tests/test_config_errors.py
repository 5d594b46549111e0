"""Each kind of config mistake gives a one-line error naming file, key, value and what is allowed."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import REPO

from robot_idle.app.settings import BehaviourSettings, load_settings
from robot_idle.bus.hardware_file import load_hardware, schema_problems
from robot_idle.config.loader import load_yaml_model, read_yaml
from robot_idle.errors import ConfigError, ModelError
from robot_idle.pipeline.gestures.moods import Mood
from robot_idle.robot.model import RobotModel
from robot_idle.robot.validate import load_robot

ROBOT_YAML = (REPO / "sim" / "default" / "robot.yaml").read_text()
BEHAVIOUR_YAML = (REPO / "configs" / "behaviour.yaml").read_text()


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def one_line(exc: pytest.ExceptionInfo[BaseException]) -> str:
    text = str(exc.value)
    assert "\n" not in text
    return text


def test_shipped_settings_load() -> None:
    settings = load_settings()
    assert settings.loop.rate_hz == 100.0


def test_unknown_key_lists_valid_keys(tmp_path: Path) -> None:
    path = write(tmp_path, "b.yaml", "loop:\n  rate_hz: 100\n  ratehz: 3\n")
    with pytest.raises(ConfigError) as exc:
        load_settings(path)
    text = one_line(exc)
    assert str(path) in text and "loop.ratehz" in text and "rate_hz" in text


def test_out_of_range_value_names_value_and_bound(tmp_path: Path) -> None:
    path = write(tmp_path, "b.yaml", "safety:\n  speed_scale: 1.5\n")
    with pytest.raises(ConfigError) as exc:
        load_settings(path)
    text = one_line(exc)
    assert "safety.speed_scale" in text and "1.5" in text and "less than or equal to 1" in text


@pytest.mark.parametrize("value", [".nan", ".inf", "-.inf"])
def test_a_nan_or_infinity_is_named_as_such_not_by_a_bound(tmp_path: Path, value: str) -> None:
    # NaN passes no range check: it used to read "must be less than or equal to 1", the bound it is not under.
    path = write(tmp_path, "b.yaml", f"safety:\n  speed_scale: {value}\n")
    with pytest.raises(ConfigError) as exc:
        load_settings(path)
    text = one_line(exc)
    assert str(path) in text and "safety.speed_scale" in text and "must be a finite number" in text, text


def edited(tmp_path: Path, source: Path, old: str, new: str) -> Path:
    """A copy of the shipped ``source`` with ``old`` (which must be in it) replaced once by ``new``."""
    text = source.read_text()
    assert old in text, old
    return write(tmp_path, source.name, text.replace(old, new, 1))


@pytest.mark.parametrize(
    ("old", "new", "said"),
    [
        ("rate_hz: 100.0", "rate_hz: true", "loop.rate_hz: bad value True: must be a number"),
        ("rate_hz: 100.0", 'rate_hz: "1e9"', "loop.rate_hz: bad value '1e9': must be a number"),
        ("speed_scale: 0.9", 'speed_scale: "0.9"', "safety.speed_scale: bad value '0.9': must be a number"),
        ("command_latency_ticks: 1", "command_latency_ticks: false", "sim.command_latency_ticks: bad value False:"),
    ],
)
def test_a_bool_or_a_string_is_no_number_in_behaviour_settings(tmp_path: Path, old: str, new: str, said: str) -> None:
    # pydantic's lax mode read true as 1.0 (a 1 Hz loop that ran) and "0.9" as 0.9.
    path = edited(tmp_path, REPO / "configs" / "behaviour.yaml", old, new)
    with pytest.raises(ConfigError) as exc:
        load_settings(path)
    assert one_line(exc).startswith(f"{path}: {said}"), exc.value


def test_an_int_where_a_float_goes_is_still_a_number(tmp_path: Path) -> None:
    path = edited(tmp_path, REPO / "configs" / "behaviour.yaml", "rate_hz: 100.0", "rate_hz: 50")
    assert load_settings(path).loop.rate_hz == 50.0


def test_a_number_written_with_an_exponent_is_a_number(tmp_path: Path) -> None:
    # YAML 1.1 (PyYAML) reads 5e-05 as text, and the number check refused it: docs/config.md prints that default so.
    path = edited(
        tmp_path, REPO / "configs" / "behaviour.yaml", "position_tolerance_m: 0.00005", "position_tolerance_m: 5e-05"
    )
    assert load_settings(path).ik.position_tolerance_m == 5e-05
    path = edited(tmp_path, REPO / "configs" / "behaviour.yaml", "rate_hz: 100.0", "rate_hz: 1E2")
    assert load_settings(path).loop.rate_hz == 100.0
    path = edited(tmp_path, REPO / "configs" / "behaviour.yaml", "rate_hz: 100.0", 'rate_hz: "1e2"')
    with pytest.raises(ConfigError, match="must be a number"):  # quoted, it is still text
        load_settings(path)


def test_a_string_is_no_number_in_a_mood_list(tmp_path: Path) -> None:
    path = edited(
        tmp_path, REPO / "configs" / "moods" / "calm.yaml", "[0.004, 0.0035, 0.0005]", '[0.004, "0.0035", 0.0005]'
    )
    with pytest.raises(ConfigError) as exc:
        load_yaml_model(path, Mood)
    assert one_line(exc) == f"{path}: pelvis_sway.amplitude_xyz_m[1]: bad value '0.0035': must be a number"


@pytest.mark.parametrize(
    ("values", "said"),
    [("[0.004, 0.0035]", "expected 3 values, got 2"), ("[0.004, 0.0035, 0.0005, 0.001]", "expected 3 values, got 4")],
)
def test_a_list_of_the_wrong_length_is_named_as_such(tmp_path: Path, values: str, said: str) -> None:
    # Too short, it read "pelvis_sway.amplitude_xyz_m[2]: required key is missing".
    path = edited(tmp_path, REPO / "configs" / "moods" / "calm.yaml", "[0.004, 0.0035, 0.0005]", values)
    with pytest.raises(ConfigError) as exc:
        load_yaml_model(path, Mood)
    assert one_line(exc) == f"{path}: pelvis_sway.amplitude_xyz_m: {said}"


def test_limits_of_one_value_are_named_as_such(tmp_path: Path) -> None:
    path = edited(
        tmp_path,
        REPO / "sim" / "default" / "robot.yaml",
        "l_knee:           {servo: XM430-W350}",
        "l_knee: {servo: XM430-W350, limits_rad: [0.1]}",
    )
    with pytest.raises(ConfigError) as exc:
        load_robot(path)
    assert "joints.l_knee.limits_rad: expected 2 values, got 1;" in one_line(exc), exc.value


@pytest.mark.parametrize(
    ("old", "new", "said"),
    [
        ("baud_bps: 1000000", 'baud_bps: "1000000"', "bus.baud_bps: bad value '1000000': must be an integer"),
        ("direction: 1,", "direction: true,", "direction: bad value True: must be one of: 1, -1"),
    ],
)
def test_a_bool_or_a_string_is_no_number_in_a_hardware_file(tmp_path: Path, old: str, new: str, said: str) -> None:
    path = edited(tmp_path, REPO / "hardware" / "default_feetech.yaml", old, new)
    with pytest.raises(ConfigError) as exc:
        load_hardware(path)
    assert said in one_line(exc) and str(path) in str(exc.value), exc.value


def test_a_refused_number_hides_no_other_problem_of_its_section(tmp_path: Path) -> None:
    # check lists every problem: the bus section's unknown key is named beside its quoted number.
    path = edited(tmp_path, REPO / "hardware" / "default_feetech.yaml", "baud_bps: 1000000", 'baud_bps: "1000000"')
    path.write_text(path.read_text().replace("  vendor: feetech", "  vendr: feetech", 1))
    said = {(error.key, error.message.split(";")[0]) for error in schema_problems(str(path), read_yaml(path))}
    assert said == {
        ("bus.vendr", "unknown key"),
        ("bus.vendor", "required key is missing"),
        ("bus.baud_bps", "bad value '1000000': must be an integer"),
    }, said


@pytest.mark.parametrize(
    ("old", "new", "said"),
    [
        ("l_knee: 0.70", 'l_knee: "0.70"', "stance_rad.l_knee: bad value '0.70': must be a number"),
        (
            "l_knee:           {servo: XM430-W350}",
            "l_knee: {servo: XM430-W350, limits_rad: [0.1, true]}",
            "joints.l_knee.limits_rad[1]: bad value True: must be a number",
        ),
    ],
)
def test_a_bool_or_a_string_is_no_number_in_a_robot_description(tmp_path: Path, old: str, new: str, said: str) -> None:
    path = edited(tmp_path, REPO / "sim" / "default" / "robot.yaml", old, new)
    with pytest.raises(ConfigError) as exc:
        load_robot(path)
    assert said in one_line(exc), exc.value


def test_wrong_type(tmp_path: Path) -> None:
    path = write(tmp_path, "b.yaml", "loop:\n  rate_hz: fast\n")
    with pytest.raises(ConfigError) as exc:
        load_settings(path)
    assert "loop.rate_hz" in one_line(exc) and "'fast'" in str(exc.value)


def test_bad_yaml_syntax_gives_line(tmp_path: Path) -> None:
    path = write(tmp_path, "b.yaml", "loop: [1\n")
    with pytest.raises(ConfigError) as exc:
        load_settings(path)
    assert "invalid YAML at line" in one_line(exc)


def test_unsafe_yaml_is_refused(tmp_path: Path) -> None:
    path = write(tmp_path, "b.yaml", "loop: !!python/object/apply:os.system ['true']\n")
    with pytest.raises(ConfigError) as exc:
        load_settings(path)
    assert "invalid YAML" in one_line(exc)


@pytest.mark.parametrize(
    ("file", "said"),
    [
        ("configs/moods/calm.yaml", "a mood file, not behaviour settings: give its name to --mood"),
        ("hardware/default_feetech.yaml", "a hardware file, not behaviour settings: give it to --hardware"),
        ("hardware/default_dynamixel.yaml", "a hardware file, not behaviour settings: give it to --hardware"),
        ("sim/default/robot.yaml", "a robot description, not behaviour settings: give it to --robot"),
        ("sim/tall/robot.yaml", "a robot description, not behaviour settings: give it to --robot"),
    ],
)
def test_a_file_of_another_kind_given_as_behaviour_settings_says_where_it_goes(file: str, said: str) -> None:
    # A hardware file read "safety.max_temperature_c: unknown key; ... (and 15 more problems)".
    path = REPO / file
    with pytest.raises(ConfigError) as exc:
        load_settings(path)
    assert one_line(exc).startswith(f"{path}: {said}"), exc.value


def test_empty_and_non_mapping_files(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="file is empty"):
        load_settings(write(tmp_path, "e.yaml", ""))
    with pytest.raises(ConfigError, match="expected a mapping"):
        load_yaml_model(write(tmp_path, "l.yaml", "- 1\n- 2\n"), BehaviourSettings)


def test_missing_file() -> None:
    with pytest.raises(ConfigError, match="file not found"):
        load_settings("/nonexistent/behaviour.yaml")


def test_robot_unknown_servo_is_named(tmp_path: Path) -> None:
    text = ROBOT_YAML.replace("l_knee:           {servo: XM430-W350}", "l_knee:           {servo: XM999}")
    path = write(tmp_path, "robot.yaml", text)
    with pytest.raises(ConfigError) as exc:
        load_robot(path)
    assert "l_knee" in one_line(exc) and "XM999" in str(exc.value) and "XL430-W250" in str(exc.value)


def test_robot_missing_section(tmp_path: Path) -> None:
    text = ROBOT_YAML.replace("trunk_body: pelvis", "")
    with pytest.raises(ConfigError) as exc:
        load_robot(write(tmp_path, "robot.yaml", text))
    assert "trunk_body" in one_line(exc) and "missing" in str(exc.value)


def test_robot_bad_limits(tmp_path: Path) -> None:
    text = ROBOT_YAML.replace(
        "l_knee:           {servo: XM430-W350}", "l_knee: {servo: XM430-W350, limits_rad: [1.0, 0.5]}"
    )
    with pytest.raises(ConfigError) as exc:
        load_robot(write(tmp_path, "robot.yaml", text))
    assert "joints.l_knee.limits_rad" in one_line(exc)


def _copy_robot(tmp_path: Path, text: str) -> Path:
    (tmp_path / "humanoid.xml").write_text((REPO / "sim" / "default" / "humanoid.xml").read_text())
    return write(tmp_path, "robot.yaml", text)


def test_missing_mjcf_site_named(tmp_path: Path) -> None:
    path = _copy_robot(tmp_path, ROBOT_YAML.replace("left_hand:  {site: l_hand}", "left_hand:  {site: l_palm}"))
    with pytest.raises(ModelError) as exc:
        RobotModel.load(path)
    assert "effectors.left_hand" in one_line(exc) and "l_palm" in str(exc.value)


def test_limits_outside_mjcf_range(tmp_path: Path) -> None:
    path = _copy_robot(
        tmp_path,
        ROBOT_YAML.replace(
            "l_knee:           {servo: XM430-W350}", "l_knee: {servo: XM430-W350, limits_rad: [0.0, 3.0]}"
        ),
    )
    with pytest.raises(ModelError, match="outside the MJCF joint range"):
        RobotModel.load(path)


def test_stance_outside_limits(tmp_path: Path) -> None:
    path = _copy_robot(tmp_path, ROBOT_YAML.replace("l_knee: 0.70", "l_knee: -0.5"))
    with pytest.raises(ModelError, match="stance_rad.l_knee"):
        RobotModel.load(path)


def test_robot_limits_override_mjcf(tmp_path: Path) -> None:
    path = _copy_robot(
        tmp_path,
        ROBOT_YAML.replace(
            "l_knee:           {servo: XM430-W350}", "l_knee: {servo: XM430-W350, limits_rad: [0.1, 1.5]}"
        ),
    )
    robot = RobotModel.load(path)
    i = robot.joint_index("l_knee")
    assert (robot.lower_rad[i], robot.upper_rad[i]) == (0.1, 1.5)


def test_unlimited_joint_needs_limits(tmp_path: Path) -> None:
    xml = (
        (REPO / "sim" / "default" / "humanoid.xml")
        .read_text()
        .replace(
            'name="head_pan" class="xl430" axis="0 0 1" range="-1.4 1.4"',
            'name="head_pan" class="xl430" axis="0 0 1" limited="false"',
        )
        # Without a ctrlrange either: an actuator's ctrlrange alone would give the limits.
        .replace('joint="head_pan" class="xl430" ctrlrange="-1.4 1.4"', 'joint="head_pan" class="xl430"')
    )
    (tmp_path / "humanoid.xml").write_text(xml)
    path = write(tmp_path, "robot.yaml", ROBOT_YAML)
    with pytest.raises(ModelError, match="head_pan: the MJCF joint is unlimited.*fix: give limits_rad"):
        RobotModel.load(path)
    fixed = write(
        tmp_path,
        "robot.yaml",
        ROBOT_YAML.replace(
            "head_pan:         {servo: XL430-W250}", "head_pan: {servo: XL430-W250, limits_rad: [-1.0, 1.0]}"
        ),
    )
    assert RobotModel.load(fixed).upper_rad[-2] == 1.0
