"""IK settings: typed, units in every key, unknown keys and bad values rejected with the key named."""

from __future__ import annotations

from pathlib import Path

import pytest

from robot_idle.errors import ConfigError
from robot_idle.pipeline.ik.settings import IKSettings


def test_defaults_rank_the_effectors_as_the_design_asks() -> None:
    s = IKSettings()
    # swing foot > pelvis > head and hands (the support foot is the base, above them all)
    assert s.swing_foot.position_weight_per_m > s.pelvis.position_weight_per_m > s.left_hand.position_weight_per_m
    assert (
        s.swing_foot.orientation_weight_per_rad > s.pelvis.orientation_weight_per_rad > s.head.direction_weight_per_rad
    )
    assert s.left_hand == s.right_hand
    assert 0.0 < s.speed_cap_scale <= 1.0


def test_loads_from_yaml(tmp_path: Path) -> None:
    path = tmp_path / "ik.yaml"
    path.write_text("iterations_per_tick: 2\npelvis: {position_weight_per_m: 500, orientation_weight_per_rad: 50}\n")
    s = IKSettings.load(path)
    assert s.iterations_per_tick == 2
    assert s.pelvis.position_weight_per_m == 500.0
    assert s.swing_foot == IKSettings().swing_foot


@pytest.mark.parametrize(
    "text, key",
    [
        ("iterations: 3\n", "iterations"),
        ("pelvis: {position_weight_per_m: 3, orientation_weight_per_rad: 1, weight: 2}\n", "pelvis.weight"),
        ("damping_weight_per_rad: 0\n", "damping_weight_per_rad"),
        ("speed_cap_scale: 1.5\n", "speed_cap_scale"),
        ("head: {direction_weight_per_rad: -1}\n", "head.direction_weight_per_rad"),
    ],
)
def test_bad_keys_and_values_name_the_key(tmp_path: Path, text: str, key: str) -> None:
    path = tmp_path / "ik.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as raised:
        IKSettings.load(path)
    assert raised.value.key == key
    assert str(path) in str(raised.value)
