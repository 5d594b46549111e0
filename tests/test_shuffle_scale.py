"""The settling shuffles' lengths are the robot's own: sole widths and leg lengths, turned into metres per robot.

A margin inside the support sole grows with the sole, a lift with the leg; the shipped figures give
sim/default the metres it had when they were fixed metres, and a robot of other sizes its own.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from robot_idle.app.alive import AliveBehaviour, alive_settings
from robot_idle.app.settings import BehaviourSettings, default_settings_path, load_settings
from robot_idle.app.simulate import make_safety
from robot_idle.cli import main
from robot_idle.config.loader import load_yaml_model
from robot_idle.errors import ConfigError
from robot_idle.pipeline.control.body_scale import BodyScale
from robot_idle.pipeline.control.settle_shuffle import ShuffleLengths
from robot_idle.pipeline.control.stand import StandController
from robot_idle.robot.model import RobotModel
from robot_idle.runtime.loop import Loop
from robot_idle.simulation.mujoco_backend import MujocoSim
from robot_idle.simulation.telemetry import RunMonitor

ROBOTS = Path(__file__).resolve().parent / "data" / "robots"
IN_SOLE_WIDTHS = ("com_depth_m", "max_shift_m", "unload_margin_m", "abort_margin_m", "home_radius_m", "inward_limit_m")
IN_LEG_LENGTHS = ("unweight_lift_m", "max_sag_correction_m")
# sim/default's metres from when the settings were fixed metres: the shipped figures keep them within 2 %.
DEFAULT_METRES = {
    "com_depth_m": 0.026,
    "max_shift_m": 0.034,
    "unload_margin_m": 0.015,
    "unweight_lift_m": 0.006,
    "max_sag_correction_m": 0.012,
    "home_radius_m": 0.012,
    "inward_limit_m": 0.004,
}


def _shuffle_lengths(robot: RobotModel) -> ShuffleLengths:
    """What the alive behaviour's quiet stance really uses on this robot."""
    alive = AliveBehaviour(robot, alive_settings(load_settings(), mood="calm", live_tuning=False), seed=0)
    stand = alive.controller.stand
    assert isinstance(stand, StandController) and stand.shuffles is not None
    return stand.shuffles.lengths


def test_the_shuffle_lengths_follow_the_robots_sole_and_leg(default_robot: RobotModel) -> None:
    tall = RobotModel.load("tall")
    small, big = _shuffle_lengths(default_robot), _shuffle_lengths(tall)
    body_small, body_big = BodyScale.of(default_robot), BodyScale.of(tall)
    sole_ratio = body_big.sole_width_m / body_small.sole_width_m
    leg_ratio = body_big.leg_m / body_small.leg_m
    assert sole_ratio > 1.2 and leg_ratio > 1.4  # the robots differ enough for the check to mean something
    for name in IN_SOLE_WIDTHS:
        if getattr(small, name) > 0.0:
            assert getattr(big, name) / getattr(small, name) == pytest.approx(sole_ratio, rel=1e-9), name
    for name in IN_LEG_LENGTHS:
        assert getattr(big, name) / getattr(small, name) == pytest.approx(leg_ratio, rel=1e-9), name
    for name, metres in DEFAULT_METRES.items():
        assert getattr(small, name) == pytest.approx(metres, rel=0.02), name


def test_a_bad_shuffle_setting_is_a_one_line_error(tmp_path: Path) -> None:
    shipped = default_settings_path().read_text(encoding="utf-8")
    assert "unload_margin_soles: 0.235" in shipped
    for bad, named in (
        ("unload_margin_soles: 0.9", "stand.shuffles.unload_margin_soles"),  # deeper than the sole's middle
        ("unload_margin_m: 0.015", "stand.shuffles.unload_margin_m"),  # the old key in metres
    ):
        path = tmp_path / "behaviour.yaml"
        path.write_text(shipped.replace("unload_margin_soles: 0.235", bad), encoding="utf-8")
        with pytest.raises(ConfigError) as error:
            load_yaml_model(path, BehaviourSettings)
        message = str(error.value)
        assert named in message and "\n" not in message


def test_a_smaller_robot_shuffles_in_its_own_sizes_and_stays_up(tmp_path: Path, default_robot: RobotModel) -> None:
    """legs_neck (0.33 m, a narrower sole and shorter legs than sim/default) in real MuJoCo: nervous quiet stance
    frees a foot and shuffles it with its own, smaller, lengths, without a fall or a slip."""
    shutil.copy(ROBOTS / "legs_neck" / "robot.xml", tmp_path / "robot.xml")
    assert main(["init", str(tmp_path / "robot.xml")]) == 0
    robot = RobotModel.load(tmp_path / "robot.yaml")
    body = BodyScale.of(robot)
    assert body.sole_width_m < BodyScale.of(default_robot).sole_width_m
    sim = MujocoSim(robot)
    settings = load_settings()
    alive = AliveBehaviour(sim.robot, alive_settings(settings, mood="nervous", live_tuning=False), seed=0)
    stand = alive.controller.stand
    assert isinstance(stand, StandController) and stand.shuffles is not None
    shuffles = stand.shuffles
    assert shuffles.lengths == ShuffleLengths.of(settings.stand.shuffles, body)
    assert shuffles.lengths.unload_margin_m < DEFAULT_METRES["unload_margin_m"]
    monitor = RunMonitor(sim)
    Loop(sim, alive, make_safety(sim.robot, settings), settings.loop.rate_hz, [monitor]).run(40.0)
    assert not monitor.fell and monitor.limit_violations == 0
    assert monitor.max_stance_slip_m < 0.003
    assert shuffles.shuffles_done >= 1
