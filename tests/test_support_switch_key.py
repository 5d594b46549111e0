"""One support-switch margin for quiet stance and the balance controller, and old keys named by their new ones.

The stand controller and the balance controller switch the support foot by one rule, so one key
(``stand.support_switch_hysteresis_soles``) holds its margin and both read it; a file that still has a
removed or renamed key gets a one-line error naming the key that replaced it.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from robot_idle.app.settings import BehaviourSettings, default_settings_path
from robot_idle.config.loader import load_yaml_model
from robot_idle.errors import ConfigError
from robot_idle.pipeline.control.balance import BalanceController
from robot_idle.pipeline.control.body_scale import BodyScale
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.stand import StandSettings
from robot_idle.robot.model import RobotModel


@pytest.mark.parametrize(
    ("added", "named", "new"),
    [
        # The support switch's margin is one key, the stand's, for quiet stance and the balance controller.
        (
            "balance:\n  support_switch_hysteresis_soles: 0.0625\n",
            "balance.support_switch_hysteresis_soles",
            "stand.support_switch_hysteresis_soles",
        ),
        (
            "stand:\n  support_switch_hysteresis_m: 0.004\n",
            "stand.support_switch_hysteresis_m",
            "support_switch_hysteresis_soles",
        ),
        ("stand:\n  shuffles:\n    home_radius_m: 0.012\n", "stand.shuffles.home_radius_m", "home_radius_soles"),
    ],
)
def test_an_old_behaviour_key_is_a_one_line_error_naming_the_new_one(
    tmp_path: Path, added: str, named: str, new: str
) -> None:
    # The section on its own (a file may leave everything else to the defaults).
    path = tmp_path / "behaviour.yaml"
    path.write_text(added, encoding="utf-8")
    with pytest.raises(ConfigError) as error:
        load_yaml_model(path, BehaviourSettings)
    message = str(error.value)
    assert named in message and f"write {new} " in message and "\n" not in message


def test_the_shipped_behaviour_file_has_the_one_support_switch_key() -> None:
    shipped = load_yaml_model(default_settings_path(), BehaviourSettings)
    assert shipped.stand.support_switch_hysteresis_soles == 0.0625
    assert "support_switch_hysteresis_soles" not in type(shipped.balance).model_fields


def test_the_balance_controller_switches_by_the_stands_margin(default_robot: RobotModel) -> None:
    nominal = NominalBody.of(default_robot)
    sole = BodyScale.of(default_robot, nominal).sole_width_m
    for soles in (0.0625, 0.2):
        controller = BalanceController(
            default_robot, nominal, stand=StandSettings(support_switch_hysteresis_soles=soles)
        )
        assert controller.stand.hysteresis_m == pytest.approx(soles * sole, rel=1e-12)
        assert not hasattr(controller.scale, "hysteresis_m")  # no second copy of it in the balance's own metres
