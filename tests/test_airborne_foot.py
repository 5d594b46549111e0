"""A foot a recovery's rocking holds in the air (robot_idle/pipeline/control/airborne_foot.py), in MuJoCo.

Pushed back and to its right (225 deg) at 1.45 N s, the default robot steps back and in with its left foot; the body
turns back over that heel and the right foot rises 40 mm for 0.4 s. At 10e2bb8 the stand controller made the right
foot the IK's base as it came down again (5-7 mm up, by the simulator's true sole), the capture point read off it
jumped out of the soles, and a second step swung that foot from the ground while the body rocked onto it: the sole
skimmed, landed 126 mm short of its aim and the robot fell (seed 1; 1.40 and 1.43 N s stood). With the base kept on
the foot that is down, the robot rides the rocking out on one step and stands with its soles still.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml
from push_support import SlipAfter, calm_push

from robot_idle.app.settings import default_settings_path
from robot_idle.app.simulate import SimOutcome
from robot_idle.pipeline.control.airborne_foot import AirborneFoot, lowest_point_m

PUSH_AT_S = 1.0
PUSH_DEG = 225.0  # back and to the right: the step back and in, then the rocking on its heel
PUSH_NS = 1.45  # past 1.43 N s, where the envelope stopped being monotone at 10e2bb8
SLIP_AFTER_LIMIT_MM = 3.0  # the figure


def _push(settings_path: Path | None) -> tuple[SimOutcome, SlipAfter]:
    return calm_push("default", PUSH_DEG, PUSH_NS, push_at_s=PUSH_AT_S, settings_path=settings_path)


@pytest.mark.usefixtures("kernels_loaded")
def test_a_back_diagonal_push_past_the_old_edge_stands_with_still_soles() -> None:
    outcome, watch = _push(None)
    assert not outcome.report.fell
    assert outcome.report.extra["balance"]["steps"] >= 1
    assert 1000.0 * watch.slip_m < SLIP_AFTER_LIMIT_MM


@pytest.mark.usefixtures("kernels_loaded")
def test_with_the_base_free_to_move_into_the_air_the_same_push_falls(tmp_path: Path) -> None:
    """The test above can fail: with step.airborne_foot off the base moves onto the foot in the air and it falls."""
    settings = yaml.safe_load(default_settings_path().read_text(encoding="utf-8"))
    settings["balance"]["step"]["airborne_foot"] = False
    path = tmp_path / "behaviour.yaml"
    path.write_text(yaml.safe_dump(settings), encoding="utf-8")
    outcome, _watch = _push(path)
    assert outcome.report.fell


def test_a_foot_is_in_the_air_with_its_centre_up_and_no_corner_down() -> None:
    foot = AirborneFoot(True, 0.008)
    assert foot.up(0.022, lowest_point_m(0.022, 0.28, 0.1, 0.064))  # 5.4 mm clear: the 225 deg rocking's foot
    assert not foot.up(0.024, lowest_point_m(0.024, 0.43, 0.1, 0.064))  # on its edge: loaded, down
    assert not foot.up(0.007, 0.007)  # centre within the threshold
    assert not AirborneFoot(False, 0.008).up(0.05, 0.05)  # switched off


def test_the_lowest_point_drops_over_the_half_diagonal() -> None:
    assert lowest_point_m(0.03, 0.0, 0.1, 0.064) == pytest.approx(0.03)
    assert lowest_point_m(0.03, 0.3, 0.1, 0.064) == pytest.approx(0.03 - 0.5 * math.hypot(0.1, 0.064) * math.sin(0.3))


def test_a_swing_that_took_off_in_the_air_is_held_at_that_height_until_its_descent() -> None:
    foot = AirborneFoot(True, 0.008)
    foot.took_off(0.027)
    assert foot.held(0.011, 0.0) == pytest.approx(0.027)  # the path from the ground would ask it lower
    assert foot.held(0.035, 0.0) == pytest.approx(0.035)  # above it, the path stands
    foot.took_off(0.0)  # a foot lifted off the floor: the path as it was
    assert foot.held(0.004, 0.0) == pytest.approx(0.004)
