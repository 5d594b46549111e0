"""The moods' lengths are the robot's own: leg lengths, sole widths and arm lengths, turned into metres per robot.

A bigger robot sways, shifts its weight, shuffles and moves its hands farther, in proportion to
the size each motion is bounded by; the shipped figures give sim/default the metres it had when
they were metres; an old file with metres gets a one-line error naming the key that replaced it.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from conftest import MOOD_UNITS

from robot_idle.app.alive import body_units_for, gesture_limits_for
from robot_idle.errors import ConfigError
from robot_idle.pipeline.control.body_scale import BodyScale
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.gestures.body_units import BodyUnits, Length
from robot_idle.pipeline.gestures.gestures import Gestures, part_speeds
from robot_idle.pipeline.gestures.limits import GestureLimits
from robot_idle.pipeline.gestures.mood_vector import LAYOUT
from robot_idle.pipeline.gestures.moods import default_moods_dir, default_settings_file, load_mood_library
from robot_idle.pipeline.gestures.offsets import CHANNEL_NAMES
from robot_idle.robot.model import RobotModel

# sim/default's metres from when the moods were written in metres: the shipped figures keep them within 0.5 %.
DEFAULT_METRES = {
    "calm": {
        "breathing.pelvis_lift_m": 0.001,
        "breathing.hand_lift_m": 0.002,
        "pelvis_sway.amplitude_xyz_m[0]": 0.004,
        "pelvis_sway.amplitude_xyz_m[1]": 0.0035,
        "hand_sway.amplitude_xyz_m[0]": 0.01,
        "weight_shift.range_m": 0.01,
        "arm_poses.range_xyz_m[0]": 0.02,
        "shuffle.step_m": 0.008,
        "shuffle.lift_m": 0.005,
    },
    "tired": {"posture.pelvis_xyz_m[2]": -0.004, "posture.hands_xyz_m[0]": -0.004, "weight_shift.range_m": 0.012},
    "bored": {"weight_shift.range_m": 0.013, "arm_poses.range_xyz_m[0]": 0.035, "shuffle.step_m": 0.006},
    "curious": {"posture.pelvis_xyz_m[0]": 0.008, "posture.hands_xyz_m[0]": 0.015},
    "nervous": {"pelvis_sway.amplitude_xyz_m[2]": 0.0005, "breathing.hand_lift_m": 0.0012},
}
# Which size each length slot is in (the metre slot's name, the unit the mood gives it in).
SIZE_OF = {
    "breathing.pelvis_lift_m": Length.LEG,
    "breathing.hand_lift_m": Length.ARM,
    "pelvis_sway.amplitude_xyz_m": Length.LEG,
    "hand_sway.amplitude_xyz_m": Length.ARM,
    "weight_shift.range_m": Length.SOLE_WIDTH,
    "arm_poses.range_xyz_m": Length.ARM,
    "posture.pelvis_xyz_m": Length.LEG,
    "posture.hands_xyz_m": Length.ARM,
    "shuffle.step_m": Length.SOLE_WIDTH,
    "shuffle.lift_m": Length.LEG,
}


def _units(robot: RobotModel) -> BodyUnits:
    nominal = NominalBody.of(robot)
    return body_units_for(robot, nominal, gesture_limits_for(robot, nominal))


def test_the_units_are_the_robots_own_sizes(default_robot: RobotModel) -> None:
    units = _units(default_robot)
    body = BodyScale.of(default_robot)
    assert units.leg_m == body.leg_m and units.sole_width_m == body.sole_width_m
    left, right = gesture_limits_for(default_robot, NominalBody.of(default_robot)).shoulder_to_hand_m()
    assert units.arm_m == pytest.approx(0.5 * (np.linalg.norm(left) + np.linalg.norm(right)), rel=1e-12)


def test_a_bigger_robot_gets_bigger_amplitudes_in_proportion(default_robot: RobotModel) -> None:
    small, big = _units(default_robot), _units(RobotModel.load("tall"))
    ratios = {length: big.metres(length) / small.metres(length) for length in Length}
    assert min(ratios.values()) > 1.2  # the robots differ enough for the check to mean something
    assert len({round(r, 3) for r in ratios.values()}) == 3  # and each size by its own factor
    library = load_mood_library()
    for name in library.names:
        mood = library.get(name)
        a, b = LAYOUT.vector(mood, small), LAYOUT.vector(mood, big)
        for slot, length in SIZE_OF.items():
            for i in [i for i, n in enumerate(LAYOUT.names) if n.startswith(slot)]:
                if a[i] != 0.0:
                    assert b[i] / a[i] == pytest.approx(ratios[length], rel=1e-12), (name, LAYOUT.names[i])
        angles = [i for i, n in enumerate(LAYOUT.names) if n.endswith(("_rad", "_hz", "_s", "_per_min"))]
        assert np.array_equal(a[angles], b[angles]), name  # angles, times and rates are the same on any robot
    speeds_small = part_speeds(library.settings.blend_speed, small)
    speeds_big = part_speeds(library.settings.blend_speed, big)
    assert speeds_big["pelvis"] / speeds_small["pelvis"] == pytest.approx(ratios[Length.LEG], rel=1e-12)
    assert speeds_big["hands"] / speeds_small["hands"] == pytest.approx(ratios[Length.ARM], rel=1e-12)
    assert speeds_big["head"] == speeds_small["head"]


def test_sim_default_keeps_the_metres_it_had(default_robot: RobotModel) -> None:
    units = _units(default_robot)
    library = load_mood_library()
    for name, slots in DEFAULT_METRES.items():
        vector = LAYOUT.vector(library.get(name), units)
        for slot, metres in slots.items():
            assert vector[LAYOUT.index(slot)] == pytest.approx(metres, rel=0.005), (name, slot)
    speeds = part_speeds(library.settings.blend_speed, units)
    assert speeds["pelvis"] == pytest.approx(0.002, rel=0.005) and speeds["hands"] == pytest.approx(0.006, rel=0.005)


# Bounds and speed caps far beyond any mood, so the offsets are the moods' own.
UNBOUNDED = GestureLimits(
    head_max_speed_rad_s=50.0,
    pelvis_offset_max_m=10.0,
    hand_offset_max_m=10.0,
    free_foot_offset_max_m=10.0,
    pelvis_max_speed_m_s=100.0,
    hand_max_speed_m_s=100.0,
    free_foot_max_speed_m_s=100.0,
)


def test_the_gestures_move_a_bigger_robot_farther_in_the_same_time() -> None:
    """The gestures' output itself: the same mood and seed on a robot 1.5 times the legs, 1.25 times the sole
    width: the pelvis rises and crouches 1.5 times as far, a shuffle lifts 1.5 times as high and reaches 1.25
    times as far, the trunk turns alike."""
    big = BodyUnits(leg_m=1.5 * MOOD_UNITS.leg_m, sole_width_m=1.25 * MOOD_UNITS.sole_width_m, arm_m=MOOD_UNITS.arm_m)
    pelvis_z = CHANNEL_NAMES.index("pelvis_z_m")
    trunk = [CHANNEL_NAMES.index(f"pelvis_{axis}_rad") for axis in ("roll", "pitch", "yaw")]
    foot = [CHANNEL_NAMES.index(f"free_foot_{axis}_m") for axis in "xyz"]

    def run(units: BodyUnits) -> np.ndarray:
        gestures = Gestures(load_mood_library(), "nervous", 3, UNBOUNDED, units)
        return np.array([gestures.sample(0.02 * k, free_foot=k > 500).to_vector() for k in range(3000)])

    small, large = run(MOOD_UNITS), run(big)
    # Pelvis height: posture crouch, sway and breathing, all in leg lengths.
    assert np.abs(small[:, pelvis_z]).max() > 1e-4
    np.testing.assert_allclose(large[:, pelvis_z], 1.5 * small[:, pelvis_z], rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(large[:, trunk], small[:, trunk], rtol=1e-9, atol=1e-15)
    # A shuffle's lift in leg lengths, its reach in sole widths.
    assert np.abs(small[:, foot]).max() > 1e-4
    np.testing.assert_allclose(large[:, foot[2]], 1.5 * small[:, foot[2]], rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(large[:, foot[:2]], 1.25 * small[:, foot[:2]], rtol=1e-9, atol=1e-15)


def _copy_moods(tmp_path: Path) -> tuple[Path, Path]:
    moods = tmp_path / "moods"
    shutil.copytree(default_moods_dir(), moods)
    settings = tmp_path / "gestures.yaml"
    shutil.copy(default_settings_file(), settings)
    return moods, settings


@pytest.mark.parametrize(
    ("shipped", "old", "named", "new"),
    [
        ("range_soles: 0.156", "range_m: 0.01", "weight_shift.range_m", "range_soles"),
        ("step_soles: 0.125", "step_m: 0.008", "shuffle.step_m", "step_soles"),
        ("lift_legs: 0.0223", "lift_m: 0.005", "shuffle.lift_m", "lift_legs"),
        ("pelvis_lift_legs: 0.00446", "pelvis_lift_m: 0.001", "breathing.pelvis_lift_m", "pelvis_lift_legs"),
        ("hand_lift_arms: 0.0134", "hand_lift_m: 0.002", "breathing.hand_lift_m", "hand_lift_arms"),
        ("amplitude_xyz_legs: [", "amplitude_xyz_m: [", "pelvis_sway.amplitude_xyz_m", "amplitude_xyz_legs"),
        ("range_xyz_arms: [", "range_xyz_m: [", "arm_poses.range_xyz_m", "range_xyz_arms"),
        ("pelvis_xyz_legs: [", "pelvis_xyz_m: [", "posture.pelvis_xyz_m", "pelvis_xyz_legs"),
        ("hands_xyz_arms: [", "hands_xyz_m: [", "posture.hands_xyz_m", "hands_xyz_arms"),
    ],
)
def test_an_old_mood_key_in_metres_is_a_one_line_error_naming_the_new_one(
    tmp_path: Path, shipped: str, old: str, named: str, new: str
) -> None:
    moods, settings = _copy_moods(tmp_path)
    calm = moods / "calm.yaml"
    text = calm.read_text(encoding="utf-8")
    assert shipped in text
    calm.write_text(text.replace(shipped, old, 1), encoding="utf-8")
    with pytest.raises(ConfigError) as error:
        load_mood_library(moods, settings)
    message = str(error.value)
    assert str(calm) in message and named in message and f"write {new} " in message and "\n" not in message


def test_an_old_blend_speed_in_metres_is_a_one_line_error(tmp_path: Path) -> None:
    moods, settings = _copy_moods(tmp_path)
    settings.write_text(settings.read_text(encoding="utf-8") + "blend_speed: {pelvis_m_s: 0.002}\n", encoding="utf-8")
    with pytest.raises(ConfigError) as error:
        load_mood_library(moods, settings)
    message = str(error.value)
    assert "blend_speed.pelvis_m_s" in message and "write pelvis_legs_s " in message and "\n" not in message
