"""No controller setting is a fixed length or speed but the five measured so: each is a share of the robot's own
leg, hip height or sole (a speed one of those over 1/omega), so one configs/behaviour.yaml stands, steps and walks
robots of any size."""

from __future__ import annotations

import math

import pytest

from robot_idle.app import config_doc
from robot_idle.app.settings import BehaviourSettings
from robot_idle.app.walk_command import stand_still
from robot_idle.pipeline.control.body_scale import BodyScale
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.settle_shuffle import SettleShuffleSettings, ShuffleLengths
from robot_idle.pipeline.control.walk import WalkController
from robot_idle.pipeline.feedback import FeedbackSettings
from robot_idle.robot.model import RobotModel

# The controller's sections: the quiet stance, balance, walking and the IK -> controller feedback.
_CONTROLLER_SECTIONS = ("stand.", "balance.", "walk.", "feedback.")
# Fixed units that would be the same on every robot. An acceleration (m/s²) is left out on purpose: under the
# pendulum's scaling (lengths with the leg, times with sqrt(leg / g)) it is the same on robots of any size.
_FIXED_UNITS = ("m", "m/s", "m (x, y, z)")
# Left in metres because the measurement says so (docs/walking.md, "The walk's margins in the robot's own lengths"):
# the two margins scaled with the sole's width made soft_servos fall; the touchdown depth and the deadbands scaled
# with the hip height made sim/tall fall, and with the leg servos' travel it slid more. A new key in metres needs the
# same: a measurement on two robots, recorded there.
_MEASURED_IN_METRES = {
    "walk.width_margin_m",
    "walk.cop_margin_m",
    "walk.touchdown_depth_m",
    "walk.deviation_deadband_m",
    "walk.lateral_deadband_m",
}


def test_no_controller_setting_is_in_metres_or_metres_per_second() -> None:
    fixed = {
        row.key
        for row in config_doc.rows(BehaviourSettings)
        if row.key.startswith(_CONTROLLER_SECTIONS) and row.unit in _FIXED_UNITS
    }
    assert fixed == _MEASURED_IN_METRES


@pytest.mark.parametrize("name", ["default", "tall"])
def test_the_walk_s_margins_are_the_robot_s_own(name: str) -> None:
    robot = RobotModel.load(name)
    nominal = NominalBody.of(robot)
    walk = WalkController(robot, nominal, stand_still)
    s, lengths = walk.settings, walk.lengths
    hip = float(nominal.pelvis.pos_m[2])
    sole = max(f.width_m for f in robot.feet.values())
    assert lengths.max_step_adjust_m == pytest.approx(s.max_step_adjust_leg_fraction * hip)
    assert lengths.together_tolerance_m == pytest.approx(s.together_tolerance_leg_fraction * hip)
    # The limits the gait clips its steps to: the soles' own width apart, and the margin.
    assert walk.limits().min_width_m == pytest.approx(sole + s.width_margin_m)


def test_sim_default_keeps_the_lengths_its_walk_and_stance_were_measured_with() -> None:
    """The shares were set from the metres sim/default walked and stood with (docs/walking.md), to the digits that
    give those metres back to well under a micrometre: its walk and stance are the same runs."""
    robot = RobotModel.load("default")
    nominal = NominalBody.of(robot)
    walk = WalkController(robot, nominal, stand_still)
    got = walk.lengths
    measured_with = {
        "width_margin_m": 0.012,
        "cop_margin_m": 0.012,
        "touchdown_depth_m": 0.003,
        "max_step_adjust_m": 0.04,
        "together_tolerance_m": 0.015,
    }
    for key, metres in measured_with.items():
        assert getattr(got, key) == pytest.approx(metres, abs=1e-7), key
    assert got.deadband_m == pytest.approx((0.01, 0.03), abs=1e-7)
    body = BodyScale.of(robot, nominal)
    assert ShuffleLengths.of(SettleShuffleSettings(), body).still_speed_m_s == pytest.approx(0.03, abs=1e-7)
    assert math.isclose(FeedbackSettings().max_correction_soles * body.sole_width_m, 0.015, abs_tol=1e-9)
