"""The pendulum model, foot placement, swing path and support geometry, without a simulator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot_idle.config.loader import load_yaml_model
from robot_idle.errors import ConfigError
from robot_idle.geometry.pose import Pose
from robot_idle.pipeline.control.balance_settings import BalanceSettings
from robot_idle.pipeline.control.pendulum import capturable_distance_m, capture_point_after, natural_frequency
from robot_idle.pipeline.control.placement import StepLimits, place_step
from robot_idle.pipeline.control.support import convex_hull, distance_outside
from robot_idle.pipeline.control.swing import swing_pose
from robot_idle.pipeline.control.tipped_state import level_rotation


def test_capturability_matches_the_notes_example() -> None:
    # z0 0.25 m, dt_s 0.3 s, l_max 0.10 m, r_max 0.02 m: delta-v 0.125 / 0.22 / 0.24 m/s.
    omega = natural_frequency(0.25)
    dv = [omega * capturable_distance_m(n, 0.02, 0.10, 0.3, omega) for n in (0, 1, 8)]
    assert dv == pytest.approx([0.125, 0.22, 0.24], abs=0.01)


def test_capture_point_diverges_from_the_cop() -> None:
    xi = capture_point_after(np.array([0.03, 0.0]), np.array([0.01, 0.0]), 7.0, 0.1)
    assert xi[0] == pytest.approx(0.01 + 0.02 * math.exp(0.7))


def test_step_lands_at_the_capture_point_inside_the_limits() -> None:
    s = StepLimits(
        gain=1.15, max_forward_m=0.1, max_backward_m=0.09, min_width_m=0.092, max_width_m=0.15, in_width_m=0.074
    )
    stance = Pose(np.array([0.0, 0.046, 0.0]), np.eye(3))
    near = place_step(stance, -1.0, np.array([-0.04, 0.046]), s)
    assert near.target.pos_m[0] == pytest.approx(-0.04 * s.gain)
    assert near.target.pos_m[1] == pytest.approx(0.046 - s.min_width_m)
    far = place_step(stance, -1.0, np.array([-0.5, -0.3]), s)
    assert far.clipped and far.target.pos_m[0] == pytest.approx(-s.max_backward_m)
    assert 0.046 - far.target.pos_m[1] == pytest.approx(s.max_width_m)
    # The first step of a sideways two-step goes in under the body: the soles a gap apart, never crossing.
    inner = place_step(stance, -1.0, np.array([0.0, 0.2]), s, step_in=True)
    assert 0.046 - inner.target.pos_m[1] == pytest.approx(s.in_width_m)


def test_swing_path_lifts_and_lands() -> None:
    start, target = Pose(np.zeros(3), np.eye(3)), Pose(np.array([-0.06, 0.0, 0.0]), np.eye(3))
    mid = swing_pose(start, target, 0.5, 0.02, 0.002)
    end = swing_pose(start, target, 1.0, 0.02, 0.002)
    assert mid.pos_m[2] == pytest.approx(0.02 - 0.001, abs=1e-3)
    assert end.pos_m == pytest.approx(np.array([-0.06, 0.0, -0.002]))


def test_support_distance() -> None:
    hull = convex_hull(np.array([[0.05, 0.08], [-0.05, 0.08], [-0.05, -0.08], [0.05, -0.08], [0.0, 0.0]]))
    assert len(hull) == 4
    assert distance_outside(np.array([-0.06, 0.0]), hull) == pytest.approx(0.01)
    assert distance_outside(np.array([0.0, 0.0]), hull) == pytest.approx(-0.05)


def test_level_rotation_takes_up_to_z() -> None:
    up = np.array([math.sin(0.2), 0.0, math.cos(0.2)])
    assert level_rotation(up) @ up == pytest.approx(np.array([0.0, 0.0, 1.0]))


def test_settings_reject_unknown_keys(tmp_path) -> None:
    path = tmp_path / "b.yaml"
    path.write_text("step: {swing_time: 0.3}\n")
    with pytest.raises(ConfigError):
        load_yaml_model(path, BalanceSettings)
