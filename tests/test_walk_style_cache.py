"""The mood's walking style and what the gait works out from it are kept between the mood's changes (the walking
tick asks for them many times a tick): kept, they must still follow a mood switch, its blend and a live reload."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from test_gestures_coherence import LOOSE

from robot_idle.app.walk_command import MoodWalkStyle, stand_still
from robot_idle.pipeline.control.footsteps import WalkCommand
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.walk import WalkController, WalkStyle
from robot_idle.pipeline.gestures.gestures import Gestures
from robot_idle.pipeline.gestures.moods import default_moods_dir, default_settings_file, load_mood_library
from robot_idle.robot.model import RobotModel

TICK_S = 0.01


def _walk_factors(mood: str) -> dict[str, float]:
    return load_mood_library().get(mood).walk.model_dump()


def _sample_until(gestures: Gestures, t0_s: float, t1_s: float) -> float:
    t = t0_s
    while t < t1_s:
        t += TICK_S
        gestures.sample(t, False)
    return t


def test_the_walking_factors_are_kept_and_follow_a_mood_switch_through_its_blend() -> None:
    gestures = Gestures(load_mood_library(), "calm", 0, LOOSE)
    t = _sample_until(gestures, 0.0, 2.0)  # past the start's own glide (one second, to the same values)
    calm = gestures.walk_parameters()
    assert dict(calm) == pytest.approx(_walk_factors("calm"))
    t = _sample_until(gestures, t, t + 0.1)
    assert gestures.walk_parameters() is calm  # nothing changed: the same mapping, not made again
    with pytest.raises(TypeError):
        calm["period_scale"] = 2.0  # type: ignore[index]  # read-only: callers share it

    gestures.set_mood("tired", blend_s=1.0)
    t = _sample_until(gestures, t, t + 0.3)
    midway = dict(gestures.walk_parameters())
    tired = _walk_factors("tired")
    assert calm["period_scale"] < midway["period_scale"] < tired["period_scale"]
    _sample_until(gestures, t, 30.0)
    assert dict(gestures.walk_parameters()) == pytest.approx(tired, abs=1e-12)


def test_the_gait_s_figures_follow_the_mood_it_walks_in() -> None:
    robot = RobotModel.load("default")
    nominal = NominalBody.of(robot)
    gestures = Gestures(load_mood_library(), "calm", 0, LOOSE)
    gestures.sample(0.0, False)
    walk = WalkController(robot, nominal, stand_still, style=MoodWalkStyle(gestures))
    calm_range, calm_limits = walk.gait_range(), walk.limits()

    gestures.set_mood("tired", blend_s=1.0)
    _sample_until(gestures, 0.0, 30.0)
    tired = WalkController(robot, nominal, stand_still, style=lambda: WalkStyle(**_walk_factors("tired")))
    assert walk.gait_range() == pytest.approx(tired.gait_range(), rel=1e-12)
    assert walk.limits() == tired.limits()
    assert walk.max_speed_m_s() == pytest.approx(tired.max_speed_m_s(), rel=1e-12)
    assert walk.gait_range()[0] < calm_range[0]  # tired walks slower and shorter
    assert walk.limits().max_forward_m < calm_limits.max_forward_m


def test_a_live_reload_of_the_moods_reaches_the_walking_style(tmp_path: Path) -> None:
    moods = tmp_path / "moods"
    shutil.copytree(default_moods_dir(), moods)
    settings = tmp_path / "gestures.yaml"
    shutil.copy(default_settings_file(), settings)
    gestures = Gestures(load_mood_library(moods, settings), "calm", 0, LOOSE)
    style = MoodWalkStyle(gestures)
    t = _sample_until(gestures, 0.0, 2.0)
    before = style()
    t = _sample_until(gestures, t, t + 0.1)
    assert style() is before  # unchanged factors: the same style

    calm_file = moods / "calm.yaml"
    text = calm_file.read_text(encoding="utf-8")
    old = "period_scale: 1.0"
    assert old in text  # the line the edit below changes
    calm_file.write_text(text.replace(old, "period_scale: 1.2", 1), encoding="utf-8")
    gestures.reload(load_mood_library(moods, settings))
    _sample_until(gestures, t, 30.0)
    assert style().period_scale == pytest.approx(1.2, abs=1e-12)
    assert before.period_scale == pytest.approx(1.0)


def test_the_kept_preview_of_a_turn_held_to_nothing_still_previews_its_steps() -> None:
    """The DCM preview is kept by its inputs; a command turning the robot, whose turn the heading hold has taken to
    zero, is still a walk (its footsteps previewed), not the closing step of a zero command."""
    robot = RobotModel.load("default")
    walk = WalkController(robot, NominalBody.of(robot), stand_still)
    walk.command = WalkCommand(wz_rad_s=0.0002)  # a walk (past is_zero's 1e-4) ...
    walk._turn_planned = 0.0  # ... whose planned turn the heading hold has cancelled
    stance = walk.status.stance
    target = walk.feet[stance.other]
    cops, _ = walk.plan_cops(stance, target, walk.period_s())
    assert len(cops) == 2 + walk.settings.preview_steps
    walk.command = WalkCommand()  # standing: the stance foot and the target only, made anew
    cops, terminal = walk.plan_cops(stance, target, walk.period_s())
    assert len(cops) == 2
    assert terminal == pytest.approx(0.5 * (walk.feet[stance].pos_m[:2] + target.pos_m[:2]))
