"""A forward-diagonal step past the one-step bound goes in under the body (MuJoCo, the default robot).

At 1.65 N s, 45 and 315 deg (past 1.2 x hold, 1.632 N s, and past the one-step bound of the step the rule takes at
the stance width), the stance-width step fell on seeds 1-3; the step in under the body stands
(docs/balance.md, "The step in under the body, past the one-step bound"). Inside the one-step bound (1.5 N s) the step keeps
the stance width: the gate, not a narrower step everywhere (which left a hole at 1.2 N s)."""

from __future__ import annotations

import numpy as np
import pytest
from push_support import calm_push

from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.balance_settings import BalanceScale, BalanceSettings
from robot_idle.pipeline.control.body_scale import BodyScale
from robot_idle.pipeline.control.diagonal_step import goes_in, one_step_short
from robot_idle.robot.model import RobotModel

PUSH_AT_S = 1.0
QUIET_SPEED_M_S = 0.02  # as benchmarks/push.py: back to quiet stance
QUIET_TILT_RAD = 0.15


def _push(direction: float, impulse: float) -> tuple[bool, list[dict], float, float]:
    """Stood (no fall, quiet at the end), the step records, the stance slip after, and how much narrower than the
    stance width the step in's width is (m)."""
    outcome, slip = calm_push("default", direction, impulse, push_at_s=PUSH_AT_S, seconds=PUSH_AT_S + 3.0)
    truth = outcome.sim.truth()
    quiet = float(np.linalg.norm(truth.com_vel_m_s[:2])) < QUIET_SPEED_M_S and truth.trunk_tilt_rad < QUIET_TILT_RAD
    body = BodyScale.of(outcome.sim.robot)
    narrower = body.stance_width_m - body.sole_width_m - BalanceScale.of(BalanceSettings(), body).sole_gap_m
    return not outcome.report.fell and quiet, outcome.report.extra["balance"]["step_records"], slip.slip_m, narrower


def _inward(record: dict) -> float:
    """How far the swing sole moved sideways (plan frame; the swing foot starts at the stance width)."""
    return abs(float(record["landed_m"][1]) - float(record["start_m"][1]))


@pytest.mark.parametrize("direction", [45.0, 315.0])
def test_a_diagonal_push_past_the_one_step_bound_stands_with_the_step_in(direction: float) -> None:
    stood, steps, slip_m, narrower = _push(direction, 1.65)
    assert stood
    assert steps
    first = steps[0]
    assert float(np.array(first["landed_m"])[0] - np.array(first["start_m"])[0]) > 0.03  # forward
    assert _inward(first) > 0.5 * narrower  # in under the body
    assert slip_m < 0.003


@pytest.mark.parametrize("direction", [45.0, 315.0])
def test_inside_the_one_step_bound_the_step_keeps_the_stance_width(direction: float) -> None:
    stood, steps, _, narrower = _push(direction, 1.5)
    assert stood
    assert steps
    assert _inward(steps[0]) < 0.5 * narrower  # at the stance width


def test_one_step_short_is_the_hull_of_the_stance_and_the_landing_sole() -> None:
    robot = RobotModel.load("default")
    body = BodyScale.of(robot)
    scale = BalanceScale.of(BalanceSettings(), body)
    feet = robot.feet
    stance = Pose(np.array([0.0, 0.5 * body.stance_width_m, 0.0]), np.eye(3))
    landing = Pose(np.array([scale.max_forward_m, -0.5 * body.stance_width_m, 0.0]), np.eye(3))
    between = 0.5 * (stance.pos_m + landing.pos_m)
    assert not one_step_short(stance, feet[Side.LEFT], landing, feet[Side.RIGHT], between)
    # Just ahead of the landing sole's toe: no sole holds it.
    ahead = landing.pos_m + np.array([0.5 * feet[Side.RIGHT].length_m + 0.005, 0.0, 0.0])
    assert one_step_short(stance, feet[Side.LEFT], landing, feet[Side.RIGHT], ahead)
    # Out past the landing sole's toe on the stance side the step goes in; on the far side it would step away from it.
    inside_line = ahead + np.array([0.0, 0.5 * body.stance_width_m, 0.0])
    outside_line = ahead - np.array([0.0, 0.5 * body.stance_width_m, 0.0])
    assert goes_in(stance, feet[Side.LEFT], landing, feet[Side.RIGHT], inside_line)
    assert not goes_in(stance, feet[Side.LEFT], landing, feet[Side.RIGHT], outside_line)
