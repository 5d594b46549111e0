"""The IK's base sole levelled while a recovery's rocking holds it in the air (MuJoCo, sim/tall, calm, as shipped).

On these sideways pushes the second step's landing throws the body back, the sole that carried that step (the IK's
base) rises, hangs toe up on the lagging leg servos and comes down on its heel corner, turning about it. With the
base leg's ankle pitch goal levelling that sole in the air (robot_idle/pipeline/control/airborne_base.py) it slides
less. At 4d4d7ed, (90 deg, seed 3) and (270 deg, seed 5) slid 3.05 and 3.03 mm without it, 2.88 and 2.73 with it.
From fe9a7ed (the feedback's bound in sole widths: 18.75 mm on sim/tall, was 15), those two recover without
crossing 3 mm either way, or in one step. Of the eight two-step recoveries of seeds 0-7 at 3.25 N s, six slide
less with it (by up to 0.4 mm) and two more (by 0.07 and 0.17 mm). The cases below are the two with the largest
gain: 1.41 against 1.79 mm, and 2.31 against 2.71.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from push_support import calm_push

from robot_idle.app.settings import BehaviourSettings, default_settings_path
from robot_idle.app.tune_space import set_in_text
from robot_idle.pipeline.control.airborne_base import AirborneBase
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.robot.model import RobotModel

PUSH_AT_S = 1.0
SLIP_AFTER_LIMIT_MM = 3.0  # the figure


@pytest.mark.parametrize(("direction_deg", "impulse_ns", "seed"), [(90.0, 3.25, 2), (270.0, 3.25, 6)])
def test_base_sole_comes_down_flatter(direction_deg: float, impulse_ns: float, seed: int, tmp_path: Path) -> None:
    outcome, watch = calm_push("tall", direction_deg, impulse_ns, seed=seed, push_at_s=PUSH_AT_S)
    balance = outcome.report.extra["balance"]
    assert not outcome.report.fell
    assert balance["steps"] == 2  # the sideways two-step, whose second landing rocks the base sole up
    assert 1000.0 * watch.slip_m < SLIP_AFTER_LIMIT_MM
    # The same push without the levelling: the base sole comes down on its heel corner and slides further.
    shipped = default_settings_path()
    unlevelled = tmp_path / "behaviour.yaml"
    unlevelled.write_text(
        set_in_text(shipped.read_text(encoding="utf-8"), str(shipped), "balance.step.airborne_base_level", 0.0),
        encoding="utf-8",
    )
    _, without = calm_push("tall", direction_deg, impulse_ns, seed=seed, push_at_s=PUSH_AT_S, settings_path=unlevelled)
    assert watch.slip_m < without.slip_m


def test_off_at_zero_gain_and_found_on_both_robots() -> None:
    for name in ("default", "tall"):
        robot = RobotModel.load(name)
        nominal = NominalBody.of(robot)
        assert AirborneBase.of(robot, nominal, 0.0, 0.01) is None
        assert AirborneBase.of(robot, nominal, BehaviourSettings().balance.step.airborne_base_level, 0.01) is not None
