"""The IK's base sole levelled while a recovery's rocking holds it in the air (MuJoCo, sim/tall, calm, as shipped).

On these sideways pushes the second step's landing throws the body back, the sole that carried that step (the IK's
base) rises 14-27 mm, hangs 0.08 rad toe up on the lagging leg servos, comes down on its heel corner at 3.9 x the
weight and turns about it: 3.05 and 3.03 mm of slip after the recovery at 4d4d7ed. With the base leg's ankle pitch
goal levelling that sole in the air (robot_idle/pipeline/control/airborne_base.py) they slip 2.88 and 2.73 mm.
"""

from __future__ import annotations

import pytest
from push_support import calm_push

from robot_idle.app.settings import BehaviourSettings
from robot_idle.pipeline.control.airborne_base import AirborneBase
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.robot.model import RobotModel

PUSH_AT_S = 1.0
SLIP_AFTER_LIMIT_MM = 3.0  # the figure


@pytest.mark.parametrize(("direction_deg", "impulse_ns", "seed"), [(90.0, 3.25, 3), (270.0, 3.25, 5)])
def test_base_sole_comes_down_flatter(direction_deg: float, impulse_ns: float, seed: int) -> None:
    outcome, watch = calm_push("tall", direction_deg, impulse_ns, seed=seed, push_at_s=PUSH_AT_S)
    balance = outcome.report.extra["balance"]
    assert not outcome.report.fell
    assert balance["steps"] == 2  # the sideways two-step, whose second landing rocks the base sole up
    assert 1000.0 * watch.slip_m < SLIP_AFTER_LIMIT_MM


def test_off_at_zero_gain_and_found_on_both_robots() -> None:
    for name in ("default", "tall"):
        robot = RobotModel.load(name)
        nominal = NominalBody.of(robot)
        assert AirborneBase.of(robot, nominal, 0.0, 0.01) is None
        assert AirborneBase.of(robot, nominal, BehaviourSettings().balance.step.airborne_base_level, 0.01) is not None
