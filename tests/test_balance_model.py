"""The pendulum model, foot placement, swing path and support geometry, without a simulator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot_idle.config.loader import load_yaml_model
from robot_idle.errors import ConfigError
from robot_idle.geometry.pose import Pose
from robot_idle.geometry.side import Side
from robot_idle.pipeline.control.balance import BalanceController
from robot_idle.pipeline.control.balance_settings import BalanceSettings
from robot_idle.pipeline.control.capturability import capturable_distance_m
from robot_idle.pipeline.control.nominal import NominalBody
from robot_idle.pipeline.control.pendulum import capture_point_after, natural_frequency
from robot_idle.pipeline.control.placement import StepLimits, place_step
from robot_idle.pipeline.control.support import convex_hull, distance_outside, sole_corners
from robot_idle.pipeline.control.swing import swing_pose
from robot_idle.pipeline.control.tipped_state import level_rotation
from robot_idle.pipeline.estimate import BodyState
from robot_idle.robot.model import RobotModel


def test_capturability_matches_the_notes_example() -> None:
    # z0 0.25 m, dt_s 0.3 s, l_max 0.10 m, r_max 0.02 m: delta-v 0.125 / 0.22 / 0.24 m/s.
    omega = natural_frequency(0.25)
    dv = [omega * capturable_distance_m(0.02, (0.10,) * n, 0.3, omega) for n in (0, 1, 8)]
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


def test_level_rotation_is_the_smallest_rotation_to_up() -> None:
    rng = np.random.default_rng(0)
    for _ in range(200):
        up = np.array([0.0, 0.0, 1.0]) + rng.normal(size=3) * 10 ** rng.uniform(-5, 0)
        rot = level_rotation(3.0 * up)  # any length
        assert rot @ rot.T == pytest.approx(np.eye(3), abs=1e-12)
        assert np.linalg.det(rot) == pytest.approx(1.0)
        assert rot @ (up / np.linalg.norm(up)) == pytest.approx(np.array([0.0, 0.0, 1.0]), abs=1e-12)
        axis = np.cross(up, [0.0, 0.0, 1.0])  # the smallest turn is about this horizontal axis: it stays put
        assert rot @ axis == pytest.approx(axis, abs=1e-12)
    assert np.array_equal(level_rotation(np.array([0.0, 0.0, 2.0])), np.eye(3))


def test_fall_check_follows_the_feet_when_they_move(default_robot: RobotModel) -> None:
    nominal = NominalBody.of(default_robot)
    ctl = BalanceController(default_robot, nominal)
    sc, f = ctl.scale, ctl.settings.fall
    limit = f.beyond_reach_factor * (
        max(sc.max_forward_m, sc.max_backward_m, sc.max_width_m - sc.min_width_m) + ctl.body.sole_length_m
    )
    hull = convex_hull(np.vstack([sole_corners(ctl.feet[s], default_robot.feet[s]) for s in (Side.LEFT, Side.RIGHT)]))
    front, mid_y = float(hull[:, 0].max()), float(hull[:, 1].mean())

    def state(xi_x: float) -> BodyState:
        com = nominal.com_m.copy()
        return BodyState(0.0, ctl.support, com, np.zeros(3), np.array([xi_x, mid_y]), 3.0, 0.0, 0.0, False)

    assert ctl._falling(state(front + 0.99 * limit)) == ""
    assert "outside the soles" in ctl._falling(state(front + 1.01 * limit))
    start = dict(ctl.feet)
    for side, pose in start.items():  # both feet one limit forward: the same capture point is now near the soles
        ctl.feet[side] = Pose(pose.pos_m + np.array([limit, 0.0, 0.0]), pose.rot)
    assert ctl._falling(state(front + 1.01 * limit)) == ""
    assert "outside the soles" in ctl._falling(state(front + 2.02 * limit))
    ctl.feet.update(start)
    assert "outside the soles" in ctl._falling(state(front + 1.01 * limit))


def test_settings_reject_unknown_keys(tmp_path) -> None:
    path = tmp_path / "b.yaml"
    path.write_text("step: {swing_time: 0.3}\n")
    with pytest.raises(ConfigError):
        load_yaml_model(path, BalanceSettings)
